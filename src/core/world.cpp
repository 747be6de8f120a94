#include "core/world.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "collision/bullet_world.h"
#include "collision/exact_manifold.h"
#include "collision/patch.h"
#include "collision/sphere_contacts.h"
#include "contact/laws.h"
#include "integrate/integrator.h"

namespace facet {
namespace {

using Clock = std::chrono::steady_clock;

struct StageTimer {
  double& slot;
  bool on;
  Clock::time_point t0;
  StageTimer(double& s, bool enabled) : slot(s), on(enabled) {
    if (on) t0 = Clock::now();
  }
  ~StageTimer() {
    if (on) slot += std::chrono::duration<double>(Clock::now() - t0).count();
  }
};

constexpr int64_t kForever = INT64_MAX;

}  // namespace

Simulator::Simulator(const Model& model) : model_(model) {
  if (!model.finalized()) throw ModelError("Simulator: the model must be finalized first");
  const size_t n = model.bodies.size();
  state_.x.resize(n);
  state_.q.resize(n);
  state_.v.assign(n, Vec3::Zero());
  state_.L.assign(n, Vec3::Zero());
  state_.w.assign(n, Vec3::Zero());
  state_.f.assign(n, Vec3::Zero());
  state_.tau.assign(n, Vec3::Zero());
  state_.active.assign(n, 1);
  last_contact_force_.assign(n, Vec3::Zero());
  last_contact_torque_.assign(n, Vec3::Zero());
  f_prev_.assign(n, Vec3::Zero());
  tau_prev_.assign(n, Vec3::Zero());
  v_pred_.assign(n, Vec3::Zero());
  w_pred_.assign(n, Vec3::Zero());
  iyy_.assign(n, 0);
  posed_.resize(n);
  posed_stamp_.assign(n, -1);
  size_.assign(n, 0);
  for (int i = 0; i < model.pairs().size(); ++i)
    for (int j = 0; j < model.pairs().size(); ++j) {
      const PairParams& p = model.pairs().get(i, j);
      extra_ = std::max(extra_, p.dc);
      if (p.fc > 0) {
        const double k = p.law == NormalLaw::Linear ? p.kn : 1e300;
        cohesion_energy_per_point_ =
            std::max(cohesion_energy_per_point_, p.fc * p.dc / 2 + p.fc * p.fc / (2 * k));
      }
    }
  for (size_t i = 0; i < n; ++i) {
    const Body& b = model.bodies[i];
    state_.x[i] = b.x0;
    state_.q[i] = b.q0;
    const Shape& s = model.shapes[b.shape];
    const Mat3 R0 = b.q0.toRotationMatrix();
    iyy_[i] = (R0 * b.inertia.asDiagonal() * R0.transpose())(1, 1);
    if (s.type == ShapeType::Sphere)
      size_[i] = s.radius;
    else if (s.type == ShapeType::Polyhedron)
      size_[i] = s.thin ? 1e300 : s.core.inradius() + s.radius;
    else
      size_[i] = 1e300;
    if (s.type == ShapeType::Plane) planes_.push_back(static_cast<int>(i));  // gates: see detect()
  }
  collision_ = std::make_unique<CollisionWorld>(model, extra_);
}

Simulator::~Simulator() = default;

double Simulator::bodySize(int i) const {
  return size_[i];
}

void Simulator::setAngularVelocity(int i, const Vec3& w) {
  const Body& b = model_.bodies[i];
  const Mat3 R = state_.q[i].toRotationMatrix();
  state_.L[i] = R * b.inertia.asDiagonal() * R.transpose() * w;
  state_.w[i] = w;
}

void Simulator::setPose(int i, const Vec3& x, const Quat& q) {
  state_.x[i] = x;
  state_.q[i] = q.normalized();
  const Mat3 R = state_.q[i].toRotationMatrix();
  iyy_[i] = (R * model_.bodies[i].inertia.asDiagonal() * R.transpose())(1, 1);
}

double Simulator::bodyEnergy(int i) const {
  const Body& b = model_.bodies[i];
  if (b.kind != BodyKind::Dynamic) return 0;
  return 0.5 * b.mass * state_.v[i].squaredNorm() + 0.5 * state_.L[i].dot(state_.w[i]) -
         b.mass * model_.options.gravity.dot(state_.x[i]);
}

void Simulator::activate(int i, const Vec3& x, const Quat& q, const Vec3& v, const Vec3& w) {
  if (state_.active[i] && model_.bodies[i].kind == BodyKind::Dynamic)
    state_.energy_added -= bodyEnergy(i);
  state_.active[i] = 1;
  setPose(i, x, q);
  state_.v[i] = v;
  setAngularVelocity(i, w);
  f_prev_[i].setZero();
  tau_prev_[i].setZero();
  state_.energy_added += bodyEnergy(i);
}

void Simulator::deactivate(int i) {
  if (!state_.active[i]) return;
  state_.active[i] = 0;
  if (model_.bodies[i].kind != BodyKind::Dynamic) return;
  state_.energy_added -= bodyEnergy(i);
  // Parked 1 m apart, 10 km below: never a broadphase pair with anything.
  state_.x[i] = Vec3(static_cast<double>(i), 0, -1e4);
  state_.v[i].setZero();
  state_.L[i].setZero();
  state_.w[i].setZero();
  f_prev_[i].setZero();
  tau_prev_[i].setZero();
}

void Simulator::initEnergy() {
  energy0_ = kineticEnergy() + potentialEnergy();
  energy_scale_ = 0;
  for (size_t i = 0; i < model_.bodies.size(); ++i)
    if (model_.bodies[i].kind == BodyKind::Dynamic)
      energy_scale_ += model_.bodies[i].mass * model_.options.gravity.norm() * size_[i];
  energy_init_ = true;
}

void Simulator::restore(const State& s) {
  const size_t n = model_.bodies.size();
  if (s.x.size() != n || s.q.size() != n || s.v.size() != n || s.L.size() != n ||
      s.active.size() != n)
    throw ModelError("restore: the state has " + std::to_string(s.x.size()) +
                     " bodies, the model " + std::to_string(n));
  const bool forces = s.f.size() == n && s.tau.size() == n;
  state_ = s;
  state_.w.assign(n, Vec3::Zero());
  if (!forces) {
    state_.f.assign(n, Vec3::Zero());
    state_.tau.assign(n, Vec3::Zero());
  }
  state_.wall_work = 0;
  state_.energy_added = 0;
  for (size_t i = 0; i < n; ++i) {
    setPose(static_cast<int>(i), s.x[i], s.q[i]);
    const Body& b = model_.bodies[i];
    if (b.kind != BodyKind::Dynamic) continue;
    const Mat3 R = state_.q[i].toRotationMatrix();
    state_.w[i] = model_.options.two_d ? Vec3(0, s.L[i].y() / iyy_[i], 0)
                  : b.isotropic        ? Vec3(s.L[i] / b.inertia.x())
                                : Vec3(R * (R.transpose() * s.L[i]).cwiseQuotient(b.inertia));
  }
  last_normal_.clear();
  if (forces) {
    // The forces at this state are known: continue as the saved run would have.
    f_prev_ = state_.f;
    tau_prev_ = state_.tau;
    initEnergy();
  } else {
    std::fill(f_prev_.begin(), f_prev_.end(), Vec3::Zero());
    std::fill(tau_prev_.begin(), tau_prev_.end(), Vec3::Zero());
    energy_init_ = false;  // the next step computes forces and the energy reference here
  }
}

void Simulator::moveWalls(double t) {
  for (size_t i = 0; i < model_.bodies.size(); ++i) {
    const Body& b = model_.bodies[i];
    if (b.kind != BodyKind::Kinematic) continue;
    const Motion& m = b.motion;
    const bool active = t >= m.t_start && t < m.t_end;
    const double tc = std::clamp(t, m.t_start, m.t_end) - m.t_start;
    switch (m.type) {
      case Motion::Linear:
        state_.x[i] = b.x0 + m.velocity * tc;
        state_.v[i] = active ? m.velocity : Vec3::Zero();
        break;
      case Motion::Rotation: {
        const Quat r(Eigen::AngleAxisd(m.rate * tc, m.axis.normalized()));
        state_.q[i] = (r * b.q0).normalized();
        state_.x[i] = m.pivot + r * (b.x0 - m.pivot);
        state_.w[i] = active ? Vec3(m.rate * m.axis.normalized()) : Vec3::Zero();
        state_.v[i] = state_.w[i].cross(state_.x[i] - m.pivot);
        break;
      }
      case Motion::Sine: {
        const double ph = 2 * kPi * m.frequency * tc;
        state_.x[i] = b.x0 + m.axis.normalized() * (m.amplitude * std::sin(ph));
        state_.v[i] =
            active
                ? Vec3(m.axis.normalized() * (m.amplitude * 2 * kPi * m.frequency * std::cos(ph)))
                : Vec3::Zero();
        break;
      }
      case Motion::None:
        break;
    }
  }
}

const PosedPolyhedron& Simulator::posed(int i) {
  if (posed_stamp_[i] != detect_stamp_ && posed_stamp_[i] != kForever) {
    const Body& b = model_.bodies[i];
    const Shape& s = model_.shapes[b.shape];
    posePolyhedron(s.core, s.radius, state_.q[i], state_.x[i], posed_[i]);
    posed_[i].thin = s.thin;
    posed_stamp_[i] = b.kind == BodyKind::Static ? kForever : detect_stamp_;
  }
  return posed_[i];
}

void Simulator::detectPair(int a, int b, const Vec3* dir) {
  const Shape& sa = model_.shapes[model_.bodies[a].shape];
  const Shape& sb = model_.shapes[model_.bodies[b].shape];
  const int first = static_cast<int>(points_.size());
  ContactPoint c;
  auto planeOf = [&](int i, Vec3& m, double& off) {
    m = state_.q[i] * Vec3::UnitZ();
    off = m.dot(state_.x[i]);
  };
  if (sa.type == ShapeType::Sphere && sb.type == ShapeType::Sphere) {
    if (sphereSphere(state_.x[a], sa.radius, state_.x[b], sb.radius, extra_, c))
      points_.push_back(c);
  } else if (sa.type == ShapeType::Sphere && sb.type == ShapeType::Plane) {
    Vec3 m;
    double off;
    planeOf(b, m, off);
    if (spherePlane(state_.x[a], sa.radius, m, off, extra_, c)) points_.push_back(c);
  } else if (sa.type == ShapeType::Sphere && sb.type == ShapeType::Polyhedron) {
    if (spherePolyhedron(state_.x[a], sa.radius, posed(b), extra_, c)) points_.push_back(c);
  } else if (sa.type == ShapeType::Polyhedron && sb.type == ShapeType::Sphere) {
    if (spherePolyhedron(state_.x[b], sb.radius, posed(a), extra_, c)) {
      c.normal = -c.normal;
      points_.push_back(c);
    }
  } else if (sa.type == ShapeType::Polyhedron && sb.type == ShapeType::Plane) {
    Vec3 m;
    double off;
    planeOf(b, m, off);
    planeContacts(posed(a), m, off, extra_, points_);
  } else if (sa.type == ShapeType::Polyhedron && sb.type == ShapeType::Polyhedron) {
    const PosedPolyhedron& A = posed(a);
    const PosedPolyhedron& B = posed(b);
    if (sa.radius == 0 && sb.radius == 0) {
      sharpPairContacts(A, B, points_);
    } else {
      const Vec3 n = dir ? *dir : Vec3(state_.x[b] - state_.x[a]);
      roundedPairContacts(A, B, n.squaredNorm() > 0 ? n : Vec3::UnitZ(), extra_, points_);
    }
  }
  if (model_.options.single_point && static_cast<int>(points_.size()) - first > 1) {
    int deep = first;
    for (int k = first + 1; k < static_cast<int>(points_.size()); ++k)
      if (points_[k].depth > points_[deep].depth) deep = k;
    points_[first] = points_[deep];
    points_.resize(first + 1);
  }
  const int count = static_cast<int>(points_.size()) - first;
  if (count > 0) {
    pairs_.push_back({a, b, first, count});
    const double limit = std::min(size_[a], size_[b]) * model_.options.max_overlap_fraction;
    for (int k = first; k < first + count; ++k) {
      const double d = points_[k].depth;
      const bool coreHit = sa.type == ShapeType::Polyhedron && sb.type == ShapeType::Polyhedron &&
                           (sa.radius > 0 || sb.radius > 0) && d >= sa.radius + sb.radius;
      if (d > limit || coreHit) {
        std::ostringstream s;
        s << "blow-up at t = " << state_.time << " s (step " << state_.step << "): overlap " << d
          << " m between body " << a << " (" << sa.name << ") and body " << b << " (" << sb.name
          << ") exceeds ";
        if (coreHit)
          s << "the sum of their rounding radii " << sa.radius + sb.radius
            << " m (their cores intersect)";
        else
          s << "the limit " << limit << " m (max_overlap_fraction of the smaller body's size)";
        s << "; the time step is too large or the impact too fast for this stiffness";
        throw BlowUpError(s.str());
      }
    }
  }
}

void Simulator::detect() {
  ++detect_stamp_;
  pairs_.clear();
  points_.clear();
  {
    StageTimer t(times_.broadphase, timing_);
    collision_->candidatePairs(state_, candidates_);
  }
  std::vector<std::pair<int, int>> poly;  // rounded polyhedron pairs, done in the manifold stage
  {
    StageTimer t(times_.narrowphase, timing_);
    const double time = state_.time;
    directions_.clear();
    for (const auto& [a, b] : candidates_) {
      const Body& ba = model_.bodies[a];
      const Body& bb = model_.bodies[b];
      if (ba.removed_at <= time || bb.removed_at <= time) continue;
      if (!state_.active[a] || !state_.active[b]) continue;
      if (ba.kind == BodyKind::Dynamic && bb.kind == BodyKind::Dynamic) {
        const double r = model_.shapes[ba.shape].bounding_radius +
                         model_.shapes[bb.shape].bounding_radius + extra_;
        if ((state_.x[a] - state_.x[b]).squaredNorm() >= r * r) continue;
      }
      const Shape& sa = model_.shapes[ba.shape];
      const Shape& sb = model_.shapes[bb.shape];
      if (sa.type == ShapeType::Polyhedron && sb.type == ShapeType::Polyhedron) {
        Vec3 n;
        double dist;
        if (sa.radius == 0 && sb.radius == 0) {
          n = Vec3::Zero();
        } else if (auto it = last_normal_.find(historyKey(a, b, 0)); it != last_normal_.end()) {
          n = it->second;
        } else if (!collision_->gjkDirection(a, b, state_, n, dist)) {
          n = state_.x[b] - state_.x[a];
        }
        poly.emplace_back(a, b);
        directions_.push_back(n);
        continue;
      }
      detectPair(a, b, nullptr);
    }
    // Planes (half-spaces) against every particle: a bounding-sphere test.
    for (int p : planes_) {
      const Body& bp = model_.bodies[p];
      if (bp.removed_at <= time || !state_.active[p]) continue;
      const Vec3 m = state_.q[p] * Vec3::UnitZ();
      const double off = m.dot(state_.x[p]);
      for (size_t i = 0; i < model_.bodies.size(); ++i) {
        const Body& bi = model_.bodies[i];
        if (!moves(i)) continue;
        if (m.dot(state_.x[i]) - off >= model_.shapes[bi.shape].bounding_radius + extra_) continue;
        detectPair(static_cast<int>(i), p, nullptr);
      }
    }
  }
  {
    StageTimer t(times_.manifold, timing_);
    next_normal_.clear();
    for (size_t k = 0; k < poly.size(); ++k) {
      const size_t before = pairs_.size();
      detectPair(poly[k].first, poly[k].second, &directions_[k]);
      // Keep a direction for every close pair (GJK's, or the deepest point's normal when
      // in contact), so a pair pays for GJK once, not every step it stays close.
      next_normal_[historyKey(poly[k].first, poly[k].second, 0)] = directions_[k];
      if (pairs_.size() > before) {
        const ContactPair& cp = pairs_.back();
        int deep = cp.first;
        for (int i = cp.first; i < cp.first + cp.count; ++i)
          if (points_[i].depth > points_[deep].depth) deep = i;
        next_normal_[historyKey(cp.a, cp.b, 0)] = points_[deep].normal;
      }
    }
    last_normal_.swap(next_normal_);
  }
}

void Simulator::contactForces() {
  const Options& opt = model_.options;
  const double dt = opt.dt;
  const int64_t step = state_.step;
  std::fill(last_contact_force_.begin(), last_contact_force_.end(), Vec3::Zero());
  std::fill(last_contact_torque_.begin(), last_contact_torque_.end(), Vec3::Zero());
  auto apply = [&](int i, const Vec3& F, const Vec3& p) {
    last_contact_force_[i] += F;
    last_contact_torque_[i] += (p - state_.x[i]).cross(F);
  };
  // The laws need velocities at t + dt; the kick-drift-kick state holds v(t + dt/2). Predict
  // v(t + dt) = v(t + dt/2) + dt/2 a(t) with the previous step's forces: second-order
  // accurate damping (using v(t + dt/2) alone makes the restitution error first order).
  for (size_t i = 0; i < model_.bodies.size(); ++i) {
    const Body& bd = model_.bodies[i];
    if (bd.kind != BodyKind::Dynamic) {
      v_pred_[i] = state_.v[i];
      w_pred_[i] = state_.w[i];
      continue;
    }
    Vec3 f = f_prev_[i], t = tau_prev_[i];
    if (opt.two_d) f.y() = 0, t.x() = 0, t.z() = 0;
    v_pred_[i] = state_.v[i] + f * (0.5 * dt / bd.mass);
    const Vec3 L = state_.L[i] + t * (0.5 * dt);
    if (opt.two_d)
      w_pred_[i] = Vec3(0, L.y() / iyy_[i], 0);
    else if (bd.isotropic)
      w_pred_[i] = L / bd.inertia.x();
    else
      w_pred_[i] = RigidDrift::angularVelocity(state_.q[i], L, bd.inertia);
  }
  auto pointVelocity = [&](int i, const Vec3& p) {
    return Vec3(v_pred_[i] + w_pred_[i].cross(p - state_.x[i]));
  };
  for (const ContactPair& cp : pairs_) {
    const int a = cp.a, b = cp.b;
    const Body& ba = model_.bodies[a];
    const Body& bb = model_.bodies[b];
    const Shape& sa = model_.shapes[ba.shape];
    const Shape& sb = model_.shapes[bb.shape];
    const PairParams& p = model_.pairs().get(ba.material, bb.material);
    const double inv = (ba.kind == BodyKind::Dynamic ? 1.0 / ba.mass : 0.0) +
                       (bb.kind == BodyKind::Dynamic ? 1.0 / bb.mass : 0.0);
    const double m_eff = 1.0 / inv;
    const double ra = sa.type == ShapeType::Plane ? 0.0 : sa.radius;
    const double rb = sb.type == ShapeType::Plane ? 0.0 : sb.radius;
    const double r_eff = (ra > 0 && rb > 0) ? ra * rb / (ra + rb) : std::max(ra, rb);
    const ContactPoint* pts = &points_[cp.first];
    const int n = cp.count;
    // Deepest point: where the per-pair friction acts.
    int deep = 0;
    for (int k = 1; k < n; ++k)
      if (pts[k].depth > pts[deep].depth) deep = k;

    // Patch law for polyhedral face-face contacts.
    Patch patch;
    double lam = 0;
    if (opt.patch_law == PatchLaw::Area && sa.type == ShapeType::Polyhedron && n >= 3) {
      const bool plane = sb.type == ShapeType::Plane;
      if (plane || sb.type == ShapeType::Polyhedron) {
        Vec3 m = Vec3::Zero();
        double off = 0;
        if (plane) {
          m = state_.q[b] * Vec3::UnitZ();
          off = m.dot(state_.x[b]);
        }
        if (facePatch(posed(a), plane ? nullptr : &posed(b), m, off, pts[deep].normal,
                      opt.patch_tilt_full, opt.patch_tilt_off, patch))
          lam = patch.weight;
      }
    }
    double f_rep_points = 0, f_rep_total = 0;
    static thread_local std::vector<double> rep;
    rep.assign(n, 0.0);
    // The pair's spring history; a new entry marks the first step of the contact.
    auto [hist_it, onset] = state_.history.try_emplace(historyKey(a, b, 0));
    SpringHistory& pair_hist = hist_it->second;  // references survive rehashing, iterators do not
    pair_hist.last_step = step;
    if (lam < 1) {
      for (int k = 0; k < n; ++k) {
        const ContactPoint& c = pts[k];
        const Vec3 vrel = pointVelocity(b, c.point) - pointVelocity(a, c.point);
        const double rate = -vrel.dot(c.normal);
        const NormalForce nf = normalForce(p, c.depth, rate, m_eff, r_eff, 1.0,
                                           onset ? onsetDampingScale(c.depth, rate, dt) : 1.0);
        rep[k] = nf.repulsive;
        f_rep_points += nf.repulsive;
        const Vec3 F = c.normal * ((1 - lam) * nf.net());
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
      apply(b, F, patch.center);
      apply(a, -F, patch.center);
      f_rep_total += lam * nf.repulsive;
    }
    // Tangential.
    if (opt.friction_mode != FrictionMode::PerPoint || n == 1) {
      // The seed applies the pair's friction at the deepest point. On a flat face the
      // deepest corner changes from step to step as the body rocks, and the spring, fed by
      // the velocity of a different corner each time, ratchets: a cube on a 10 degree
      // incline (mu = 0.28) creeps at 0.08 m/s^2. PerPair uses the centre of the normal
      // forces instead, which moves continuously.
      Vec3 at = pts[deep].point;
      Vec3 nn = pts[deep].normal;
      if (opt.friction_mode == FrictionMode::PerPair && n > 1 && f_rep_points > 0) {
        Vec3 c = Vec3::Zero(), nsum = Vec3::Zero();
        for (int k = 0; k < n; ++k) c += rep[k] * pts[k].point, nsum += rep[k] * pts[k].normal;
        at = c / f_rep_points;
        nn = nsum.normalized();
      }
      if (lam > 0) {
        at = lam * patch.center + (1 - lam) * at;
        nn = (lam * patch.normal + (1 - lam) * nn).normalized();
      }
      const Vec3 vrel = pointVelocity(b, at) - pointVelocity(a, at);
      const Vec3 vt = vrel - nn * nn.dot(vrel);
      SpringHistory& h = pair_hist;
      const Vec3 Ft =
          tangentialForce(p, f_rep_total, nn, vt, dt, m_eff, pts[deep].depth, r_eff, h.tangential);
      apply(b, Ft, at);
      apply(a, -Ft, at);
      // Rolling resistance, spheres only.
      if (p.mu_roll > 0 && sa.type == ShapeType::Sphere) {
        const Vec3 wrel = w_pred_[a] - w_pred_[b];
        const Vec3 M = rollingTorque(p, f_rep_total, nn, wrel, dt, r_eff, h.rolling);
        last_contact_torque_[a] += M;
        last_contact_torque_[b] -= M;
      }
    } else {
      const double scale = f_rep_points > 0 ? f_rep_total / f_rep_points : 0.0;
      for (int k = 0; k < n; ++k) {
        const ContactPoint& c = pts[k];
        const Vec3 vrel = pointVelocity(b, c.point) - pointVelocity(a, c.point);
        const Vec3 vt = vrel - c.normal * c.normal.dot(vrel);
        SpringHistory& h = state_.history[historyKey(a, b, c.key)];
        h.last_step = step;
        const Vec3 Ft = tangentialForce(p, rep[k] * scale, c.normal, vt, dt, m_eff, c.depth, r_eff,
                                        h.tangential);
        apply(b, Ft, c.point);
        apply(a, -Ft, c.point);
      }
    }
  }
  // Drop the springs of pairs that separated.
  for (auto it = state_.history.begin(); it != state_.history.end();) {
    if (it->second.last_step != step)
      it = state_.history.erase(it);
    else
      ++it;
  }
  for (size_t i = 0; i < model_.bodies.size(); ++i) {
    state_.f[i] += last_contact_force_[i];
    state_.tau[i] += last_contact_torque_[i];
    const Body& b = model_.bodies[i];
    if (b.kind == BodyKind::Kinematic) {
      // Power the wall puts into the particles: -(force on wall).v_wall - (torque on wall).w_wall.
      state_.wall_work +=
          -(last_contact_force_[i].dot(state_.v[i]) + last_contact_torque_[i].dot(state_.w[i])) *
          dt;
    }
  }
}

void Simulator::bodyForces() {
  const Vec3 g = model_.options.gravity;
  for (size_t i = 0; i < model_.bodies.size(); ++i) {
    const Body& b = model_.bodies[i];
    if (moves(i)) state_.f[i] += b.mass * g;
  }
}

void Simulator::halfKick() {
  const double h = 0.5 * model_.options.dt;
  const bool two_d = model_.options.two_d;
  for (size_t i = 0; i < model_.bodies.size(); ++i) {
    const Body& b = model_.bodies[i];
    if (!moves(i)) continue;
    Vec3 f = state_.f[i];
    Vec3 tau = state_.tau[i];
    if (two_d) {
      f.y() = 0;
      tau.x() = tau.z() = 0;
    }
    state_.v[i] += f * (h / b.mass);
    state_.L[i] += tau * h;
    if (two_d) {
      state_.w[i] = Vec3(0, state_.L[i].y() / iyy_[i], 0);
    } else if (b.isotropic) {
      state_.w[i] = state_.L[i] / b.inertia.x();
    } else {
      state_.w[i] = RigidDrift::angularVelocity(state_.q[i], state_.L[i], b.inertia);
    }
  }
}

void Simulator::drift() {
  const double dt = model_.options.dt;
  const bool two_d = model_.options.two_d;
  for (size_t i = 0; i < model_.bodies.size(); ++i) {
    const Body& b = model_.bodies[i];
    if (!moves(i)) continue;
    if (two_d) {
      state_.v[i].y() = 0;
      state_.L[i].x() = state_.L[i].z() = 0;
    }
    state_.x[i] += state_.v[i] * dt;
    if (two_d || b.isotropic) {
      RigidDrift::isotropicRotation(state_.q[i], state_.w[i], dt);
    } else {
      RigidDrift::freeRotation(state_.q[i], state_.L[i], b.inertia, dt);
    }
  }
}

void Simulator::step() {
  const double dt = model_.options.dt;
  if (!energy_init_) {
    // Forces at the initial state, so the first half kick uses them.
    moveWalls(state_.time);
    for (auto& f : state_.f) f.setZero();
    for (auto& t : state_.tau) t.setZero();
    detect();
    contactForces();
    bodyForces();
    initEnergy();
  }
  {
    StageTimer t(times_.integration, timing_);
    checkStepLength();
    halfKick();  // v(t + dt/2), L(t + dt/2) from the forces at t
    drift();     // x(t + dt), q(t + dt)
    state_.time += dt;
    ++state_.step;
    moveWalls(state_.time);
    for (auto& f : state_.f) f.setZero();
    for (auto& t2 : state_.tau) t2.setZero();
  }
  detect();  // contacts at t + dt (broadphase, narrowphase, exact manifolds)
  {
    StageTimer t(times_.forces, timing_);
    contactForces();  // contact laws with the half-step velocities
    bodyForces();     // gravity
  }
  {
    StageTimer t(times_.integration, timing_);
    halfKick();  // v(t + dt), L(t + dt)
    f_prev_ = state_.f;
    tau_prev_ = state_.tau;
    checkGuards();
  }
  ++times_.steps;
}

void Simulator::run(double duration) {
  const double t_end = state_.time + duration;
  while (state_.time < t_end - 0.5 * model_.options.dt) step();
}

void Simulator::checkStepLength() const {
  // A step longer than a fraction of the particle or the thinnest wall can jump a wall:
  // checked before each step moves anything.
  const Options& opt = model_.options;
  const double wall = model_.stability().thinnest_wall;
  for (size_t i = 0; i < model_.bodies.size(); ++i) {
    if (!moves(i)) continue;
    const double reach = opt.max_step_fraction * std::min(size_[i], wall > 0 ? wall : 1e300);
    const double step = state_.v[i].norm() * opt.dt;
    if (step > reach) {
      std::ostringstream s;
      s << "blow-up at t = " << state_.time << " s (step " << state_.step << "): body " << i << " ("
        << model_.shapes[model_.bodies[i].shape].name << ") moves " << step << " m in one step at "
        << state_.v[i].norm() << " m/s, more than " << reach
        << " m (max_step_fraction of the smaller of its size and the thinnest wall, "
        << (wall < 1e300 ? wall : size_[i]) << " m): it could pass through a wall unseen";
      throw BlowUpError(s.str());
    }
  }
}

void Simulator::checkGuards() {
  for (size_t i = 0; i < model_.bodies.size(); ++i) {
    if (!moves(i)) continue;
    const bool ok = state_.x[i].allFinite() && state_.v[i].allFinite() && state_.L[i].allFinite() &&
                    state_.q[i].coeffs().allFinite();
    if (!ok) {
      std::ostringstream s;
      s << "blow-up at t = " << state_.time << " s (step " << state_.step << "): body " << i << " ("
        << model_.shapes[model_.bodies[i].shape].name
        << ") has a non-finite position, velocity or spin";
      throw BlowUpError(s.str());
    }
  }
  const Options& opt = model_.options;
  if (opt.guard_every > 0 && state_.step % opt.guard_every == 0) {
    const double ke = kineticEnergy();
    const double e = ke + potentialEnergy();
    const double budget = energy0_ + state_.wall_work + state_.energy_added;
    // Cohesion is a source: each contact point can release fc dc / 2 + fc^2 / (2 kn).
    const double cohesive = cohesion_energy_per_point_ * static_cast<double>(points_.size());
    const double allowed =
        cohesive + opt.energy_guard_slack * (std::abs(energy0_) + std::abs(state_.wall_work) +
                                             state_.energy_added + energy_scale_);
    if (e - budget > allowed) {
      // Name the fastest body.
      int fast = -1;
      double vmax = -1;
      for (size_t i = 0; i < model_.bodies.size(); ++i)
        if (moves(i) && state_.v[i].norm() > vmax)
          vmax = state_.v[i].norm(), fast = static_cast<int>(i);
      std::ostringstream s;
      s << "blow-up at t = " << state_.time << " s (step " << state_.step << "): mechanical energy "
        << e << " J exceeds the energy supplied (" << budget << " J) by " << e - budget
        << " J with no source; fastest body " << fast << " at " << vmax
        << " m/s. The time step is too large for the contact stiffness.";
      throw BlowUpError(s.str());
    }
  }
}

double Simulator::kineticEnergy() const {
  double e = 0;
  for (size_t i = 0; i < model_.bodies.size(); ++i) {
    const Body& b = model_.bodies[i];
    if (!moves(i)) continue;
    e += 0.5 * b.mass * state_.v[i].squaredNorm() + 0.5 * state_.L[i].dot(state_.w[i]);
  }
  return e;
}

double Simulator::potentialEnergy() const {
  double e = 0;
  for (size_t i = 0; i < model_.bodies.size(); ++i) {
    const Body& b = model_.bodies[i];
    if (moves(i)) e -= b.mass * model_.options.gravity.dot(state_.x[i]);
  }
  return e;
}

}  // namespace facet
