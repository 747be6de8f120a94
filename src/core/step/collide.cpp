// Stage: collide (broadphase, narrowphase, manifold). Bullet proposes candidate pairs from
// bounding-sphere AABBs; a bounding-sphere prefilter and the closed forms settle spheres and
// planes at once; rounded polyhedron pairs get a contact direction (last step's normal, or
// Bullet's GJK) and then their exact manifold (collision/exact_manifold.h).
#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "collision/collision_world.h"
#include "collision/exact_manifold.h"
#include "collision/overlap.h"
#include "collision/sphere_contacts.h"
#include "contact/volume_law.h"
#include "core/bodies.h"
#include "core/parallel.h"
#include "core/step/stages.h"
#include "core/workspace.h"

namespace facet {
namespace {

// The overlap guard's length: max_overlap_fraction of the smaller particle's size. Against a
// wall (a body that is not dynamic) the particle's own size, whatever the wall's thickness: a
// particle of size r comes out through a wall of half-thickness h only at a depth of r + h,
// so a thin wall needs no tighter guard, and the seed study's soft springs press a 2 cm
// sphere falling 0.5 m (3.1 m/s) about 1 mm into its gate, whose half-thickness of 5 mm gave a
// limit of 1 mm until 2026-12-24.
double overlapLimit(const Model& model, int a, int b) {
  const bool da = model.bodies[a].mobility == Mobility::Dynamic;
  const bool db = model.bodies[b].mobility == Mobility::Dynamic;
  const double size =
      da == db ? std::min(model.bodySize(a), model.bodySize(b)) : model.bodySize(da ? a : b);
  return size * model.options.max_overlap_fraction;
}

// The contacts of one pair, appended to `points` (and `pairs` when there are any; a volume
// law pair's overlap to `overlaps`). `dir` guides a rounded polyhedron pair's manifold
// (a -> b). Reads ws.posed() only for bodies already posed this step when called from the
// parallel manifold loop.
void detectPair(const Model& model, const State& state, Workspace& ws, int a, int b,
                const Vec3* dir, std::vector<ContactPoint>& points, std::vector<ContactPair>& pairs,
                std::vector<Overlap>& overlaps, double* gap = nullptr,
                const EdgeList* reuse = nullptr, EdgeShortlist* fresh = nullptr) {
  const Shape& sa = model.shapes[model.bodies[a].shape];
  const Shape& sb = model.shapes[model.bodies[b].shape];
  const double reach = model.cohesionReach();
  const int first = static_cast<int>(points.size());
  ContactPoint c;
  // Sharp solids under the volume law: the exact overlap, one record.
  if (usesVolumeLaw(model.options, sa, sb,
                    model.pairs().get(model.bodies[a].material, model.bodies[b].material).law)) {
    const bool sharp_b = isSharpSolid(sb);
    Overlap o;
    double vol_b = 0;
    if (sharp_b) {
      // Found apart, the pair's gap lets the next steps skip it until the bodies could have
      // closed it (manifold(): pairs that cannot touch yet).
      o = polyhedronOverlap(ws.posed(model, state, a), ws.posed(model, state, b), true, gap);
      vol_b = sb.volume;
    } else {
      const Vec3 m = state.q[b] * Vec3::UnitZ();
      o = halfSpaceOverlap(ws.posed(model, state, a), m, m.dot(state.x[b]));
    }
    if (o.volume <= 0) return;
    const double area = o.area_a.norm();
    c.point = overlapAxisPoint(o);
    c.normal = area > 0 ? Vec3(o.area_a / area) : Vec3::UnitZ();
    c.depth = o.volume / volumeLawArea(sa.volume, vol_b);
    c.key = 0;
    points.push_back(c);
    ContactPair cp{a, b, first, 1};
    cp.volume = true;
    cp.overlap = static_cast<int>(overlaps.size());
    overlaps.push_back(o);
    pairs.push_back(cp);
    const double limit = overlapLimit(model, a, b);
    if (c.depth > limit) {
      std::ostringstream s;
      s << "overlap volume " << o.volume << " m^3 between body " << a << " (" << sa.name
        << ") and body " << b << " (" << sb.name << "), a depth " << c.depth
        << " m over the pair's reference area, exceeds the limit " << limit
        << " m (max_overlap_fraction of the smaller particle's size, against a wall of the "
           "particle's); the time step is too large or the impact too fast for this stiffness";
      blowUp(state, s.str());
    }
    return;
  }
  auto planeOf = [&](int i, Vec3& m, double& off) {
    m = state.q[i] * Vec3::UnitZ();
    off = m.dot(state.x[i]);
  };
  if (isRound(sa.type) && isRound(sb.type)) {
    if (sphereSphere(state.x[a], sa.sweep_radius, state.x[b], sb.sweep_radius, reach, c))
      points.push_back(c);
  } else if (isRound(sa.type) && sb.type == ShapeType::Plane) {
    Vec3 m;
    double off;
    planeOf(b, m, off);
    if (spherePlane(state.x[a], sa.sweep_radius, m, off, reach, c)) points.push_back(c);
  } else if (isRound(sa.type) && sb.type == ShapeType::Polyhedron) {
    if (spherePolyhedron(state.x[a], sa.sweep_radius, ws.posed(model, state, b), reach, c))
      points.push_back(c);
  } else if (sa.type == ShapeType::Polyhedron && isRound(sb.type)) {
    if (spherePolyhedron(state.x[b], sb.sweep_radius, ws.posed(model, state, a), reach, c)) {
      c.normal = -c.normal;
      points.push_back(c);
    }
  } else if (sa.type == ShapeType::Polyhedron && sb.type == ShapeType::Plane) {
    Vec3 m;
    double off;
    planeOf(b, m, off);
    planeContacts(ws.posed(model, state, a), m, off, reach, points);
  } else if (sa.type == ShapeType::Polyhedron && sb.type == ShapeType::Polyhedron) {
    const PosedPolyhedron& A = ws.posed(model, state, a);
    const PosedPolyhedron& B = ws.posed(model, state, b);
    if (sa.sweep_radius == 0 && sb.sweep_radius == 0) {
      sharpPairContacts(A, B, points);
    } else {
      const Vec3 n = dir ? *dir : Vec3(state.x[b] - state.x[a]);
      const Vec3 nn = n.squaredNorm() > 0 ? n : Vec3::UnitZ();
      if (model.options.manifold == ManifoldMethod::Exhaustive)
        roundedPairContactsReference(A, B, nn, reach, points);
      else
        roundedPairContacts(A, B, nn, reach, points, gap, reuse, fresh);
    }
  }
  if (model.options.single_point && static_cast<int>(points.size()) - first > 1) {
    points[first] =
        points[first + deepestPoint(&points[first], static_cast<int>(points.size()) - first)];
    points.resize(first + 1);
  }
  const int count = static_cast<int>(points.size()) - first;
  if (count == 0) return;
  pairs.push_back({a, b, first, count});
  // The overlap guard: deeper than a fraction of the smaller particle (overlapLimit), or
  // rounded cores that intersect, means the step is too long for the stiffness.
  const double limit = overlapLimit(model, a, b);
  for (int k = first; k < first + count; ++k) {
    const double d = points[k].depth;
    const bool coreHit = sa.type == ShapeType::Polyhedron && sb.type == ShapeType::Polyhedron &&
                         (sa.sweep_radius > 0 || sb.sweep_radius > 0) &&
                         d >= sa.sweep_radius + sb.sweep_radius;
    if (d > limit || coreHit) {
      std::ostringstream s;
      s << "overlap " << d << " m between body " << a << " (" << sa.name << ") and body " << b
        << " (" << sb.name << ") exceeds ";
      if (coreHit)
        s << "the sum of their rounding radii " << sa.sweep_radius + sb.sweep_radius
          << " m (their cores intersect)";
      else
        s << "the limit " << limit
          << " m (max_overlap_fraction of the smaller particle's size, against a wall of the "
             "particle's)";
      s << "; the time step is too large or the impact too fast for this stiffness";
      blowUp(state, s.str());
    }
  }
}

// ManifoldMethod::Validate: the pair's points (points[first..], count) against full
// enumeration (every vertex, every edge pair, no slab): the same features, points and depths
// within 1e-12 m, normals within 1e-12. Throws std::logic_error naming the difference.
void validatePair(const Model& model, const State& state, Workspace& ws, int a, int b,
                  const ContactPoint* pts, int count) {
  const Shape& sa = model.shapes[model.bodies[a].shape];
  const Shape& sb = model.shapes[model.bodies[b].shape];
  if (sa.sweep_radius == 0 && sb.sweep_radius == 0) return;  // sharp pairs: one method
  std::vector<ContactPoint> ref;
  roundedPairContactsReference(ws.posed(model, state, a), ws.posed(model, state, b), Vec3::UnitZ(),
                               model.cohesionReach(), ref, false);
  std::vector<ContactPoint> got(pts, pts + count);
  if (model.options.single_point && ref.size() > 1)
    ref = {ref[deepestPoint(ref.data(), static_cast<int>(ref.size()))]};
  auto byKey = [](const ContactPoint& p, const ContactPoint& q) { return p.key < q.key; };
  std::sort(ref.begin(), ref.end(), byKey);
  std::sort(got.begin(), got.end(), byKey);
  std::ostringstream s;
  s << "manifold validation, step " << state.step << ", bodies " << a << " and " << b << ": ";
  if (ref.size() != got.size()) {
    s << got.size() << " points, full enumeration finds " << ref.size();
    throw std::logic_error(s.str());
  }
  for (size_t k = 0; k < ref.size(); ++k) {
    const double dp = (ref[k].point - got[k].point).norm();
    const double dd = std::abs(ref[k].depth - got[k].depth);
    const double dn = (ref[k].normal - got[k].normal).norm();
    if (ref[k].key != got[k].key || dp > 1e-12 || dd > 1e-12 || dn > 1e-12) {
      s << "feature " << got[k].key << " against " << ref[k].key << ", point off by " << dp
        << " m, depth by " << dd << " m, normal by " << dn;
      throw std::logic_error(s.str());
    }
  }
}

// Runs detect(t, points, pairs, overlaps) for t in [0, n) in parallel blocks, each appending
// to its own lists, then appends the blocks' lists to ws.points, ws.pairs and ws.overlaps in
// block order: the order of the serial loop. The blocks' bounds follow the pairs' measured costs
// (core/parallel.h).
template <class Detect>
void inBlocks(Workspace& ws, int threads, size_t n, std::vector<double>& share, Detect&& detect) {
  if (threads <= 1) {  // straight into the lists
    for (size_t t = 0; t < n; ++t) detect(t, ws.points, ws.pairs, ws.overlaps);
    return;
  }
  if (ws.blocks.size() < static_cast<size_t>(ws.threads)) ws.blocks.resize(ws.threads);
  int blocks = 1;
  forBlocks(
      threads, n,
      [&](size_t begin, size_t end, int k) {
        Workspace::BlockLists& own = ws.blocks[k];
        own.points.clear();
        own.pairs.clear();
        own.overlaps.clear();
        for (size_t t = begin; t < end; ++t) detect(t, own.points, own.pairs, own.overlaps);
      },
      &blocks, &share);
  for (int k = 0; k < blocks; ++k) {
    const int offset = static_cast<int>(ws.points.size());
    const int overlap_offset = static_cast<int>(ws.overlaps.size());
    const Workspace::BlockLists& own = ws.blocks[k];
    ws.points.insert(ws.points.end(), own.points.begin(), own.points.end());
    ws.overlaps.insert(ws.overlaps.end(), own.overlaps.begin(), own.overlaps.end());
    for (ContactPair cp : own.pairs) {
      cp.first += offset;
      if (cp.overlap >= 0) cp.overlap += overlap_offset;
      ws.pairs.push_back(cp);
    }
  }
}

// Poses every active polyhedron at the state (static walls were posed once), in parallel
// blocks of bodies, before the narrowphase and the manifold read them.
void poseBodies(const Model& model, const State& state, Workspace& ws) {
  forBlocks(
      ws.pose_threads, model.bodies.size(),
      [&](size_t begin, size_t end, int) {
        for (size_t i = begin; i < end; ++i)
          if (model.shapes[model.bodies[i].shape].type == ShapeType::Polyhedron && state.active[i])
            ws.posed(model, state, static_cast<int>(i));
      },
      nullptr, &ws.pose_share);
}

// Whether particle p's bounding sphere, widened by `margin` (m), reaches the polyhedron of
// wall piece w.
bool reachesWall(const Model& model, const State& state, Workspace& ws, int p, int w,
                 double margin) {
  const PosedPolyhedron& W = ws.posed(model, state, w);
  Vec3 q;
  int kind, index;
  const double r = model.shapes[model.bodies[p].shape].bounding_radius + W.radius + margin;
  return closestOnCore(W, state.x[p], q, kind, index) < r;
}

// Whether a candidate pair found at a Verlet list's rebuild could come within reach before
// the next one: each dynamic body moves less than skin / 2 until then (collision_world.h),
// so two particles whose bounding spheres are farther apart than reach + skin, or a particle
// whose bounding sphere is that far from a still wall's polyhedron, cannot.
bool mayTouch(const Model& model, const State& state, Workspace& ws, int a, int b) {
  if (!state.active[a] || !state.active[b]) return false;  // a change of these rebuilds
  const Body& ba = model.bodies[a];
  const Body& bb = model.bodies[b];
  const Shape& sa = model.shapes[ba.shape];
  const Shape& sb = model.shapes[bb.shape];
  const double margin = model.cohesionReach() + ws.skin;
  if (ba.mobility == Mobility::Dynamic && bb.mobility == Mobility::Dynamic)
    return (state.x[a] - state.x[b]).norm() < sa.bounding_radius + sb.bounding_radius + margin;
  const bool wall_b = bb.mobility == Mobility::Static;
  const int p = wall_b ? a : b, w = wall_b ? b : a;
  if (model.bodies[w].mobility != Mobility::Static ||
      model.shapes[model.bodies[w].shape].type != ShapeType::Polyhedron)
    return true;
  return reachesWall(model, state, ws, p, w, margin);
}

void broadphase(const Model& model, const State& state, Workspace& ws) {
  const bool skin = ws.skin > 0;
  // A Verlet list is rebuilt when a body is activated or removed as well as when one moves.
  const bool changed = skin && ws.list_active != state.active;
  if (!ws.collision->candidatePairs(state.x, state.q, state.step == 0, ws.candidates, changed))
    return;
  if (!skin) return;
  ws.list_active = state.active;
  size_t kept = 0;
  for (const auto& [a, b] : ws.candidates)
    if (mayTouch(model, state, ws, a, b)) ws.candidates[kept++] = {a, b};
  ws.candidates.resize(kept);
}

// Adds to each body's travel a bound on how far any of its points moved since the last
// collide stage: |dx| + 2 |sin(theta / 2)| r, the chord of the rotation dq at the bounding
// radius r. From the poses themselves, so a pose set between steps counts too.
void updateTravel(const Model& model, const State& state, Workspace& ws) {
  for (size_t i = 0; i < model.bodies.size(); ++i) {
    const Quat dq = state.q[i] * ws.travel_q[i].conjugate();
    const double r = model.shapes[model.bodies[i].shape].bounding_radius;
    ws.travel[i] += (state.x[i] - ws.travel_x[i]).norm() + 2 * dq.vec().norm() * r;
    ws.travel_x[i] = state.x[i];
    ws.travel_q[i] = state.q[i];
  }
}

// A reader of a list sorted by key, for queries in ascending key order: each advance is
// amortised O(1), where a hash map would hash and a search would halve every time.
template <class Entry>
class SortedCursor {
 public:
  explicit SortedCursor(const std::vector<Entry>& v) : v_(v) {}
  const Entry* find(uint64_t key) {
    while (i_ < v_.size() && keyOf(v_[i_]) < key) ++i_;
    return i_ < v_.size() && keyOf(v_[i_]) == key ? &v_[i_] : nullptr;
  }

 private:
  static uint64_t keyOf(const PairDirection& e) { return e.key; }
  static uint64_t keyOf(const std::pair<uint64_t, double>& e) { return e.first; }
  static uint64_t keyOf(const Workspace::Shortlist& e) { return e.key; }
  const std::vector<Entry>& v_;
  size_t i_ = 0;
};

// The skip test: the pair was measured apart and has not moved enough since to touch
// (skip_until: the travels' sum at which it could). The margin (1e-9 m and 1e-12 of the
// travels) covers the rounding of the sums.
bool cannotTouchYet(const Workspace& ws, int a, int b, double skip_until) {
  const double moved = ws.travel[a] + ws.travel[b];
  return moved + 1e-9 + 1e-12 * moved < skip_until;
}

// Spheres and planes get their contacts here; polyhedron pairs a direction, for the manifold.
void narrowphase(const Model& model, const State& state, Workspace& ws) {
  const double time = state.time;
  const double reach = model.cohesionReach();
  ws.polyhedron_pairs.clear();
  SortedCursor<PairDirection> normals(state.contact_normal);
  SortedCursor<std::pair<uint64_t, double>> skips(ws.skip_until);
  for (const auto& [a, b] : ws.candidates) {
    const Body& ba = model.bodies[a];
    const Body& bb = model.bodies[b];
    if (ba.removed_at <= time || bb.removed_at <= time) continue;
    if (!state.active[a] || !state.active[b]) continue;
    const Shape& sa = model.shapes[ba.shape];
    const Shape& sb = model.shapes[bb.shape];
    if (ba.mobility == Mobility::Dynamic && bb.mobility == Mobility::Dynamic) {
      const double r = sa.bounding_radius + sb.bounding_radius + reach;
      if ((state.x[a] - state.x[b]).squaredNorm() >= r * r) continue;
    }
    if (sa.type == ShapeType::Polyhedron && sb.type == ShapeType::Polyhedron) {
      // A polyhedron and a wall piece: the same test, the particle's bounding sphere against
      // the piece, so that which pairs keep a contact direction in the state is decided by
      // geometry, not by which AABBs the broadphase happened to pair (a Verlet list pairs
      // more).
      if ((ba.mobility == Mobility::Dynamic) != (bb.mobility == Mobility::Dynamic)) {
        const bool wall_b = bb.mobility != Mobility::Dynamic;
        if (!reachesWall(model, state, ws, wall_b ? a : b, wall_b ? b : a, reach)) continue;
      }
      Vec3 n = Vec3::Zero();
      double dist;
      const uint64_t key = historyKey(a, b, 0);
      bool skipped = false;
      if (sa.sweep_radius == 0 && sb.sweep_radius == 0) {
        n = Vec3::Zero();
      } else if (const PairDirection* last = normals.find(key)) {
        n = last->normal;
        const auto* skip = ws.skip_separated ? skips.find(key) : nullptr;
        skipped = skip && cannotTouchYet(ws, a, b, skip->second);
        if (skipped && model.options.manifold == ManifoldMethod::Validate)
          validatePair(model, state, ws, a, b, nullptr, 0);
      } else if (!ws.collision->gjkDirection(a, b, state.x[a], state.q[a], state.x[b], state.q[b],
                                             n, dist)) {
        n = state.x[b] - state.x[a];
      }
      ws.polyhedron_pairs.push_back({a, b, n, skipped});
      continue;
    }
    detectPair(model, state, ws, a, b, nullptr, ws.points, ws.pairs, ws.overlaps);
  }
  // Planes (half-spaces) against every particle: a bounding-sphere test, then the pairs'
  // contacts, in parallel blocks.
  ws.plane_pairs.clear();
  for (int p : model.planes()) {
    const Body& bp = model.bodies[p];
    if (bp.removed_at <= time || !state.active[p]) continue;
    const Vec3 m = state.q[p] * Vec3::UnitZ();
    const double off = m.dot(state.x[p]);
    for (size_t i = 0; i < model.bodies.size(); ++i) {
      if (!moves(model, state, i)) continue;
      if (m.dot(state.x[i]) - off >= model.shapes[model.bodies[i].shape].bounding_radius + reach)
        continue;
      ws.plane_pairs.emplace_back(static_cast<int>(i), p);
    }
  }
  inBlocks(ws, ws.pose_threads, ws.plane_pairs.size(), ws.plane_share,
           [&](size_t t, std::vector<ContactPoint>& points, std::vector<ContactPair>& pairs,
               std::vector<Overlap>& overlaps) {
             const auto [i, p] = ws.plane_pairs[t];
             detectPair(model, state, ws, i, p, nullptr, points, pairs, overlaps);
           });
}

// Appends pair cp of ws (its points too, renumbered) to the lists that replace ws's.
void copyPair(const Workspace& ws, ContactPair cp, std::vector<ContactPair>& pairs,
              std::vector<ContactPoint>& points) {
  const int first = static_cast<int>(points.size());
  points.insert(points.end(), ws.points.begin() + cp.first,
                ws.points.begin() + cp.first + cp.count);
  cp.first = first;
  pairs.push_back(cp);
}

// Removes the pairs k with drop[k] set, and their points, keeping the others' order: in
// place when each pair's points follow the previous pair's (as the detection lays them out),
// else by copying.
void removePairs(Workspace& ws, const std::vector<char>& drop) {
  bool laid_out = true;
  for (size_t k = 0, next = 0; k < ws.pairs.size() && laid_out; ++k) {
    laid_out = ws.pairs[k].first == static_cast<int>(next);
    next += ws.pairs[k].count;
  }
  if (!laid_out) {
    std::vector<ContactPair> pairs;
    std::vector<ContactPoint> points;
    for (size_t k = 0; k < ws.pairs.size(); ++k)
      if (!drop[k]) copyPair(ws, ws.pairs[k], pairs, points);
    ws.pairs.swap(pairs);
    ws.points.swap(points);
    return;
  }
  size_t wp = 0;
  int wq = 0;
  for (size_t k = 0; k < ws.pairs.size(); ++k) {
    if (drop[k]) continue;
    ContactPair cp = ws.pairs[k];
    if (cp.first != wq) {  // wq < cp.first: the copy runs forward over what was dropped
      std::copy(ws.points.begin() + cp.first, ws.points.begin() + cp.first + cp.count,
                ws.points.begin() + wq);
      cp.first = wq;
    }
    wq += cp.count;
    ws.pairs[wp++] = cp;
  }
  ws.pairs.resize(wp);
  ws.points.resize(wq);
}

// Spheres (and discs) against mesh walls. Each triangle is a body of its own, so a sphere on
// an edge or a vertex that triangles share touches each of them at the same point, and a
// sphere over one triangle near its edge also touches the neighbour's edge, at a slant: forces
// a smooth surface does not have. The contacts kept are those in their feature's region of
// the mesh (the Voronoi regions of a polyhedral surface):
// - on a triangle's face: always;
// - on an edge: if no triangle lies across it, or the direction from the surface to the
//   sphere's centre does not point beyond the neighbour's side of the edge (a flat or
//   concave edge has no region of its own: its faces' contacts hold the sphere);
// - on a vertex: if no mesh edge at the vertex points towards the sphere's centre;
// and of contacts at one point with one normal, the first. A concave edge between nearly
// coplanar triangles (a tessellated curved wall seen from inside) would still hold the sphere
// with both faces, each at nearly the full overlap: twice the smooth surface's force. Of
// contacts whose normals are within kMeshSmoothDeg of each other, the deepest is kept: the
// mesh is taken as a smooth surface there, as its drawing meant (a real corner's faces meet
// at far more than that). Polyhedra against mesh walls: meshPolyhedra, below.
constexpr double kMeshSmoothDeg = 10;
void meshContacts(const Model& model, const State& state, Workspace& ws) {
  if (model.facets.empty()) return;
  struct Hit {
    size_t pair;
    int sphere, mesh;
    Vec3 q, u;  // closest point on the triangle; unit direction from it to the centre
    double depth;
    bool keep;
  };
  thread_local std::vector<Hit> hits;  // per-thread scratch: no allocation per step
  hits.clear();
  for (size_t k = 0; k < ws.pairs.size(); ++k) {
    const ContactPair& cp = ws.pairs[k];
    int sphere = cp.a, tri = cp.b;
    double sign = -1;  // the normal points from a to b
    if (model.facetOf(tri) < 0 || !isRound(model.shapes[model.bodies[sphere].shape].type)) {
      std::swap(sphere, tri);
      sign = 1;
      if (model.facetOf(tri) < 0 || !isRound(model.shapes[model.bodies[sphere].shape].type))
        continue;
    }
    const ContactPoint& c = ws.points[cp.first];
    const double r = model.shapes[model.bodies[sphere].shape].sweep_radius;
    const Vec3 u = sign * c.normal;
    const Vec3 q = state.x[sphere] - u * (r - c.depth);
    const MeshFacet& f = model.facets[model.facetOf(tri)];
    const std::vector<Vec3>& V = ws.posed(model, state, tri).verts;
    // Barycentric coordinates of q: which feature it lies on.
    const Vec3 e0 = V[1] - V[0], e1 = V[2] - V[0], w = q - V[0];
    const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1);
    const double den = d00 * d11 - d01 * d01;
    const double l1 = (d11 * w.dot(e0) - d01 * w.dot(e1)) / den;
    const double l2 = (d00 * w.dot(e1) - d01 * w.dot(e0)) / den;
    const double l[3] = {1 - l1 - l2, l1, l2};
    constexpr double eps = 1e-9;
    int zeros = 0, zero = -1, one = -1;
    for (int i = 0; i < 3; ++i) {
      if (l[i] <= eps) ++zeros, zero = i;
      if (l[i] >= 1 - eps) one = i;
    }
    bool keep = true;
    if (zeros == 1) {  // on edge k, from vertex k to k + 1, opposite vertex `zero`
      const int e = (zero + 1) % 3, nb = f.edge_neighbour[e];
      if (nb >= 0) {
        const Vec3 P = V[e], Q = V[(e + 1) % 3];
        const std::vector<Vec3>& W = ws.posed(model, state, nb).verts;
        Vec3 R = W[0];  // the neighbour's third corner: the one farthest from the edge
        const Vec3 t = (Q - P).normalized();
        double far = -1;
        for (const Vec3& x : W) {
          const double dist = ((x - P) - t * t.dot(x - P)).norm();
          if (dist > far) far = dist, R = x;
        }
        Vec3 out = (P - R) - t * t.dot(P - R);  // in the neighbour's plane, away from it
        out.normalize();
        keep = u.dot(out) >= -eps;
      }
    } else if (zeros == 2 && one >= 0) {  // on vertex `one`
      for (const auto& [body, j] : f.at_vertex[one]) {
        const std::vector<Vec3>& W = ws.posed(model, state, body).verts;
        for (int o : {(j + 1) % 3, (j + 2) % 3})
          if (u.dot(W[o] - W[j]) > eps * (W[o] - W[j]).norm()) keep = false;
      }
    }
    hits.push_back({k, sphere, f.mesh, q, u, c.depth, keep});
  }
  if (hits.empty()) return;
  // One contact per point and normal, per sphere and mesh.
  thread_local std::vector<size_t> order;
  order.resize(hits.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) {
    return std::tie(hits[x].sphere, hits[x].mesh) < std::tie(hits[y].sphere, hits[y].mesh);
  });
  const double smooth = std::cos(kMeshSmoothDeg * kPi / 180);
  for (size_t g0 = 0, g1 = 0; g0 < order.size(); g0 = g1) {
    const Hit& first = hits[order[g0]];
    for (g1 = g0 + 1; g1 < order.size() && hits[order[g1]].sphere == first.sphere &&
                      hits[order[g1]].mesh == first.mesh;
         ++g1) {
    }
    const double r = model.shapes[model.bodies[first.sphere].shape].sweep_radius;
    // One contact per point and normal: the first.
    for (size_t i = g0; i < g1; ++i) {
      Hit& h = hits[order[i]];
      for (size_t j = g0; h.keep && j < i; ++j) {
        const Hit& g = hits[order[j]];
        if (g.keep && (g.q - h.q).norm() <= 1e-9 * r + 1e-15 && g.u.dot(h.u) >= 1 - 1e-12)
          h.keep = false;
      }
    }
    // A smooth stretch of the mesh: of normals within kMeshSmoothDeg, the deepest (the first
    // of equal depths).
    for (size_t i = g0; i < g1; ++i) {
      Hit& h = hits[order[i]];
      for (size_t j = g0; h.keep && j < g1; ++j) {
        const Hit& g = hits[order[j]];
        if (j != i && g.keep && g.u.dot(h.u) >= smooth &&
            (g.depth > h.depth || (g.depth == h.depth && j < i)))
          h.keep = false;
      }
    }
  }
  thread_local std::vector<char> drop;
  drop.assign(ws.pairs.size(), 0);
  bool any = false;
  for (const Hit& h : hits)
    if (!h.keep) drop[h.pair] = 1, any = true;
  if (!any) return;
  removePairs(ws, drop);
}

// Polyhedra against mesh walls. To a die, each triangle is a wall of its own: resting across
// several triangles of a flat mesh, it was pushed by each with the patch of its whole face (2
// to 6 times the plane's force). The contacts of a particle with one mesh are grouped by the
// triangles' planes: triangles within kMeshSmoothDeg of the deepest contact's triangle are one
// smooth stretch, and two or more of them are replaced by the particle's contacts with the
// plane of that triangle, as against a plane wall (the patch law too). Only contacts through a
// triangle's face count (the deepest point pushing along its normal); a die in contact with a
// single triangle, or on edges, keeps its exact manifold. The plane extends past the
// stretch: a die across a flat mesh's rim and its interior at once is held as if the mesh
// went on.
void meshPolyhedra(const Model& model, const State& state, Workspace& ws) {
  ws.mesh_planes.clear();
  if (model.facets.empty()) return;
  struct Hit {
    size_t pair;
    int body, mesh;
    Vec3 n;  // the triangle's normal, towards the particle
    double off, depth;
    bool face;  // through the face: it may stand for a stretch
    int cluster;
  };
  std::vector<Hit> hits;
  for (size_t k = 0; k < ws.pairs.size(); ++k) {
    const ContactPair& cp = ws.pairs[k];
    const int f = model.facetOf(cp.b);
    if (f < 0 || model.shapes[model.bodies[cp.a].shape].type != ShapeType::Polyhedron ||
        model.bodies[cp.a].mobility != Mobility::Dynamic)
      continue;
    // Oriented by the push on the particle; a contact through the face (its deepest point
    // pushing along the face's normal, within kMeshSmoothDeg) may stand for a stretch, one on
    // edges only (a die on a convex edge or rim, at a slant) may only join one.
    const PosedPolyhedron& T = ws.posed(model, state, cp.b);
    const ContactPoint* pts = &ws.points[cp.first];
    const ContactPoint& deep = pts[deepestPoint(pts, cp.count)];
    const double along = -deep.normal.dot(T.normals[0]);
    const Vec3 n = along >= 0 ? T.normals[0] : Vec3(-T.normals[0]);
    const bool face = std::abs(along) >= std::cos(kMeshSmoothDeg * kPi / 180);
    hits.push_back({k, cp.a, model.facets[f].mesh, n, n.dot(state.x[cp.b]), deep.depth, face, -1});
  }
  if (hits.size() < 2) return;
  thread_local std::vector<size_t> order;
  order.resize(hits.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  // By particle and mesh, the deepest first (then pair order).
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) {
    const Hit &p = hits[x], &q = hits[y];
    return std::tie(p.body, p.mesh) < std::tie(q.body, q.mesh) ||
           (std::tie(p.body, p.mesh) == std::tie(q.body, q.mesh) && p.depth > q.depth);
  });
  const double smooth = std::cos(kMeshSmoothDeg * kPi / 180);
  std::vector<int> seeds;  // per cluster: the hit standing for it
  // Seeds: contacts through a face, deepest first; each other contact joins the first seed
  // whose triangle lies within kMeshSmoothDeg of its own (either side), or stays alone.
  for (size_t i = 0; i < order.size(); ++i) {
    Hit& h = hits[order[i]];
    if (!h.face) continue;
    for (size_t j = i; j-- > 0 && h.cluster < 0;) {
      const Hit& g = hits[order[j]];
      if (g.body != h.body || g.mesh != h.mesh) break;
      if (g.cluster >= 0 && seeds[g.cluster] == static_cast<int>(order[j]) &&
          g.n.dot(h.n) >= smooth)
        h.cluster = g.cluster;
    }
    if (h.cluster < 0) {
      h.cluster = static_cast<int>(seeds.size());
      seeds.push_back(static_cast<int>(order[i]));
    }
  }
  for (size_t i = 0, g0 = 0; i < order.size(); ++i) {
    Hit& h = hits[order[i]];
    if (i > 0 && (hits[order[i - 1]].body != h.body || hits[order[i - 1]].mesh != h.mesh))
      g0 = i;  // the first of this particle's contacts with this mesh
    if (h.cluster >= 0) continue;
    for (size_t j = g0; j < order.size() && h.cluster < 0; ++j) {
      const Hit& g = hits[order[j]];
      if (g.body != h.body || g.mesh != h.mesh) break;
      if (g.cluster >= 0 && seeds[g.cluster] == static_cast<int>(order[j]) &&
          std::abs(g.n.dot(h.n)) >= smooth)
        h.cluster = g.cluster;
    }
    if (h.cluster < 0) {  // alone: its exact manifold
      h.cluster = static_cast<int>(seeds.size());
      seeds.push_back(static_cast<int>(order[i]));
    }
  }
  std::vector<int> size(seeds.size(), 0);
  for (const Hit& h : hits) ++size[h.cluster];
  std::vector<int> replaced(ws.pairs.size(), -2);  // -2 keep; -1 drop; >= 0 cluster to emit
  bool any = false;
  for (const Hit& h : hits)
    if (size[h.cluster] >= 2) {
      replaced[h.pair] = seeds[h.cluster] == static_cast<int>(&h - hits.data()) ? h.cluster : -1;
      any = true;
    }
  if (!any) return;
  std::vector<ContactPair> pairs;
  std::vector<ContactPoint> points;
  const double reach = model.cohesionReach();
  for (size_t k = 0; k < ws.pairs.size(); ++k) {
    const ContactPair& cp = ws.pairs[k];
    if (replaced[k] == -1) continue;
    if (replaced[k] >= 0) {
      const Hit& h = hits[seeds[replaced[k]]];
      const int first = static_cast<int>(points.size());
      const int count = planeContacts(ws.posed(model, state, cp.a), h.n, h.off, reach, points);
      if (count > 0) {
        ws.mesh_planes.emplace_back(h.n, h.off);
        pairs.push_back({cp.a, cp.b, first, count, static_cast<int>(ws.mesh_planes.size()) - 1});
        continue;
      }
    }
    copyPair(ws, cp, pairs, points);
  }
  ws.pairs.swap(pairs);
  ws.points.swap(points);
}

// Exact manifolds of the polyhedron pairs not skipped, in parallel blocks (core/parallel.h):
// each block appends to its own lists, joined afterwards in pair order. Keeps a direction
// for every close pair (GJK's, or the deepest point's normal when in contact), so a pair
// pays for GJK once, not every step it stays close, and the gap of a pair found apart.
void manifold(const Model& model, State& state, Workspace& ws) {
  const auto& pp = ws.polyhedron_pairs;
  auto& todo = ws.manifold_todo;
  todo.clear();
  for (size_t i = 0; i < pp.size(); ++i)
    if (!pp[i].skipped) todo.push_back(static_cast<int>(i));
  ws.gaps.assign(pp.size(), 0.0);
  // Shortlists still valid, found in key order; the others are made afresh.
  const bool coherent = model.options.manifold != ManifoldMethod::Exhaustive;
  ws.reuse_of.assign(pp.size(), -1);
  if (ws.fresh_lists.size() < pp.size()) ws.fresh_lists.resize(pp.size());
  for (int i : todo) ws.fresh_lists[i].valid_for = -1;  // none made yet (sharp pairs make none)
  if (coherent) {
    SortedCursor<Workspace::Shortlist> lists(ws.shortlists);
    for (int i : todo) {
      const Workspace::Shortlist* l = lists.find(historyKey(pp[i].a, pp[i].b, 0));
      if (l && cannotTouchYet(ws, pp[i].a, pp[i].b, l->until)) {
        ws.reuse_of[i] = static_cast<int>(l - ws.shortlists.data());
        ++ws.counts.reused_lists;
      }
    }
  }
  const size_t first_pair = ws.pairs.size();
  inBlocks(ws, ws.threads, todo.size(), ws.manifold_share,
           [&](size_t t, std::vector<ContactPoint>& points, std::vector<ContactPair>& pairs,
               std::vector<Overlap>& overlaps) {
             const int i = todo[t];
             const int a = pp[i].a, b = pp[i].b;
             const size_t before = pairs.size();
             EdgeList reuse;
             if (ws.reuse_of[i] >= 0) {
               const Workspace::Shortlist& l = ws.shortlists[ws.reuse_of[i]];
               reuse = {ws.shortlist_pool.data() + l.first, l.count};
             }
             detectPair(model, state, ws, a, b, &pp[i].direction, points, pairs, overlaps,
                        &ws.gaps[i], ws.reuse_of[i] >= 0 ? &reuse : nullptr,
                        coherent && ws.reuse_of[i] < 0 ? &ws.fresh_lists[i] : nullptr);
             if (model.options.manifold == ManifoldMethod::Validate) {
               const bool any = pairs.size() > before;
               validatePair(model, state, ws, a, b, any ? &points[pairs.back().first] : nullptr,
                            any ? pairs.back().count : 0);
             }
           });
  // Directions and gaps in pair order, which is key order, so the new lists come sorted; the
  // pairs with contacts appear in the same order.
  ws.next_normal.clear();
  ws.next_skip_until.clear();
  SortedCursor<std::pair<uint64_t, double>> skips(ws.skip_until);
  size_t next = first_pair;
  for (size_t i = 0; i < pp.size(); ++i) {
    const int a = pp[i].a, b = pp[i].b;
    const uint64_t key = historyKey(a, b, 0);
    if (pp[i].skipped) {  // as its manifold would: no contact, the same direction
      ws.next_normal.push_back({key, pp[i].direction});
      ws.next_skip_until.push_back(*skips.find(key));
    } else if (next < ws.pairs.size() && ws.pairs[next].a == a && ws.pairs[next].b == b) {
      const ContactPair& cp = ws.pairs[next++];
      const ContactPoint* pts = &ws.points[cp.first];
      ws.next_normal.push_back({key, pts[deepestPoint(pts, cp.count)].normal});
    } else {
      ws.next_normal.push_back({key, pp[i].direction});
      if (ws.gaps[i] > 0)
        ws.next_skip_until.push_back({key, ws.travel[a] + ws.travel[b] + ws.gaps[i]});
    }
  }
  state.contact_normal.swap(ws.next_normal);
  ws.skip_until.swap(ws.next_skip_until);
  // The shortlists for the next step, in key order: the ones used, and the ones made.
  ws.next_shortlists.clear();
  ws.next_shortlist_pool.clear();
  for (int i : todo) {
    const uint64_t key = historyKey(pp[i].a, pp[i].b, 0);
    const int first = static_cast<int>(ws.next_shortlist_pool.size());
    if (ws.reuse_of[i] >= 0) {
      const Workspace::Shortlist& l = ws.shortlists[ws.reuse_of[i]];
      ws.next_shortlist_pool.insert(ws.next_shortlist_pool.end(),
                                    ws.shortlist_pool.begin() + l.first,
                                    ws.shortlist_pool.begin() + l.first + l.count);
      ws.next_shortlists.push_back({key, l.until, first, l.count});
    } else if (coherent && ws.fresh_lists[i].valid_for > 0) {
      const EdgeShortlist& f = ws.fresh_lists[i];
      ws.next_shortlist_pool.insert(ws.next_shortlist_pool.end(), f.pairs.begin(), f.pairs.end());
      ws.next_shortlists.push_back({key, ws.travel[pp[i].a] + ws.travel[pp[i].b] + f.valid_for,
                                    first, static_cast<int>(f.pairs.size())});
    }
  }
  ws.shortlists.swap(ws.next_shortlists);
  ws.shortlist_pool.swap(ws.next_shortlist_pool);
}

}  // namespace

void collide(const Model& model, State& state, Workspace& ws, Profile* profile) {
  ++ws.collide_count;
  ws.pairs.clear();
  ws.points.clear();
  ws.overlaps.clear();
  {
    StageTimer t(profile, Stage::Broadphase);
    broadphase(model, state, ws);
    updateTravel(model, state, ws);
  }
  {
    StageTimer t(profile, Stage::Narrowphase);
    poseBodies(model, state, ws);
    narrowphase(model, state, ws);
    meshContacts(model, state, ws);
  }
  {
    StageTimer t(profile, Stage::Manifold);
    manifold(model, state, ws);
    meshPolyhedra(model, state, ws);
  }
  CollideCounts& c = ws.counts;
  ++c.steps;
  c.candidate_pairs += static_cast<long>(ws.candidates.size());
  c.manifold_pairs += static_cast<long>(ws.polyhedron_pairs.size());
  c.skipped_pairs += static_cast<long>(ws.polyhedron_pairs.size() - ws.manifold_todo.size());
  c.contact_pairs += static_cast<long>(ws.pairs.size());
  c.contact_points += static_cast<long>(ws.points.size());
}

}  // namespace facet
