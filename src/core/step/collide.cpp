// Stage: collide (broadphase, narrowphase, manifold). Bullet proposes candidate pairs from
// bounding-sphere AABBs; a bounding-sphere prefilter and the closed forms settle spheres and
// planes at once; rounded polyhedron pairs get a contact direction (last step's normal, or
// Bullet's GJK) and then their exact manifold (collision/exact_manifold.h).
#include <algorithm>
#include <sstream>

#include "collision/collision_world.h"
#include "collision/exact_manifold.h"
#include "collision/sphere_contacts.h"
#include "core/bodies.h"
#include "core/step/stages.h"
#include "core/workspace.h"

namespace facet {
namespace {

// The contacts of one pair, appended to ws.points (and ws.pairs when there are any). `dir`
// guides a rounded polyhedron pair's manifold (a -> b).
void detectPair(const Model& model, const State& state, Workspace& ws, int a, int b,
                const Vec3* dir) {
  const Shape& sa = model.shapes[model.bodies[a].shape];
  const Shape& sb = model.shapes[model.bodies[b].shape];
  const double reach = model.cohesionReach();
  std::vector<ContactPoint>& points = ws.points;
  const int first = static_cast<int>(points.size());
  ContactPoint c;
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
      roundedPairContacts(A, B, n.squaredNorm() > 0 ? n : Vec3::UnitZ(), reach, points);
    }
  }
  if (model.options.single_point && static_cast<int>(points.size()) - first > 1) {
    int deep = first;
    for (int k = first + 1; k < static_cast<int>(points.size()); ++k)
      if (points[k].depth > points[deep].depth) deep = k;
    points[first] = points[deep];
    points.resize(first + 1);
  }
  const int count = static_cast<int>(points.size()) - first;
  if (count == 0) return;
  ws.pairs.push_back({a, b, first, count});
  // The overlap guard: deeper than a fraction of the smaller body, or rounded cores that
  // intersect, means the step is too long for the stiffness.
  const double limit =
      std::min(model.bodySize(a), model.bodySize(b)) * model.options.max_overlap_fraction;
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
        s << "the limit " << limit << " m (max_overlap_fraction of the smaller body's size)";
      s << "; the time step is too large or the impact too fast for this stiffness";
      blowUp(state, s.str());
    }
  }
}

void broadphase(const State& state, Workspace& ws) {
  ws.collision->candidatePairs(state.x, state.q, state.step == 0, ws.candidates);
}

// Spheres and planes get their contacts here; polyhedron pairs a direction, for the manifold.
void narrowphase(const Model& model, const State& state, Workspace& ws) {
  const double time = state.time;
  const double reach = model.cohesionReach();
  ws.polyhedron_pairs.clear();
  ws.directions.clear();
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
      Vec3 n;
      double dist;
      if (sa.sweep_radius == 0 && sb.sweep_radius == 0) {
        n = Vec3::Zero();
      } else if (auto it = state.contact_normal.find(historyKey(a, b, 0));
                 it != state.contact_normal.end()) {
        n = it->second;
      } else if (!ws.collision->gjkDirection(a, b, state.x[a], state.q[a], state.x[b], state.q[b],
                                             n, dist)) {
        n = state.x[b] - state.x[a];
      }
      ws.polyhedron_pairs.emplace_back(a, b);
      ws.directions.push_back(n);
      continue;
    }
    detectPair(model, state, ws, a, b, nullptr);
  }
  // Planes (half-spaces) against every particle: a bounding-sphere test.
  for (int p : model.planes()) {
    const Body& bp = model.bodies[p];
    if (bp.removed_at <= time || !state.active[p]) continue;
    const Vec3 m = state.q[p] * Vec3::UnitZ();
    const double off = m.dot(state.x[p]);
    for (size_t i = 0; i < model.bodies.size(); ++i) {
      if (!moves(model, state, i)) continue;
      if (m.dot(state.x[i]) - off >= model.shapes[model.bodies[i].shape].bounding_radius + reach)
        continue;
      detectPair(model, state, ws, static_cast<int>(i), p, nullptr);
    }
  }
}

// Exact manifolds of the polyhedron pairs. Keeps a direction for every close pair (GJK's, or
// the deepest point's normal when in contact), so a pair pays for GJK once, not every step
// it stays close.
void manifold(const Model& model, State& state, Workspace& ws) {
  ws.next_normal.clear();
  for (size_t k = 0; k < ws.polyhedron_pairs.size(); ++k) {
    const auto [a, b] = ws.polyhedron_pairs[k];
    const size_t before = ws.pairs.size();
    detectPair(model, state, ws, a, b, &ws.directions[k]);
    ws.next_normal[historyKey(a, b, 0)] = ws.directions[k];
    if (ws.pairs.size() > before) {
      const ContactPair& cp = ws.pairs.back();
      int deep = cp.first;
      for (int i = cp.first; i < cp.first + cp.count; ++i)
        if (ws.points[i].depth > ws.points[deep].depth) deep = i;
      ws.next_normal[historyKey(cp.a, cp.b, 0)] = ws.points[deep].normal;
    }
  }
  state.contact_normal.swap(ws.next_normal);
}

}  // namespace

void collide(const Model& model, State& state, Workspace& ws, Profile* profile) {
  ++ws.collide_count;
  ws.pairs.clear();
  ws.points.clear();
  {
    StageTimer t(profile, Stage::Broadphase);
    broadphase(state, ws);
  }
  {
    StageTimer t(profile, Stage::Narrowphase);
    narrowphase(model, state, ws);
  }
  {
    StageTimer t(profile, Stage::Manifold);
    manifold(model, state, ws);
  }
}

}  // namespace facet
