// Exact manifolds of rounded dice (through Bullet's broadphase and GJK direction) against a
// brute-force reference over every feature, and the sharp-polyhedron patch.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <random>

#include "bench/scenarios.h"
#include "collision/exact_manifold.h"
#include "core/simulator.h"

using namespace facet;

namespace {

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double den = 1 / (va + vb + vc);
  return a + ab * (vb * den) + ac * (vc * den);
}

// Brute force: distance from p to the core over every triangle of every face.
double refDistance(const PosedPolyhedron& P, const Vec3& p, Vec3& q, int& vertex) {
  double best = 1e300;
  for (const PolyFace& f : P.core->faces())
    for (size_t k = 1; k + 1 < f.verts.size(); ++k) {
      const Vec3 c =
          closestOnTriangle(p, P.verts[f.verts[0]], P.verts[f.verts[k]], P.verts[f.verts[k + 1]]);
      const double d = (p - c).norm();
      if (d < best) best = d, q = c;
    }
  vertex = -1;
  for (size_t v = 0; v < P.verts.size(); ++v)
    if ((P.verts[v] - q).norm() < 1e-13) vertex = static_cast<int>(v);
  return best;
}

std::map<uint32_t, ContactPoint> reference(const PosedPolyhedron& A, const PosedPolyhedron& B) {
  std::map<uint32_t, ContactPoint> out;
  const double R = A.radius + B.radius;
  auto add = [&](const Vec3& pa, const Vec3& pb, uint32_t key) {
    const double d = (pb - pa).norm();
    const Vec3 n = (pb - pa) / d;
    out[key] = {pa + n * (A.radius - 0.5 * (R - d)), n, R - d, key};
  };
  std::vector<int> partner(A.verts.size(), -1);
  for (size_t i = 0; i < A.verts.size(); ++i) {
    Vec3 q;
    int vx;
    const double d = refDistance(B, A.verts[i], q, vx);
    if (d < R) {
      partner[i] = vx;
      add(A.verts[i], q, featureKey(FeatureKind::VertexA, static_cast<int>(i), 0));
    }
  }
  for (size_t j = 0; j < B.verts.size(); ++j) {
    Vec3 q;
    int vx;
    const double d = refDistance(A, B.verts[j], q, vx);
    if (d < R && !(vx >= 0 && partner[vx] == static_cast<int>(j)))
      add(q, B.verts[j], featureKey(FeatureKind::VertexB, static_cast<int>(j), 0));
  }
  const auto& ea = A.core->edges();
  const auto& eb = B.core->edges();
  for (size_t i = 0; i < ea.size(); ++i)
    for (size_t j = 0; j < eb.size(); ++j) {
      const Vec3 p1 = A.verts[ea[i].a], d1 = A.verts[ea[i].b] - p1;
      const Vec3 p2 = B.verts[eb[j].a], d2 = B.verts[eb[j].b] - p2;
      // Solve the 2x2 normal equations of min |p1 + s d1 - p2 - t d2|.
      Eigen::Matrix2d M;
      M << d1.dot(d1), -d1.dot(d2), -d1.dot(d2), d2.dot(d2);
      if (std::abs(M.determinant()) <= 1e-12 * d1.squaredNorm() * d2.squaredNorm()) continue;
      const Eigen::Vector2d st =
          M.inverse() * Eigen::Vector2d(-(p1 - p2).dot(d1), (p1 - p2).dot(d2));
      if (!(st[0] > 0 && st[0] < 1 && st[1] > 0 && st[1] < 1)) continue;
      const Vec3 c1 = p1 + st[0] * d1, c2 = p2 + st[1] * d2;
      if ((c2 - c1).norm() < R)
        add(c1, c2, featureKey(FeatureKind::EdgeEdge, static_cast<int>(i), static_cast<int>(j)));
    }
  return out;
}

double maxDepth(const std::map<uint32_t, ContactPoint>& c) {
  double m = -1e300;
  for (const auto& [k, p] : c) m = std::max(m, p.depth);
  return m;
}

Quat randomQuat(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  return Quat(g(rng), g(rng), g(rng), g(rng)).normalized();
}

struct PairWorld {
  Model model;
  int a = 0, b = 0;
  PairWorld(DieKind ka, DieKind kb) {
    model.addMaterial(seedDiceMaterial(ka));
    a = model.addParticle(addSeedDieShape(model, ka), 0);
    b = model.addParticle(addSeedDieShape(model, kb), 0);
    model.finalize();
  }
};

}  // namespace

TEST_CASE("rounded dice pairs: exact manifold equals the brute-force reference", "[manifold]") {
  // Every pair of the five rounded dice, random and face-aligned (flat and tilted 1e-3 rad)
  // placements, overlaps log-uniform in [1e-6, 5e-4] m; depth error < 1e-9 m, same points.
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> U(0, 1);
  int configs = 0, points = 0;
  double worst = 0;
  for (int ia = 0; ia < 5; ++ia)
    for (int ib = ia; ib < 5; ++ib) {
      PairWorld w(seedDice()[ia].kind, seedDice()[ib].kind);
      Simulator sim(w.model);
      const ConvexPolyhedron& ca = w.model.shapes[w.model.bodies[w.a].shape].core;
      const ConvexPolyhedron& cb = w.model.shapes[w.model.bodies[w.b].shape].core;
      for (int trial = 0; trial < 24; ++trial) {
        Quat qa = randomQuat(rng), qb = randomQuat(rng);
        Vec3 dir = Vec3(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5).normalized();
        Vec3 lateral = Vec3::Zero();
        if (trial >= 12) {  // face of B against a face of A, random yaw, optional tilt
          const int fa = static_cast<int>(U(rng) * ca.faces().size());
          const int fb = static_cast<int>(U(rng) * cb.faces().size());
          const Vec3 na = qa * ca.faces()[fa].normal;
          const Quat align = Quat::FromTwoVectors(qb * cb.faces()[fb].normal, -na);
          const Quat yaw(Eigen::AngleAxisd(U(rng) * 2 * kPi, na));
          qb = (yaw * align * qb).normalized();
          if (trial >= 20)
            qb = (Quat(Eigen::AngleAxisd(1e-3, na.unitOrthogonal())) * qb).normalized();
          dir = na;
          lateral = (na.unitOrthogonal() * (U(rng) - 0.5) +
                     na.cross(na.unitOrthogonal()) * (U(rng) - 0.5)) *
                    0.006;
        }
        const double target = std::exp(std::log(1e-6) + U(rng) * (std::log(5e-4) - std::log(1e-6)));
        // Bisection on the separation for the target deepest overlap (reference depths).
        double lo = 0.0, hi = 0.06;
        PosedPolyhedron A, B;
        posePolyhedron(ca, w.model.shapes[0].sweep_radius, qa, Vec3::Zero(), A);
        for (int it = 0; it < 80; ++it) {
          const double s = 0.5 * (lo + hi);
          posePolyhedron(cb, w.model.shapes[1].sweep_radius, qb, dir * s + lateral, B);
          auto ref = reference(A, B);
          // Cores that intersect (exact separating-axis test) count as too deep.
          std::vector<ContactPoint> sat;
          const double d =
              sharpPairContacts(A, B, sat) > 0 ? 1.0 : (ref.empty() ? -1.0 : maxDepth(ref));
          (d > target ? lo : hi) = s;
        }
        posePolyhedron(cb, w.model.shapes[1].sweep_radius, qb, dir * hi + lateral, B);
        const auto ref = reference(A, B);
        if (ref.empty()) continue;
        sim.setPose(w.a, Vec3::Zero(), qa);
        sim.setPose(w.b, dir * hi + lateral, qb);
        sim.detect();
        std::map<uint32_t, ContactPoint> got;
        for (const ContactPoint& c : sim.contactPoints()) got[c.key] = c;
        INFO("pair " << seedDice()[ia].name << "-" << seedDice()[ib].name << " trial " << trial
                     << " target " << target);
        REQUIRE(got.size() == ref.size());
        for (const auto& [k, r] : ref) {
          REQUIRE(got.count(k) == 1);
          const ContactPoint& g = got[k];
          worst = std::max(worst, std::abs(g.depth - r.depth));
          CHECK(std::abs(g.depth - r.depth) < 1e-9);
          CHECK((g.normal - r.normal).norm() < 1e-9);
          CHECK((g.point - r.point).norm() < 1e-9);
        }
        // Certificate: the deepest point's closest-point pair spans a separating slab, so
        // its depth is rA + rB minus the true distance between the cores.
        ContactPoint dp = got.begin()->second;
        for (const auto& [k, c] : got)
          if (c.depth > dp.depth) dp = c;
        const double ra = A.radius, rb = B.radius;
        const Vec3 pa = dp.point - dp.normal * (ra - 0.5 * dp.depth);
        const Vec3 pb = dp.point + dp.normal * (rb - 0.5 * dp.depth);
        for (const Vec3& v : A.verts) CHECK(v.dot(dp.normal) <= pa.dot(dp.normal) + 1e-12);
        for (const Vec3& v : B.verts) CHECK(v.dot(dp.normal) >= pb.dot(dp.normal) - 1e-12);
        CHECK(std::abs(dp.depth - target) < 1e-9 + 1e-6 * target);
        ++configs;
        points += static_cast<int>(got.size());
      }
    }
  INFO(configs << " configurations, " << points << " contact points, worst depth error " << worst
               << " m");
  CHECK(configs >= 300);
  CHECK(worst < 1e-12);
}

TEST_CASE(
    "segmentGap bounds the distance of two segments from below, and is it when they are apart",
    "[manifold]") {
  // The reference: the distance from a point of segment 1 to segment 2 is convex along
  // segment 1, so a ternary search in long double finds its minimum to ~1e-18 m.
  using LD = long double;
  auto reference = [](const Vec3& p1, const Vec3& d1, const Vec3& p2, const Vec3& d2) {
    auto at = [&](LD s) {  // distance from p1 + s d1 to segment 2
      LD x[3], t = 0, dd = 0, r = 0;
      for (int k = 0; k < 3; ++k) x[k] = LD(p1[k]) + s * LD(d1[k]);
      for (int k = 0; k < 3; ++k) t += (x[k] - LD(p2[k])) * LD(d2[k]), dd += LD(d2[k]) * LD(d2[k]);
      t = std::clamp(t / dd, LD(0), LD(1));
      for (int k = 0; k < 3; ++k) {
        const LD c = LD(p2[k]) + t * LD(d2[k]) - x[k];
        r += c * c;
      }
      return std::sqrt(r);
    };
    LD lo = 0, hi = 1;
    for (int it = 0; it < 200; ++it) {
      const LD m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
      if (at(m1) < at(m2))
        hi = m2;
      else
        lo = m1;
    }
    return double(std::min({at(0), at(1), at((lo + hi) / 2)}));
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  auto rnd = [&] { return Vec3(u(rng), u(rng), u(rng)); };
  int apart = 0, parallel = 0;
  double worst_over = 0, worst_gap = 0, worst_other = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const Vec3 p1 = rnd(), d1 = rnd();
    Vec3 p2 = rnd(), d2 = rnd();
    const int kind = trial % 4;
    if (kind == 1) d2 = -0.7 * d1;                                 // parallel
    if (kind == 2) d2 = 1.3 * d1 + 1e-9 * rnd();                   // nearly parallel
    if (kind == 3) p2 = p1 + 0.4 * d1 + 1e-4 * rnd(), d2 = rnd();  // nearly meeting
    const double gap = segmentGap(p1, d1, d1.squaredNorm(), p2, d2, d2.squaredNorm());
    const double ref = reference(p1, d1, p2, d2);
    // Never above the distance (beyond the reference's own rounding, 1e-17 m here) ...
    worst_over = std::max(worst_over, gap - ref);
    // ... and the distance itself when the segments are apart (to 1e-8 of their size,
    // 1e-10 m: nearly parallel ones lose ~1e-11 m to the rounding of Ericson's quotients).
    if (ref > 1e-6) {
      ++apart;
      parallel += kind == 1 || kind == 2;
      worst_gap = std::max(worst_gap, ref - gap);
      if (kind != 2) worst_other = std::max(worst_other, ref - gap);
    }
  }
  INFO(apart << " pairs apart (" << parallel << " parallel or nearly), worst excess " << worst_over
             << " m, worst shortfall " << worst_gap << " m (" << worst_other
             << " m but for the nearly parallel)");
  CHECK(apart > 15000);
  CHECK(worst_over < 1e-15);
  CHECK(worst_gap < 1e-10);
  CHECK(worst_other < 1e-12);
}

TEST_CASE("rounded dice on a floor and on a box wall: exact depths", "[manifold]") {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> U(0, 1);
  for (const DieSpec& d : seedDice()) {
    Model m;
    m.addMaterial(seedDiceMaterial(d.kind));
    const int die = m.addParticle(addSeedDieShape(m, d.kind), 0);
    const int floor = m.addWall(m.addShape(makePlane()), 0, Vec3::Zero());
    const int box = m.addWall(m.addShape(makeBox(Vec3(0.05, 0.05, 0.01))), 0, Vec3(0.3, 0, 0.49));
    m.finalize();
    Simulator sim(m);
    const Shape& s = m.shapes[m.bodies[die].shape];
    for (int trial = 0; trial < 30; ++trial) {
      const Quat q = randomQuat(rng);
      const double target = std::exp(std::log(1e-6) + U(rng) * (std::log(5e-4) - std::log(1e-6)));
      double zmin = 1e300;
      for (const Vec3& v : s.core.verts()) zmin = std::min(zmin, (q * v).z());
      for (double x : {0.0, 0.3}) {  // the plane (z = 0), then the box (its top face at z = 0.5)
        const double top = x == 0 ? 0.0 : 0.5;
        const Vec3 pos(x + 0.01 * (U(rng) - 0.5), 0, top - zmin + s.sweep_radius - target);
        sim.setPose(die, pos, q);
        sim.detect();
        std::map<uint32_t, double> expect;
        for (size_t i = 0; i < s.core.verts().size(); ++i) {
          const double depth = s.sweep_radius - ((pos + q * s.core.verts()[i]).z() - top);
          if (depth > 0) expect[featureKey(FeatureKind::VertexA, static_cast<int>(i), 0)] = depth;
        }
        std::map<uint32_t, double> got;
        for (const ContactPair& cp : sim.contactPairs()) {
          REQUIRE(cp.b == (x == 0 ? floor : box));
          for (int k = cp.first; k < cp.first + cp.count; ++k) {
            const ContactPoint& c = sim.contactPoints()[k];
            CHECK(std::abs(c.normal.z() + 1) < 1e-12);
            got[c.key] = c.depth;
          }
        }
        INFO(d.name << " trial " << trial << (x == 0 ? " plane" : " box"));
        REQUIRE(got.size() == expect.size());
        for (const auto& [k, dep] : expect) CHECK(std::abs(got[k] - dep) < 1e-12);
      }
    }
  }
}

TEST_CASE("sharp polyhedra: separating axes and a consistent clipped patch", "[manifold]") {
  const double a = 0.0156, delta = 2e-4;
  Model m;
  m.addMaterial(seedDiceMaterial(DieKind::D6));
  const int s = addSeedDieShape(m, DieKind::D6, 0.0);
  const int A = m.addParticle(s, 0), B = m.addParticle(s, 0);
  m.options.sharp_law =
      SharpLaw::Points;  // the clipped patch of points (the volume law: test_volume_law.cpp)
  m.finalize();
  Simulator sim(m);
  const double h = m.shapes[s].core.inradius();  // half edge
  REQUIRE(std::abs(2 * h - a) < 1e-4);
  auto run = [&](const Quat& qa, const Quat& qb, double z) {
    sim.setPose(A, Vec3::Zero(), qa);
    sim.setPose(B, Vec3(0, 0, z), qb);
    sim.detect();
    return sim.contactPoints();
  };
  // The shape's body frame is principal, not the cube's own: align cube faces to world axes.
  const Quat q0 = Quat::Identity();
  SECTION("face on face: 4 corners, all at the overlap") {
    const auto c = run(q0, q0, 2 * h - delta);
    REQUIRE(c.size() == 4);
    for (const auto& p : c) CHECK(std::abs(p.depth - delta) < 1e-12);
  }
  SECTION("face on face, yawed 45 degrees: the octagon's 8 corners, all at the overlap") {
    const auto c = run(q0, Quat(Eigen::AngleAxisd(kPi / 4, Vec3::UnitZ())), 2 * h - delta);
    REQUIRE(c.size() == 8);
    for (const auto& p : c) CHECK(std::abs(p.depth - delta) < 1e-12);
  }
  SECTION("crossed edges: one point at the overlap") {
    const Quat qa(Eigen::AngleAxisd(kPi / 4, Vec3::UnitX()));
    const Quat qb(Eigen::AngleAxisd(kPi / 4, Vec3::UnitY()));
    const double reach = h * std::sqrt(2.0);
    const auto c = run(qa, qb, 2 * reach - delta);
    REQUIRE(c.size() == 1);
    CHECK(std::abs(c[0].depth - delta) < 1e-12);
    CHECK(std::abs(c[0].normal.z() - 1) < 1e-12);  // from a towards b (above it), not flipped
  }
  SECTION("a tilted face: depths fall linearly across the patch") {
    const double tilt = 0.002;
    const auto c = run(q0, Quat(Eigen::AngleAxisd(tilt, Vec3::UnitX())), 2 * h - delta);
    REQUIRE(c.size() >= 2);
    for (const auto& p : c) {
      // Depth of a corner of B's bottom face below A's top face (z = h).
      const double expect = h - (p.point.z() - 0.5 * p.depth);
      CHECK(std::abs(p.depth - expect) < 1e-12);
      CHECK(p.depth > 0);
    }
  }
}

TEST_CASE("sharp dice pairs: penetration depth and normal equal the Minkowski difference's",
          "[manifold]") {
  // An independent reference: the hull of all vertex differences a - b is the Minkowski
  // difference A - B; the pair overlaps iff it holds the origin, and the penetration depth is
  // the origin's distance to its nearest face, whose normal is the contact normal.
  const DieKind kinds[] = {DieKind::D4, DieKind::D6, DieKind::D8, DieKind::D10, DieKind::D20};
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u01(0, 1);
  std::normal_distribution<double> g(0, 1);
  auto randomQuat = [&] { return Quat(g(rng), g(rng), g(rng), g(rng)).normalized(); };
  int tested = 0;
  double worstDepth = 0, worstNormal = 0;
  for (int ia = 0; ia < 5; ++ia)
    for (int ib = ia; ib < 5; ++ib) {
      const ConvexPolyhedron ca = sharpDie(kinds[ia], seedDie(kinds[ia]).volume);
      const ConvexPolyhedron cb = sharpDie(kinds[ib], seedDie(kinds[ib]).volume);
      for (int trial = 0; trial < 8; ++trial) {
        const Quat qa = randomQuat(), qb = randomQuat();
        const Vec3 dir = Vec3(g(rng), g(rng), g(rng)).normalized();
        PosedPolyhedron A, B;
        posePolyhedron(ca, 0, qa, Vec3::Zero(), A);
        // Reference depth (negative: separated) and normal with B at s * dir.
        auto ref = [&](double s, Vec3* normal, double* gap) {
          PosedPolyhedron Bs;
          posePolyhedron(cb, 0, qb, s * dir, Bs);
          std::vector<Vec3> diff;
          for (const Vec3& a : A.verts)
            for (const Vec3& b : Bs.verts) diff.push_back(a - b);
          const ConvexPolyhedron M = ConvexPolyhedron::fromPoints(diff);
          double best = 1e300, second = 1e300;
          for (const PolyFace& f : M.faces()) {
            if (f.offset < best) {
              second = best, best = f.offset;
              if (normal) *normal = f.normal;
            } else if (f.offset < second) {
              second = f.offset;
            }
          }
          if (gap) *gap = second - best;
          return best;
        };
        // Exit distance along dir, then the distance that gives the wanted overlap.
        double lo = 0, hi = 0.1;
        for (int k = 0; k < 100; ++k)
          ((ref(0.5 * (lo + hi), nullptr, nullptr) > 0) ? lo : hi) = 0.5 * (lo + hi);
        const double exit = hi;
        const double want = std::pow(10.0, -6 + u01(rng) * std::log10(500.0));
        lo = exit - 0.004, hi = exit;
        for (int k = 0; k < 100; ++k)
          ((ref(0.5 * (lo + hi), nullptr, nullptr) > want) ? lo : hi) = 0.5 * (lo + hi);
        const double s = 0.5 * (lo + hi);
        Vec3 n = Vec3::Zero();
        double gap;
        const double depth = ref(s, &n, &gap);
        if (std::abs(depth - want) > 1e-10 * want + 1e-15) continue;  // not monotone here: skip
        posePolyhedron(cb, 0, qb, s * dir, B);
        std::vector<ContactPoint> pts;
        sharpPairContacts(A, B, pts);
        INFO(seedDie(kinds[ia]).name << " - " << seedDie(kinds[ib]).name << " trial " << trial
                                     << ", overlap " << want << " m");
        REQUIRE_FALSE(pts.empty());  // no missed contact
        double deepest = -1e300;
        Vec3 dn = Vec3::Zero();
        for (const ContactPoint& p : pts) {
          CHECK(p.depth >= -1e-12);  // every patch point is in both bodies' overlap
          if (p.depth > deepest) deepest = p.depth, dn = p.normal;
        }
        worstDepth = std::max(worstDepth, std::abs(deepest - depth));
        CHECK(std::abs(deepest - depth) < 1e-9);
        if (gap > 1e-7) {  // a unique nearest face: the normal is defined
          worstNormal = std::max(worstNormal, 1 - std::abs(dn.dot(n)));
          CHECK(std::abs(dn.dot(n)) > 1 - 1e-9);
        }
        // Separated by the same amount: no spurious contact.
        PosedPolyhedron Bout;
        posePolyhedron(cb, 0, qb, (exit + want) * dir, Bout);
        std::vector<ContactPoint> none;
        sharpPairContacts(A, Bout, none);
        CHECK(none.empty());
        ++tested;
      }
    }
  INFO("worst depth error " << worstDepth << " m, worst 1 - |n . n_ref| " << worstNormal);
  CHECK(tested >= 100);  // of 120 configurations
}
