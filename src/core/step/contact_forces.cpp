// Stage: contact forces. For each contact pair, in the documented order of contact/laws.h:
// the normal law at each point (or the patch law on a face-face patch, blended by the
// face tilt), then one tangential spring per pair at the centre of the normal forces (or
// per point), then rolling resistance for spheres. Springs live in state.history and are
// dropped when their pair separates. The laws see velocities at t + dt, predicted from the
// forces at t.
#include <algorithm>
#include <iterator>
#include <stdexcept>
#include <string>

#include "collision/patch.h"
#include "contact/laws.h"
#include "contact/twist.h"
#include "contact/volume_law.h"
#include "core/bodies.h"
#include "core/step/stages.h"
#include "core/workspace.h"

namespace facet {
namespace {

// Last step's springs (sorted by key) read mostly in ascending key order: a query at or
// after the previous one walks forward (amortised O(1), in memory order); one before it (a
// new run of pairs, or a feature out of order) searches.
class SpringReader {
 public:
  explicit SpringReader(const std::vector<SpringEntry>& v) : v_(v) {}
  const SpringHistory* find(uint64_t key) {
    if (i_ > 0 && v_[i_ - 1].key >= key) i_ = lowerBound(key);
    for (int k = 0; k < 8 && i_ < v_.size() && v_[i_].key < key; ++k) ++i_;
    if (i_ < v_.size() && v_[i_].key < key) i_ = lowerBound(key);
    if (i_ < v_.size() && v_[i_].key == key) return &v_[i_++].spring;
    return nullptr;
  }

 private:
  size_t lowerBound(uint64_t key) const {
    return static_cast<size_t>(
        std::lower_bound(v_.begin(), v_.end(), key,
                         [](const SpringEntry& e, uint64_t k) { return e.key < k; }) -
        v_.begin());
  }
  const std::vector<SpringEntry>& v_;
  size_t i_ = 0;
};

// This step's table, written in pair order: runs in key order (the pairs come in a few
// sorted runs: spheres and planes, mesh walls, polyhedra), merged into one at the end. A key
// written twice would mean two contact pairs of the same bodies in one step, each with a
// spring of its own: refused (the collision stage makes one pair per pair of bodies).
void sortByKey(std::vector<SpringEntry>& v, std::vector<SpringEntry>& scratch) {
  const auto less = [](const SpringEntry& x, const SpringEntry& y) { return x.key < y.key; };
  size_t sorted = 1;  // v[0, sorted) is in order; merge the next run into it
  while (sorted < v.size() && v[sorted - 1].key < v[sorted].key) ++sorted;
  for (int runs = 1; sorted < v.size(); ++runs) {
    if (runs > 8) {  // many runs: not the pairs' usual order
      std::sort(v.begin(), v.end(), less);
      break;
    }
    size_t end = sorted + 1;
    while (end < v.size() && v[end - 1].key < v[end].key) ++end;
    scratch.clear();
    std::merge(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(sorted),
               v.begin() + static_cast<std::ptrdiff_t>(sorted),
               v.begin() + static_cast<std::ptrdiff_t>(end), std::back_inserter(scratch), less);
    std::copy(v.begin() + static_cast<std::ptrdiff_t>(end), v.end(), std::back_inserter(scratch));
    v.swap(scratch);
    sorted = end;
  }
  for (size_t i = 1; i < v.size(); ++i)
    if (v[i].key == v[i - 1].key)
      throw std::logic_error("contact forces: two contact pairs of bodies " +
                             std::to_string(v[i].key >> 43) + " and " +
                             std::to_string((v[i].key >> 22) & 0x1FFFFF) +
                             " in one step (one spring table entry each)");
}

// The kick-drift-kick state holds v(t + dt/2). Predict v(t + dt) = v(t + dt/2) + dt/2 a(t)
// with the forces at t (state.f): second-order accurate damping (using v(t + dt/2) alone
// makes the restitution error first order).
void predictVelocities(const Model& model, const State& state, Workspace& ws) {
  const Options& opt = model.options;
  const double dt = opt.dt;
  for (size_t i = 0; i < model.bodies.size(); ++i) {
    const Body& bd = model.bodies[i];
    if (bd.mobility != Mobility::Dynamic) {
      ws.v_pred[i] = state.v[i];
      ws.w_pred[i] = state.w[i];
      continue;
    }
    Vec3 f = state.f[i], t = state.tau[i];
    if (opt.two_d) f.y() = 0, t.x() = 0, t.z() = 0;
    ws.v_pred[i] = state.v[i] + f * (0.5 * dt / bd.mass);
    ws.w_pred[i] = angularVelocity(model, state, i, state.L[i] + t * (0.5 * dt));
  }
}

// The pair's effective moment of inertia about the axis n (unit, world): 1 / (n . I_a^-1 n +
// n . I_b^-1 n) over its dynamic bodies (kg m^2).
double inertiaAbout(const Model& model, const State& state, int a, int b, const Vec3& n) {
  double inv = 0;
  for (int i : {a, b}) {
    const Body& bd = model.bodies[i];
    if (bd.mobility != Mobility::Dynamic) continue;
    const Vec3 nb = state.q[i].conjugate() * n;
    inv += nb.cwiseProduct(nb).cwiseQuotient(bd.inertia).sum();
  }
  return inv > 0 ? 1.0 / inv : 0.0;
}

// Sharp polyhedra under the volume law: the elastic wrench of the overlap's energy on each
// body, a dashpot along the overlap's normal (its stiffness kn (|S| / A)^2, the ratio from the
// pair's restitution) and one tangential spring, both at the wrench's axis point, and a
// rocking dashpot. The energy depends on the volume alone, and tilting a face pressed flat
// about its centre leaves the volume unchanged until the face starts to lift: within that
// band (the overlap's depth over the face's size) a resting die has no rocking stiffness and
// nothing damps it. The rocking dashpot resists the relative spin about axes in the contact
// plane, with the damping ratio of the normal one for the stiffness a face of area |S| on a
// uniform foundation would have (kn (|S| / A)^2 |S| / 12 per radian: a square's).
void volumePairForces(const Model& model, const State& state, Workspace& ws, const ContactPair& cp,
                      SpringReader& last, std::vector<SpringEntry>& next, double& normal_sum,
                      double& tangential) {
  const double dt = model.options.dt;
  const int a = cp.a, b = cp.b;
  const Body& ba = model.bodies[a];
  const Body& bb = model.bodies[b];
  const Shape& sa = model.shapes[ba.shape];
  const Shape& sb = model.shapes[bb.shape];
  const PairParams& p = model.pairs().get(ba.material, bb.material);
  const VolumeLaw law{p.kn, volumeLawArea(sa.volume, sb.type == ShapeType::Plane ? 0 : sb.volume)};
  const Overlap& overlap = ws.overlaps[cp.overlap];
  const VolumeWrench w = volumeWrench(overlap, law, state.x[a], state.x[b]);
  ws.contact_force[a] += w.force_a, ws.contact_torque[a] += w.torque_a;
  ws.contact_force[b] += w.force_b, ws.contact_torque[b] += w.torque_b;
  const double inv = (ba.mobility == Mobility::Dynamic ? 1.0 / ba.mass : 0.0) +
                     (bb.mobility == Mobility::Dynamic ? 1.0 / bb.mass : 0.0);
  const double m_eff = 1.0 / inv;
  const Vec3& n = w.normal;
  const Vec3& at = w.point;
  const Vec3 vrel = Vec3(ws.v_pred[b] + ws.w_pred[b].cross(at - state.x[b])) -
                    Vec3(ws.v_pred[a] + ws.w_pred[a].cross(at - state.x[a]));
  const double rate = -vrel.dot(n);  // > 0 approaching
  const double elastic = law.pressure(overlap.volume) * w.area;
  const uint64_t key = historyKey(a, b, 0);
  const SpringHistory* old = last.find(key);
  const bool onset = old == nullptr;
  SpringHistory hist = old ? *old : SpringHistory{};
  hist.last_step = state.step;
  const double depth = ws.points[cp.first].depth;
  double damping = 2 * p.zeta * std::sqrt(m_eff * law.stiffness(w.area)) * rate *
                   (onset ? onsetDampingScale(depth, rate, dt) : 1.0);
  damping = std::max(damping, -elastic);  // a dashpot pushes; it never pulls the pair together
  const Vec3 Fd = n * damping;
  ws.contact_force[b] += Fd, ws.contact_torque[b] += (at - state.x[b]).cross(Fd);
  ws.contact_force[a] -= Fd, ws.contact_torque[a] -= (at - state.x[a]).cross(Fd);
  normal_sum += elastic + damping;
  const auto inertia = [&](const Body& bd) {
    return bd.mobility == Mobility::Dynamic ? 1.0 / bd.inertia.minCoeff() : 0.0;
  };
  const double i_eff = 1.0 / (inertia(ba) + inertia(bb));
  const Vec3 wrel = ws.w_pred[b] - ws.w_pred[a];
  const Vec3 w_rock = wrel - n * n.dot(wrel);
  const double k_rock = law.stiffness(w.area) * w.area / 12;
  const Vec3 Tr = -2 * p.zeta * std::sqrt(i_eff * k_rock) * w_rock;
  ws.contact_torque[b] += Tr, ws.contact_torque[a] -= Tr;
  const Vec3 vt = vrel - n * n.dot(vrel);
  // Sliding and twisting friction under one limit, the overlap's section taken as a disc
  // (contact/twist.h).
  const PatchMoments pm = model.options.two_d ? PatchMoments{} : discMoments(w.area);
  const PatchFriction pf =
      patchFriction(p, p.kt, elastic + damping, n, vt, wrel.dot(n), dt, m_eff,
                    inertiaAbout(model, state, a, b, n), pm, hist.tangential, hist.rolling);
  const Vec3& Ft = pf.force;
  tangential = Ft.norm();
  ws.contact_force[b] += Ft, ws.contact_torque[b] += (at - state.x[b]).cross(Ft);
  ws.contact_force[a] -= Ft, ws.contact_torque[a] -= (at - state.x[a]).cross(Ft);
  ws.contact_torque[b] += pf.torque * n;
  ws.contact_torque[a] -= pf.torque * n;
  next.push_back({key, hist});
}

void pairForces(const Model& model, const State& state, Workspace& ws, const ContactPair& cp,
                SpringReader& last, std::vector<SpringEntry>& next, double& normal_sum,
                double& tangential) {
  if (cp.volume) return volumePairForces(model, state, ws, cp, last, next, normal_sum, tangential);
  const Options& opt = model.options;
  const double dt = opt.dt;
  const int a = cp.a, b = cp.b;
  const Body& ba = model.bodies[a];
  const Body& bb = model.bodies[b];
  const Shape& sa = model.shapes[ba.shape];
  const Shape& sb = model.shapes[bb.shape];
  const PairParams& p = model.pairs().get(ba.material, bb.material);
  auto apply = [&](int i, const Vec3& F, const Vec3& at) {
    ws.contact_force[i] += F;
    ws.contact_torque[i] += (at - state.x[i]).cross(F);
  };
  auto pointVelocity = [&](int i, const Vec3& at) {
    return Vec3(ws.v_pred[i] + ws.w_pred[i].cross(at - state.x[i]));
  };
  const double inv = (ba.mobility == Mobility::Dynamic ? 1.0 / ba.mass : 0.0) +
                     (bb.mobility == Mobility::Dynamic ? 1.0 / bb.mass : 0.0);
  const double m_eff = 1.0 / inv;
  const double ra = sa.type == ShapeType::Plane ? 0.0 : sa.sweep_radius;
  const double rb = sb.type == ShapeType::Plane ? 0.0 : sb.sweep_radius;
  const double r_eff = (ra > 0 && rb > 0) ? ra * rb / (ra + rb) : std::max(ra, rb);
  const ContactPoint* pts = &ws.points[cp.first];
  const int n = cp.count;
  // Deepest point: where the per-pair friction of the seed model acts.
  const int deep = deepestPoint(pts, n);

  // Patch law for polyhedral face-face contacts.
  Patch patch;
  double lam = 0;
  if (opt.patch_law == PatchLaw::Area && sa.type == ShapeType::Polyhedron && n >= 3) {
    const bool plane = sb.type == ShapeType::Plane || cp.plane >= 0;
    if (plane || sb.type == ShapeType::Polyhedron) {
      Vec3 m = Vec3::Zero();
      double off = 0;
      if (cp.plane >= 0) {  // a smooth stretch of a mesh wall, as its plane
        m = ws.mesh_planes[cp.plane].first;
        off = ws.mesh_planes[cp.plane].second;
      } else if (plane) {
        m = state.q[b] * Vec3::UnitZ();
        off = m.dot(state.x[b]);
      }
      if (facePatch(ws.posed(model, state, a), plane ? nullptr : &ws.posed(model, state, b), m, off,
                    pts[deep].normal, opt.patch_tilt_full, opt.patch_tilt_off, patch))
        lam = patch.weight;
    }
  }
  double f_rep_points = 0, f_rep_total = 0;
  std::vector<double>& rep = ws.point_repulsion;
  rep.assign(n, 0.0);
  // The pair's springs; none last step marks the first step of the contact.
  const uint64_t pair_key = historyKey(a, b, 0);
  const SpringHistory* old = last.find(pair_key);
  const bool onset = old == nullptr;
  SpringHistory pair_hist = old ? *old : SpringHistory{};
  pair_hist.last_step = state.step;
  // The points' own forces, applied with weight 1 - lam; under the full patch law (lam = 1)
  // still computed, as the shares of the per-point springs.
  Vec3 vrel_first;  // at the first point: a single point's friction acts there
  for (int k = 0; k < n; ++k) {
    const ContactPoint& c = pts[k];
    const Vec3 vrel = pointVelocity(b, c.point) - pointVelocity(a, c.point);
    if (k == 0) vrel_first = vrel;
    const double rate = -vrel.dot(c.normal);
    const NormalForce nf = normalForce(p, c.depth, rate, m_eff, r_eff, 1.0,
                                       onset ? onsetDampingScale(c.depth, rate, dt) : 1.0);
    rep[k] = nf.repulsive;
    f_rep_points += nf.repulsive;
    if (lam < 1) {
      const Vec3 F = c.normal * ((1 - lam) * nf.net());
      normal_sum += (1 - lam) * nf.net();
      apply(b, F, c.point);
      apply(a, -F, c.point);
    }
  }
  f_rep_total = (1 - lam) * f_rep_points;
  if (lam > 0) {
    const Vec3 vrel = pointVelocity(b, patch.center) - pointVelocity(a, patch.center);
    const NormalForce nf =
        normalForce(p, patch.mean_depth, -vrel.dot(patch.normal), m_eff, r_eff, patch.corners);
    const Vec3 F = patch.normal * (lam * nf.net());
    normal_sum += lam * nf.net();
    apply(b, F, patch.center);
    apply(a, -F, patch.center);
    f_rep_total += lam * nf.repulsive;
  }
  if (opt.friction_mode == FrictionMode::PerPoint && n > 1) {
    // One spring per point, capped by that point's share of the normal force.
    const double scale = f_rep_points > 0 ? f_rep_total / f_rep_points : 0.0;
    const size_t mine = next.size();  // this pair's entries: the pair's, then its points'
    next.push_back({pair_key, pair_hist});
    for (int k = 0; k < n; ++k) {
      const ContactPoint& c = pts[k];
      const Vec3 vrel = pointVelocity(b, c.point) - pointVelocity(a, c.point);
      const Vec3 vt = vrel - c.normal * c.normal.dot(vrel);
      const uint64_t key = historyKey(a, b, c.key);
      // A feature key met again in this pair (or equal to the pair's) shares its spring.
      SpringEntry* h = nullptr;
      for (size_t e = mine; e < next.size() && !h; ++e)
        if (next[e].key == key) h = &next[e];
      if (!h) {
        const SpringHistory* was = last.find(key);
        next.push_back({key, was ? *was : SpringHistory{}});
        h = &next.back();
      }
      h->spring.last_step = state.step;
      const Vec3 Ft = tangentialForce(p, rep[k] * scale, c.normal, vt, dt, m_eff, c.depth, r_eff,
                                      h->spring.tangential);
      tangential += Ft.norm();
      apply(b, Ft, c.point);
      apply(a, -Ft, c.point);
    }
    return;
  }
  // One spring per pair. The seed applies it at the deepest point; on a flat face the
  // deepest corner changes from step to step as the body rocks, and the spring, fed by the
  // velocity of a different corner each time, ratchets: a cube on a 10 degree incline
  // (mu = 0.28) creeps at 0.08 m/s^2. PerPair uses the centre of the normal forces instead,
  // which moves continuously.
  // The centre of the normal forces (blended with the patch's), where PerPair's spring acts
  // and about which a patch twists.
  Vec3 centre = pts[deep].point;
  Vec3 nn = pts[deep].normal;
  if (opt.friction_mode != FrictionMode::PerPairDeepest && n > 1 && f_rep_points > 0) {
    Vec3 c = Vec3::Zero(), nsum = Vec3::Zero();
    for (int k = 0; k < n; ++k) c += rep[k] * pts[k].point, nsum += rep[k] * pts[k].normal;
    centre = c / f_rep_points;
    nn = nsum.normalized();
  }
  Vec3 at = opt.friction_mode == FrictionMode::PerPairDeepest ? pts[deep].point : centre;
  if (lam > 0) {
    centre = lam * patch.center + (1 - lam) * centre;
    at = lam * patch.center + (1 - lam) * at;
    nn = (lam * patch.normal + (1 - lam) * nn).normalized();
  }
  // One point and no patch: `at` is that point, whose velocity the normal law had.
  const Vec3 vrel =
      n == 1 && lam == 0 ? vrel_first : Vec3(pointVelocity(b, at) - pointVelocity(a, at));
  const Vec3 vt = vrel - nn * nn.dot(vrel);
  const ContactStiffness k = contactStiffness(p, pts[deep].depth, r_eff);
  const double kt = k.kt;
  const bool twists = sa.type == ShapeType::Polyhedron && n >= 2 && !opt.two_d;
  Vec3 Ft;
  if (twists && opt.friction_mode == FrictionMode::PerPair) {
    // A patch: sliding and twisting friction under one limit (contact/twist.h).
    const PatchFriction pf =
        patchFriction(p, kt, f_rep_total, nn, vt, (ws.w_pred[b] - ws.w_pred[a]).dot(nn), dt, m_eff,
                      inertiaAbout(model, state, a, b, nn), patchMoments(pts, n, centre, nn),
                      pair_hist.tangential, pair_hist.rolling);
    Ft = pf.force;
    ws.contact_torque[b] += pf.torque * nn;
    ws.contact_torque[a] -= pf.torque * nn;
  } else {
    Ft = tangentialForce(p, kt, f_rep_total, nn, vt, dt, m_eff, pair_hist.tangential);
    if (twists) {
      // The seed's spring at the deepest point keeps its own limit, as the study had it; the
      // twist, which it lacked, gets its own (a sliding spring of zero load).
      Vec3 none = Vec3::Zero();
      const PatchFriction pf =
          patchFriction(p, kt, f_rep_total, nn, Vec3::Zero(), (ws.w_pred[b] - ws.w_pred[a]).dot(nn),
                        dt, m_eff, inertiaAbout(model, state, a, b, nn),
                        patchMoments(pts, n, centre, nn), none, pair_hist.rolling);
      ws.contact_torque[b] += pf.torque * nn;
      ws.contact_torque[a] -= pf.torque * nn;
    }
  }
  tangential = Ft.norm();
  apply(b, Ft, at);
  apply(a, -Ft, at);
  // Rolling resistance, spheres only.
  if (p.mu_roll > 0 && isRound(sa.type)) {
    const Vec3 wrel = ws.w_pred[a] - ws.w_pred[b];
    const Vec3 M = rollingTorque(p, k.kn, f_rep_total, nn, wrel, dt, r_eff, pair_hist.rolling);
    ws.contact_torque[a] += M;
    ws.contact_torque[b] -= M;
  }
  next.push_back({pair_key, pair_hist});
}

}  // namespace

void contactForces(const Model& model, State& state, Workspace& ws) {
  const double dt = model.options.dt;
  std::fill(ws.contact_force.begin(), ws.contact_force.end(), Vec3::Zero());
  std::fill(ws.contact_torque.begin(), ws.contact_torque.end(), Vec3::Zero());
  predictVelocities(model, state, ws);
  const size_t n = ws.pairs.size();
  ws.pair_normal_force.assign(n, 0.0);
  ws.pair_tangential_force.assign(n, 0.0);
  // The springs of this step's contacts; those of pairs that separated are left behind.
  std::vector<SpringEntry>& next = ws.next_springs;
  next.clear();
  SpringReader last(state.history);
  for (size_t k = 0; k < n; ++k)
    pairForces(model, state, ws, ws.pairs[k], last, next, ws.pair_normal_force[k],
               ws.pair_tangential_force[k]);
  sortByKey(next, ws.spring_scratch);
  state.history.swap(next);
  for (size_t i = 0; i < model.bodies.size(); ++i) {
    state.f[i].setZero();
    state.tau[i].setZero();
    state.f[i] += ws.contact_force[i];
    state.tau[i] += ws.contact_torque[i];
    if (model.bodies[i].mobility == Mobility::Kinematic) {
      // Power the wall puts into the particles: -(force on wall).v_wall - (torque on wall).w_wall.
      state.wall_work +=
          -(ws.contact_force[i].dot(state.v[i]) + ws.contact_torque[i].dot(state.w[i])) * dt;
    }
  }
}

}  // namespace facet
