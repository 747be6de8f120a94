// The exact overlap of two sharp convex polyhedra (collision/overlap.h) against an
// independent oracle: the overlap's corners found by brute force (every triple of the two
// solids' face planes, kept where it satisfies all of them), their convex hull (Qhull) and
// its exact moments; the vector areas against that hull's faces on each solid's planes, and
// against finite differences of the volume (the force and torque of an energy w(V) are its
// gradient only if dV = S_B . d and dV = theta . (M_B - c x S_B)).
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "collision/overlap.h"
#include "geometry/dice.h"
#include "geometry/hull.h"
#include "geometry/mass_properties.h"

using namespace facet;

namespace {

Quat randomQuat(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  Quat q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  return q;
}

struct Plane {
  Vec3 n;
  double d;
  int side;  // 0: a's, 1: b's
};

struct Oracle {
  bool ok = false, unresolved = false;
  double volume = 0;
  Vec3 centroid = Vec3::Zero(), area_a = Vec3::Zero(), area_b = Vec3::Zero();
};

// The overlap by brute force: corners from plane triples, hull, moments; each hull face's
// vector area to the solid whose plane it lies in.
Oracle oracle(const std::vector<Plane>& planes, double scale) {
  std::vector<Vec3> corners;
  const double tol = 1e-10 * scale;
  for (size_t i = 0; i < planes.size(); ++i)
    for (size_t j = i + 1; j < planes.size(); ++j)
      for (size_t k = j + 1; k < planes.size(); ++k) {
        Mat3 A;
        A.row(0) = planes[i].n, A.row(1) = planes[j].n, A.row(2) = planes[k].n;
        if (std::abs(A.determinant()) < 1e-9) continue;
        const Vec3 x = A.inverse() * Vec3(planes[i].d, planes[j].d, planes[k].d);
        bool inside = true;
        for (const Plane& p : planes) inside = inside && p.n.dot(x) <= p.d + tol;
        if (inside) corners.push_back(x);
      }
  Oracle o;
  if (corners.size() < 4) return o;
  // About the corners' mean, so that the moments keep their digits far from the origin.
  Vec3 c0 = Vec3::Zero();
  for (const Vec3& x : corners) c0 += x;
  c0 /= static_cast<double>(corners.size());
  for (Vec3& x : corners) x -= c0;
  ConvexPolyhedron h;
  try {
    h = ConvexPolyhedron::fromPoints(corners, 1e-9);
  } catch (const std::exception&) {
    return o;  // flat: no volume
  }
  const Moments m = polyhedronMoments(h);
  o.ok = true;
  o.volume = m.volume;
  o.centroid = m.first / m.volume + c0;
  for (size_t f = 0; f < h.faces().size(); ++f) {
    const PolyFace& face = h.faces()[f];
    // The plane it lies in: the closest in normal and offset.
    int side = -1;
    double best = 1e300;
    for (const Plane& p : planes) {
      const double miss =
          (face.normal - p.n).norm() + std::abs(face.offset + face.normal.dot(c0) - p.d) / scale;
      if (miss < best) best = miss, side = p.side;
    }
    if (best > 1e-6) {
      o.unresolved = true;  // a sliver face whose plane the hull did not resolve
      return o;
    }
    (side == 0 ? o.area_a : o.area_b) += h.faceArea(static_cast<int>(f)) * face.normal;
  }
  return o;
}

std::vector<Plane> planesOf(const PosedPolyhedron& a, const PosedPolyhedron& b) {
  std::vector<Plane> out;
  for (size_t f = 0; f < a.normals.size(); ++f) out.push_back({a.normals[f], a.offsets[f], 0});
  for (size_t f = 0; f < b.normals.size(); ++f) out.push_back({b.normals[f], b.offsets[f], 1});
  return out;
}

const DieKind kKinds[] = {DieKind::D4, DieKind::D6, DieKind::D8, DieKind::D10, DieKind::D20};

}  // namespace

TEST_CASE("overlap of sharp dice: volume, centroid and vector areas against brute force",
          "[overlap]") {
  // 3000 random pairs of every two kinds of die, centres 0.3 to 1 times the sum of their
  // bounding radii apart: deep overlaps, shallow ones, vertex-sized ones and none.
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> u(0, 1);
  int compared = 0, tiny = 0, unresolved = 0;
  double worst_v = 0, worst_c = 0, worst_s = 0;
  for (int n = 0; n < 3000; ++n) {
    const DieKind ka = kKinds[n % 5], kb = kKinds[(n / 5) % 5];
    const ConvexPolyhedron ca = sharpDie(ka, seedDie(ka).volume);
    const ConvexPolyhedron cb = sharpDie(kb, seedDie(kb).volume);
    const double reach = ca.boundingRadius() + cb.boundingRadius();
    Vec3 dir(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    dir.normalize();
    const Vec3 xb = (0.3 + 0.7 * u(rng)) * reach * dir + Vec3(0.3, -0.1, 0.2);
    PosedPolyhedron A, B;
    posePolyhedron(ca, 0, randomQuat(rng), Vec3(0.3, -0.1, 0.2), A);
    posePolyhedron(cb, 0, randomQuat(rng), xb, B);
    const Overlap o = polyhedronOverlap(A, B);
    // The prefilter (faces and planes that cannot contribute dropped unclipped, a pair apart
    // by a face plane returned at once) changes the work, not the result: the same bits as
    // the first implementation's order.
    const Overlap o0 = polyhedronOverlap(A, B, false);
    CHECK(o.volume == o0.volume);
    CHECK(o.pieces == o0.pieces);
    CHECK((o.centroid.array() == o0.centroid.array()).all());
    CHECK((o.area_a.array() == o0.area_a.array()).all());
    CHECK((o.area_b.array() == o0.area_b.array()).all());
    CHECK((o.moment_a.array() == o0.moment_a.array()).all());
    CHECK((o.moment_b.array() == o0.moment_b.array()).all());
    const Oracle r = oracle(planesOf(A, B), reach);
    if (r.unresolved) {
      ++unresolved;
      CHECK(o.volume == Approx(r.volume).epsilon(1e-8));
      continue;
    }
    if (!r.ok || r.volume < 1e-14) {
      // No overlap, or under 1e-5 mm^3: to round-off of the plane triples.
      CHECK(std::abs(o.volume - (r.ok ? r.volume : 0)) < 1e-16);
      continue;
    }
    ++compared;
    if (r.volume < 1e-9) ++tiny;  // under 1 mm^3
    const double len = std::cbrt(r.volume), area = len * len;
    worst_v = std::max(worst_v, std::abs(o.volume / r.volume - 1));
    worst_c = std::max(worst_c, (o.centroid - r.centroid).norm() / len);
    worst_s = std::max(worst_s,
                       std::max((o.area_a - r.area_a).norm(), (o.area_b - r.area_b).norm()) / area);
    CHECK(o.volume == Approx(r.volume).epsilon(1e-8));
    CHECK((o.centroid - r.centroid).norm() < 1e-8 * len);
    CHECK((o.area_a - r.area_a).norm() < 1e-8 * area);
    CHECK((o.area_b - r.area_b).norm() < 1e-8 * area);
    CHECK((o.area_a + o.area_b).norm() < 1e-9 * area);  // the two pieces close a surface
  }
  INFO("compared " << compared << " overlapping pairs, " << unresolved
                   << " with a sliver face of the oracle's hull (volume only) (" << tiny
                   << " under 1 mm^3); worst: volume " << worst_v << ", centroid " << worst_c
                   << " of its size, vector area " << worst_s << " of its area");
  CHECK(compared > 1000);
  CHECK(unresolved < 30);
  CHECK(tiny > 50);
}

TEST_CASE("overlap volume: its gradient is the vector area and the moment", "[overlap]") {
  // Central differences of V under translation and rotation of B against S_B and
  // M_B - c x S_B, for random pairs of d6 and d20 and of d4 and d10.
  std::mt19937_64 rng(7);
  for (const auto& [ka, kb] :
       {std::pair{DieKind::D6, DieKind::D20}, std::pair{DieKind::D4, DieKind::D10}}) {
    const ConvexPolyhedron ca = sharpDie(ka, seedDie(ka).volume);
    const ConvexPolyhedron cb = sharpDie(kb, seedDie(kb).volume);
    const double reach = ca.boundingRadius() + cb.boundingRadius();
    int tested = 0;
    for (int n = 0; n < 200 && tested < 60; ++n) {
      const Quat qa = randomQuat(rng), qb = randomQuat(rng);
      const Vec3 xb = 0.4 * reach * randomQuat(rng).toRotationMatrix().col(0);
      PosedPolyhedron A, B;
      posePolyhedron(ca, 0, qa, Vec3::Zero(), A);
      posePolyhedron(cb, 0, qb, xb, B);
      const Overlap o = polyhedronOverlap(A, B);
      if (o.volume < 1e-9) continue;
      ++tested;
      const double h = 1e-7;  // (m) and (rad)
      const auto volumeAt = [&](const Quat& q, const Vec3& x) {
        PosedPolyhedron Bm;
        posePolyhedron(cb, 0, q, x, Bm);
        return polyhedronOverlap(A, Bm).volume;
      };
      const Vec3 torque_arm = o.moment_b - xb.cross(o.area_b);
      for (int k = 0; k < 3; ++k) {
        const Vec3 e = Vec3::Unit(k);
        const double dvdx = (volumeAt(qb, xb + h * e) - volumeAt(qb, xb - h * e)) / (2 * h);
        CHECK(dvdx == Approx(o.area_b[k]).margin(1e-6 * o.area_b.norm()));
        const Quat rp(Eigen::AngleAxisd(h, e)), rm(Eigen::AngleAxisd(-h, e));
        const double dvdt = (volumeAt(rp * qb, xb) - volumeAt(rm * qb, xb)) / (2 * h);
        CHECK(dvdt == Approx(torque_arm[k]).margin(1e-6 * torque_arm.norm() + 1e-14));
      }
    }
    CHECK(tested >= 30);
  }
}

TEST_CASE("overlap with a plane wall: a face sunk by d, a vertex, against brute force",
          "[overlap]") {
  const ConvexPolyhedron cube = sharpDie(DieKind::D6, seedDie(DieKind::D6).volume);
  const double e = std::cbrt(seedDie(DieKind::D6).volume);  // edge (m)
  // Flat on the floor z <= 0, sunk by 0.1 mm: V = e^2 d, S_B = e^2 z, centroid at -d / 2.
  PosedPolyhedron A;
  posePolyhedron(cube, 0, Quat::Identity(), Vec3(0.01, 0.02, e / 2 - 1e-4), A);
  const Overlap o = halfSpaceOverlap(A, Vec3::UnitZ(), 0);
  CHECK(o.volume == Approx(e * e * 1e-4).epsilon(1e-10));
  CHECK((o.area_b - e * e * Vec3::UnitZ()).norm() < 1e-12);
  CHECK((o.area_a + o.area_b).norm() < 1e-15);
  CHECK((o.centroid - Vec3(0.01, 0.02, -0.5e-4)).norm() < 1e-12);
  // Random poses of every die against tilted planes, against the brute force.
  std::mt19937_64 rng(3);
  int compared = 0;
  for (int n = 0; n < 500; ++n) {
    const DieKind k = kKinds[n % 5];
    const ConvexPolyhedron c = sharpDie(k, seedDie(k).volume);
    posePolyhedron(c, 0, randomQuat(rng), Vec3(0, 0, 0.002), A);
    const Vec3 nrm = (Vec3::UnitZ() + 0.3 * randomQuat(rng).toRotationMatrix().col(2)).normalized();
    const Overlap w = halfSpaceOverlap(A, nrm, 0);
    std::vector<Plane> planes = planesOf(A, A);
    planes.resize(A.normals.size());
    planes.push_back({nrm, 0, 1});
    const Oracle r = oracle(planes, c.boundingRadius());
    if (!r.ok || r.volume < 1e-15) {
      CHECK(w.volume < 1e-15);
      continue;
    }
    ++compared;
    const double len = std::cbrt(r.volume);
    CHECK(w.volume == Approx(r.volume).epsilon(1e-8));
    CHECK((w.centroid - r.centroid).norm() < 1e-8 * len);
    CHECK((w.area_b - r.area_b).norm() < 1e-8 * len * len);
    CHECK((w.area_a + w.area_b).norm() < 1e-9 * len * len);
  }
  CHECK(compared > 300);
}
