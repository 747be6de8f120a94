#include "scene/runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <random>
#include <sstream>

#include "core/simulator.h"
#include "io/files.h"
#include "io/snapshot.h"
#include "io/vtk.h"

namespace facet {
namespace {

using Clock = std::chrono::steady_clock;
struct Interrupted {};

std::string fmt(const char* f, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

// Extent of body shape `s` along unit direction n when rotated by q (m).
double support(const Shape& s, const Quat& q, const Vec3& n) {
  if (s.type != ShapeType::Polyhedron) return s.radius;
  const Vec3 local = q.conjugate() * n;
  double h = -1e300;
  for (const Vec3& v : s.core.verts()) h = std::max(h, v.dot(local));
  return h + s.radius;
}

Quat randomOrientation(std::mt19937_64& rng, bool two_d) {
  if (two_d) {
    std::uniform_real_distribution<double> a(0, 2 * kPi);
    return Quat(Eigen::AngleAxisd(a(rng), Vec3::UnitY()));
  }
  std::normal_distribution<double> g(0, 1);
  return Quat(g(rng), g(rng), g(rng), g(rng)).normalized();
}

struct Region {
  Vec3 lo, hi;
};

Region fillRegion(const Scene& sc, const BuiltScene& b) {
  if (sc.fill.region_given) return {sc.fill.lo, sc.fill.hi};
  double R = 0;
  for (int i : b.particles)
    R = std::max(R, b.model.shapes[b.model.bodies[i].shape].bounding_radius);
  const HopperSpec& h = sc.hopper;
  const double top = h.height - R - 1e-3, zw = h.wedgeHeight();
  const double lo = std::max(zw + R, h.height - 0.25 * (h.height - zw));
  const double hx = 0.5 * h.width - R - 1e-3;
  const double hy = sc.two_d ? 0 : 0.5 * h.gap;
  return {Vec3(-hx, -hy, std::min(lo, top)), Vec3(hx, hy, top)};
}

class Runner {
 public:
  Runner(const Scene& sc, BuiltScene& b, const RunOptions& o)
      : sc_(sc),
        b_(b),
        opt_(o),
        sim_(b.model),
        rng_(sc.seed * 7919 + 17),
        measure_(sc.measure, sc, b) {
    r_.dt = b.model.options.dt;
    r_.particles = static_cast<int>(b.particles.size());
    sim_.setProfiling(false);
  }

  RunResult run() {
    start_ = last_progress_ = Clock::now();
    say(describeScene(sc_, b_));
    size_t first = 0;
    try {
      if (!opt_.from.empty())
        first = resume();
      else
        prepare();
      for (size_t k = first; k < sc_.stages.size(); ++k) {
        stage_ = sc_.stages[k];
        stage_t0_ = sim_.state().time;
        const auto w0 = Clock::now();
        const long s0 = r_.steps;
        if (stage_ == "fill") fill();
        if (stage_ == "settle") settle();
        if (stage_ == "open") open();
        if (stage_ == "discharge") discharge();
        if (stage_ == "run") plainRun();
        r_.stages.push_back({stage_, r_.steps - s0, sim_.state().time - stage_t0_,
                             std::chrono::duration<double>(Clock::now() - w0).count()});
        info_.stage_done = stage_;
        if (stage_ == "settle" && !opt_.out_dir.empty())
          writeSnapshot(opt_.out_dir + "/settled.facet", sim_.state(), snapshotInfo());
        if (r_.status != "complete") break;  // blocked or out of time: the run ends here
      }
      if (r_.status == "complete" && r_.message.empty()) r_.message = "all stages done";
    } catch (const Interrupted&) {
      r_.status = "interrupted";
      r_.message = "interrupted (Ctrl-C) at t = " + fmt("%.6g", sim_.state().time) +
                   " s in stage " + stage_ + ", step " + std::to_string(sim_.state().step);
    } catch (const BlowUpError& e) {
      r_.status = "blow-up";
      r_.message = std::string(e.what()) + " (stage " + stage_ + ")";
    } catch (const std::exception& e) {
      r_.status = "error";
      r_.message = std::string(e.what()) + " (stage " + stage_ +
                   ", t = " + fmt("%.6g", sim_.state().time) + " s)";
    }
    r_.stage = stage_;
    r_.measured = measure_.finish(sim_.model(), sim_.state());
    r_.sim_time = sim_.state().time;
    r_.wall_time = std::chrono::duration<double>(Clock::now() - start_).count();
    finishDischargeNumbers();
    say("result: " + r_.status + ": " + r_.message);
    r_.render_wall = render_wall_;
    say("  " + std::to_string(r_.steps) + " steps, " + fmt("%.4g", r_.sim_time) +
        " s simulated in " + fmt("%.1f", r_.wall_time) + " s wall" +
        (render_wall_ > 0 ? " (" + fmt("%.1f", render_wall_) + " s of it rendering)" : ""));
    if (r_.open_time >= 0)
      say("  discharged " + std::to_string(r_.discharged) + " of " + std::to_string(r_.particles) +
          " particles (" + fmt("%.1f", 100 * r_.fraction) + " % of the mass)" +
          (r_.blocked ? ", blocked " + fmt("%.3g", r_.blocked_at) + " s after opening" : "") +
          (r_.status == "stopped"
               ? ", flow ended " + fmt("%.3g", r_.blocked_at) + " s after opening"
               : "") +
          "; flow rate " + fmt("%.4g", r_.flow_rate_mass) + " kg/s, " +
          fmt("%.4g", r_.flow_rate_count) + " particles/s");
    if (measure_.active()) {
      const MeasureResult& mr = r_.measured;
      if (mr.done)
        say("measured: " + mr.quantity + " = " + fmt("%.4g", mr.value) +
            (mr.expected >= 0 ? " (the input it should recover: " + fmt("%.4g", mr.expected) +
                                    ", " + fmt("%+.1f", 100 * (mr.value / mr.expected - 1)) + " %)"
                              : "") +
            "\n  " + mr.detail);
      else
        say("measured: nothing (" +
            (mr.detail.empty() ? "the event did not happen in the run" : mr.detail) + ")");
    }
    writeOutputs();
    return r_;
  }

 private:
  void say(const std::string& s) {
    log_ += s + "\n";
    if (opt_.log) *opt_.log << s << std::endl;
  }

  SnapshotInfo snapshotInfo() const {
    SnapshotInfo i = info_;
    i.scene = sc_.name;
    i.open_time = r_.open_time;
    i.discharged = r_.discharged;
    i.discharged_mass = r_.discharged_mass;
    return i;
  }

  void prepare() {
    const Model& m = b_.model;
    for (int i : b_.particles) {
      const ParticleSet& p = sc_.particles[b_.set_of[i]];
      if (p.positions.empty()) {
        sim_.deactivate(i);
        pending_.push_back(i);
      } else {
        sim_.activate(i, m.bodies[i].x0, m.bodies[i].q0, p.velocity, p.spin);
      }
    }
  }

  size_t resume() {
    SnapshotInfo in;
    const State s = readSnapshot(opt_.from, b_.model, in);
    if (in.scene != sc_.name)
      say("note: the snapshot is of scene '" + in.scene + "', this is '" + sc_.name + "'");
    sim_.restore(s);
    info_ = in;
    r_.open_time = in.open_time;
    r_.discharged = in.discharged;
    r_.discharged_mass = in.discharged_mass;
    if (in.stage_done.empty())
      for (int i : b_.particles)
        if (!sim_.active(i)) pending_.push_back(i);
    size_t first = 0;
    if (!in.stage_done.empty()) {
      auto it = std::find(sc_.stages.begin(), sc_.stages.end(), in.stage_done);
      if (it == sc_.stages.end())
        throw SceneError(opt_.from + ": its last stage '" + in.stage_done +
                         "' is not among this scene's stages");
      first = static_cast<size_t>(it - sc_.stages.begin()) + 1;
    }
    say("starting from " + opt_.from + " at t = " + fmt("%.6g", s.time) + " s, after stage '" +
        (in.stage_done.empty() ? "(none)" : in.stage_done) + "'");
    return first;
  }

  void step() {
    sim_.step();
    ++r_.steps;
    measure_.observe(sim_.model(), sim_.state());
    if (opt_.on_frame && opt_.frame_interval > 0 &&
        sim_.state().time >= next_frame_ - 0.5 * r_.dt) {
      const auto w0 = Clock::now();
      opt_.on_frame(sim_);
      render_wall_ += std::chrono::duration<double>(Clock::now() - w0).count();
      next_frame_ = sim_.state().time + opt_.frame_interval;
    }
    if (opt_.stop && opt_.stop->load()) throw Interrupted{};
    if (sc_.output.snapshot_interval > 0 && !opt_.out_dir.empty() &&
        sim_.state().time >= next_snapshot_) {
      next_snapshot_ = sim_.state().time + sc_.output.snapshot_interval;
      std::filesystem::create_directories(opt_.out_dir + "/snapshots");
      char name[64];
      std::snprintf(name, sizeof name, "/snapshots/state_%04d", snapshots_++);
      writeSnapshot(opt_.out_dir + name + ".facet", sim_.state(), snapshotInfo());
      if (sc_.output.vtk) writeVtk(opt_.out_dir + name + ".vtk", b_.model, sim_.state(), b_.set_of);
    }
  }

  // A progress line every few wall seconds: simulated time, speed and time left.
  void progress(const std::string& detail, double stage_limit) {
    const auto now = Clock::now();
    if (std::chrono::duration<double>(now - last_progress_).count() < opt_.progress_every) return;
    const double wall = std::chrono::duration<double>(now - start_).count();
    const double dsim = sim_.state().time - progress_sim_;
    const double dwall = std::chrono::duration<double>(now - last_progress_).count();
    last_progress_ = now;
    progress_sim_ = sim_.state().time;
    const double elapsed = sim_.state().time - stage_t0_;
    const double rate = dsim / dwall;  // simulated s per wall s
    std::ostringstream s;
    s << "[" << stage_ << "] t = " << fmt("%.4f", sim_.state().time) << " s, "
      << fmt("%.0f", dsim / r_.dt / dwall) << " steps/s, " << detail << ", at most "
      << fmt("%.0f", rate > 0 ? std::max(0.0, stage_limit - elapsed) / rate : 0)
      << " s left in this stage (" << fmt("%.0f", wall) << " s so far)";
    say(s.str());
  }

  int activeParticles() const {
    int n = 0;
    for (int i : b_.particles) n += sim_.active(i);
    return n;
  }

  bool tryInsert(int body, const Region& reg) {
    const Model& m = b_.model;
    const Shape& s = m.shapes[m.bodies[body].shape];
    std::uniform_real_distribution<double> u(0, 1);
    for (int attempt = 0; attempt < 20; ++attempt) {
      const Quat q = randomOrientation(rng_, sc_.two_d);
      Vec3 x;
      for (int k = 0; k < 3; ++k) x[k] = reg.lo[k] + (reg.hi[k] - reg.lo[k]) * u(rng_);
      if (sc_.two_d) x.y() = 0;
      if (!fitsWalls(s, q, x)) continue;
      bool free = true;
      for (int j : b_.particles) {
        if (!sim_.active(j)) continue;
        const double rr = s.bounding_radius + m.shapes[m.bodies[j].shape].bounding_radius;
        if ((sim_.state().x[j] - x).squaredNorm() < rr * rr) {
          free = false;
          break;
        }
      }
      if (!free) continue;
      const ParticleSet& p = sc_.particles[b_.set_of[body]];
      sim_.activate(body, x, q, p.velocity + sc_.fill.speed * Vec3(0, 0, -1), p.spin);
      return true;
    }
    return false;
  }

  // No overlap with any wall: planes by the rotated shape's support, boxes (conservatively)
  // by the bounding sphere against the box's face planes.
  bool fitsWalls(const Shape& s, const Quat& q, const Vec3& x) const {
    const Model& m = b_.model;
    for (size_t w = 0; w < m.bodies.size(); ++w) {
      const Body& wb = m.bodies[w];
      if (wb.kind == BodyKind::Dynamic || !sim_.active(static_cast<int>(w))) continue;
      const Shape& ws = m.shapes[wb.shape];
      const Vec3& c = sim_.state().x[w];
      const Quat& wq = sim_.state().q[w];
      if (ws.type == ShapeType::Plane) {
        const Vec3 n = wq * Vec3::UnitZ();
        if (n.dot(x - c) - support(s, q, -n) < 1e-4) return false;
      } else if (ws.type == ShapeType::Polyhedron) {
        const Vec3 local = wq.conjugate() * (x - c);
        double dist = -1e300;
        for (const PolyFace& f : ws.core.faces())
          dist = std::max(dist, f.normal.dot(local) - f.offset);
        if (dist - ws.radius < s.bounding_radius + 1e-4) return false;
      }
    }
    return true;
  }

  void fill() {
    const Region reg = fillRegion(sc_, b_);
    const size_t total = pending_.size();
    size_t done = 0;
    while (done < total) {
      const double elapsed = sim_.state().time - stage_t0_;
      const size_t due = std::min(total, static_cast<size_t>(sc_.fill.rate * elapsed) + 1);
      while (done < due && tryInsert(pending_[done], reg)) ++done;
      if (elapsed > sc_.fill.max_time)
        throw SceneError("particles cannot fit in the fill region: " + std::to_string(done) +
                         " of " + std::to_string(total) + " poured in " +
                         fmt("%.3g", sc_.fill.max_time) +
                         " s ([fill] max_time); enlarge the region or lower the rate");
      step();
      progress(std::to_string(done) + " of " + std::to_string(total) + " particles in",
               total / sc_.fill.rate);
    }
    pending_.clear();
    r_.fill_end = sim_.state().time;
    say("fill: " + std::to_string(total) + " particles poured by t = " + fmt("%.4g", r_.fill_end) +
        " s");
  }

  double kePerParticle() const {
    const int n = activeParticles();
    return n > 0 ? sim_.kineticEnergy() / n : 0;
  }

  void settle() {
    double ke = kePerParticle();
    while (true) {
      const double elapsed = sim_.state().time - stage_t0_;
      if (sim_.state().step % 200 == 0) {
        ke = kePerParticle();
        if (ke < sc_.settle.ke_per_particle && elapsed >= sc_.settle.min_time) {
          r_.settled = true;
          break;
        }
      }
      if (elapsed >= sc_.settle.max_time) {
        ke = kePerParticle();
        break;
      }
      step();
      progress("kinetic energy " + fmt("%.3g", ke) + " J per particle (target " +
                   fmt("%.3g", sc_.settle.ke_per_particle) + ")",
               sc_.settle.max_time);
    }
    r_.settle_end = sim_.state().time;
    r_.settle_ke = ke;
    r_.packing_height = packingHeight();
    say(std::string("settle: ") + (r_.settled ? "at rest" : "NOT at rest (time limit)") +
        " at t = " + fmt("%.4g", r_.settle_end) + " s, kinetic energy " + fmt("%.3g", ke) +
        " J per particle; packing height " + fmt("%.4g", r_.packing_height) + " m");
  }

  // The free surface: the 95th percentile of the particles' tops (z + bounding radius) (m).
  double packingHeight() const {
    std::vector<double> tops;
    const Model& m = b_.model;
    for (int i : b_.particles)
      if (sim_.active(i))
        tops.push_back(sim_.state().x[i].z() + m.shapes[m.bodies[i].shape].bounding_radius);
    if (tops.empty()) return 0;
    std::sort(tops.begin(), tops.end());
    return tops[static_cast<size_t>(0.95 * (tops.size() - 1))];
  }

  void open() {
    while (sim_.state().time - stage_t0_ < sc_.open.delay - 0.5 * r_.dt) {
      step();
      progress("waiting to open", sc_.open.delay);
    }
    if (b_.gate >= 0) sim_.deactivate(b_.gate);
    r_.open_time = sim_.state().time;
    say("open: the gate is removed at t = " + fmt("%.6g", r_.open_time) + " s");
  }

  void discharge() {
    if (r_.open_time < 0)
      throw SceneError("stage \"discharge\" needs the gate opened first (\"open\")");
    const Model& m = b_.model;
    double lastOut = std::max(r_.open_time, sim_.state().time);
    double nextSample = sim_.state().time;
    auto sample = [&] {
      r_.curve.push_back({sim_.state().time - r_.open_time, r_.discharged, r_.discharged_mass,
                          r_.discharged_mass / b_.total_mass});
    };
    while (true) {
      // A particle below the orifice is on its way out: the blockage clock waits for it.
      bool inTransit = false;
      int remaining = 0;
      for (int i : b_.particles) {
        if (!sim_.active(i)) continue;
        const double z = sim_.state().x[i].z();
        if (z < b_.exit_z) {
          sim_.deactivate(i);
          ++r_.discharged;
          r_.discharged_mass += m.bodies[i].mass;
          lastOut = sim_.state().time;
          continue;
        }
        ++remaining;
        if (z < 0) inTransit = true;
      }
      if (inTransit) lastOut = sim_.state().time;
      if (sim_.state().time >= nextSample - 1e-12) {
        sample();
        nextSample += sc_.output.curve_interval;
      }
      const double since = sim_.state().time - r_.open_time;
      if (remaining == 0) {
        r_.message = "the silo is empty";
        break;
      }
      if (sim_.state().time - lastOut >= sc_.discharge.blocked_after) {
        // Blocked (an arch: particles rest over the opening), or the flow has ended with
        // the rest in dead zones beside it (a flat-bottomed hopper).
        int over = 0;
        for (int i : b_.particles)
          if (sim_.active(i) && std::abs(sim_.state().x[i].x()) < 0.5 * sc_.hopper.orifice) ++over;
        r_.blocked_at = lastOut - r_.open_time;
        if (over > 0) {
          r_.status = "blocked";
          r_.blocked = true;
          r_.message = "blocked: no particle left for " + fmt("%.3g", sc_.discharge.blocked_after) +
                       " s with " + std::to_string(over) +
                       " resting over the orifice; the last left " + fmt("%.4g", r_.blocked_at) +
                       " s after opening";
        } else {
          r_.status = "stopped";
          r_.message = "the flow ended " + fmt("%.4g", r_.blocked_at) + " s after opening; " +
                       std::to_string(remaining) +
                       " particles rest beside the orifice (dead zones), none over it";
        }
        break;
      }
      if (since >= sc_.discharge.max_time) {
        r_.status = "time limit";
        r_.message = "[discharge] max_time " + fmt("%.3g", sc_.discharge.max_time) + " s reached";
        break;
      }
      step();
      progress(std::to_string(r_.discharged) + " of " + std::to_string(r_.particles) + " out (" +
                   fmt("%.1f", 100 * r_.discharged_mass / b_.total_mass) + " % of the mass)",
               sc_.discharge.max_time);
    }
    sample();
  }

  // Runs for [run] duration, or until the scene's measurement has its answer.
  void plainRun() {
    while (sim_.state().time - stage_t0_ < sc_.run.duration - 0.5 * r_.dt) {
      step();
      if (measure_.active() && measure_.observe(sim_.model(), sim_.state())) break;
      progress("running", sc_.run.duration);
    }
  }

  void finishDischargeNumbers() {
    r_.fraction = b_.total_mass > 0 ? r_.discharged_mass / b_.total_mass : 0;
    const SteadyFlow f = steadyFlow(r_.curve);
    r_.flow_rate_mass = f.mass_rate;
    r_.flow_rate_count = f.count_rate;
  }

  void writeOutputs() {
    if (opt_.out_dir.empty()) return;
    const std::string& d = opt_.out_dir;
    try {
      if (!r_.curve.empty()) {
        std::ostringstream c;
        c << "time_since_open_s,particles_discharged,mass_discharged_kg,fraction_discharged\n";
        c << std::setprecision(9);
        for (const CurvePoint& p : r_.curve)
          c << p.t << "," << p.particles << "," << p.mass << "," << p.fraction << "\n";
        writeFileAtomic(d + "/discharge.csv", c.str());
      }
      writeSnapshot(d + "/final.facet", sim_.state(), snapshotInfo());
      if (sc_.output.vtk) writeVtk(d + "/final.vtk", b_.model, sim_.state(), b_.set_of);
      writeFileAtomic(d + "/summary.json", summaryJson(sc_, r_));
      say("outputs in " + d + "/: summary.json, log.txt, final.facet" +
          std::string(sc_.output.vtk ? ", final.vtk" : "") +
          (r_.curve.empty() ? "" : ", discharge.csv") +
          (r_.settle_end >= 0 ? ", settled.facet" : "") + (snapshots_ ? ", snapshots/" : ""));
      writeFileAtomic(d + "/log.txt", log_);
    } catch (const std::exception& e) {
      say(std::string("error writing the outputs: ") + e.what());
    }
  }

  const Scene& sc_;
  BuiltScene& b_;
  const RunOptions& opt_;
  Simulator sim_;
  RunResult r_;
  std::mt19937_64 rng_;
  std::string log_, stage_ = "start";
  Clock::time_point start_, last_progress_;
  double progress_sim_ = 0, stage_t0_ = 0, next_snapshot_ = 0, next_frame_ = 0;
  double render_wall_ = 0;  // wall time spent in on_frame (s)
  int snapshots_ = 0;
  std::vector<int> pending_;
  SnapshotInfo info_;
  Measurement measure_;
};

std::string jsonString(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\')
      o += '\\', o += c;
    else if (c == '\n')
      o += "\\n";
    else if (static_cast<unsigned char>(c) < 0x20)
      o += ' ';
    else
      o += c;
  }
  return o + "\"";
}

}  // namespace

std::string summaryJson(const Scene& sc, const RunResult& r) {
  std::ostringstream o;
  o << std::setprecision(9);
  // Negative times and heights mean "did not happen": null.
  auto num = [&](const char* k, double v, bool comma = true) {
    o << "  " << jsonString(k) << ": ";
    if (std::isfinite(v) && v >= 0)
      o << v;
    else
      o << "null";
    if (comma) o << ",";
    o << "\n";
  };
  o << "{\n  \"scene\": " << jsonString(sc.name) << ",\n  \"file\": " << jsonString(sc.path)
    << ",\n  \"status\": " << jsonString(r.status) << ",\n  \"message\": " << jsonString(r.message)
    << ",\n  \"stopped_in_stage\": " << jsonString(r.stage)
    << ",\n  \"blocked\": " << (r.blocked ? "true" : "false")
    << ",\n  \"settled\": " << (r.settled ? "true" : "false") << ",\n  \"overrides\": [";
  for (size_t i = 0; i < sc.overrides.size(); ++i)
    o << (i ? ", " : "") << jsonString(sc.overrides[i]);
  o << "],\n";
  num("seed", static_cast<double>(sc.seed));
  num("particles", r.particles);
  num("particles_discharged", r.discharged);
  num("mass_discharged_kg", r.discharged_mass);
  num("fraction_discharged", r.fraction);
  num("flow_rate_kg_per_s", r.flow_rate_mass);
  num("flow_rate_particles_per_s", r.flow_rate_count);
  num("last_out_after_opening_s", r.blocked_at);
  num("packing_height_m", r.packing_height);
  num("settle_kinetic_energy_per_particle_J", r.settle_ke);
  num("fill_end_s", r.fill_end);
  num("settle_end_s", r.settle_end);
  num("open_time_s", r.open_time);
  num("dt_s", r.dt);
  num("steps", static_cast<double>(r.steps));
  num("simulated_time_s", r.sim_time);
  num("render_wall_time_s", r.render_wall);
  num("wall_time_s", r.wall_time, !r.measured.quantity.empty());
  if (!r.measured.quantity.empty()) {
    o << "  \"measured\": {\"quantity\": " << jsonString(r.measured.quantity) << ", \"value\": ";
    if (r.measured.done)
      o << r.measured.value;
    else
      o << "null";
    o << ", \"expected\": ";
    if (r.measured.expected >= 0)
      o << r.measured.expected;
    else
      o << "null";
    if (r.measured.corrected >= 0) o << ", \"corrected\": " << r.measured.corrected;
    o << ", \"how\": " << jsonString(r.measured.detail) << "}\n";
  }
  o << "}\n";
  return o.str();
}

SteadyFlow steadyFlow(const std::vector<CurvePoint>& curve) {
  SteadyFlow f;
  if (curve.empty()) return f;
  const double total = curve.back().mass;
  double n = 0, st = 0, sm = 0, sc = 0, stt = 0, stm = 0, stc = 0;
  for (const CurvePoint& p : curve) {
    if (total <= 0 || p.mass < 0.2 * total || p.mass > 0.8 * total) continue;
    n += 1, st += p.t, sm += p.mass, sc += p.particles, stt += p.t * p.t, stm += p.t * p.mass,
        stc += p.t * p.particles;
  }
  const double den = n * stt - st * st;
  if (n >= 3 && den > 0) {
    f.mass_rate = (n * stm - st * sm) / den;
    f.count_rate = (n * stc - st * sc) / den;
  } else if (curve.back().t > 0) {
    f.mass_rate = total / curve.back().t;
    f.count_rate = curve.back().particles / curve.back().t;
  }
  return f;
}

// What the 60-degree dice studies found (scenes/studies/REPORT.md): through an orifice of
// about 6 particle diameters, polyhedra block in some seeds and not others, and flow rates
// spread widely between seeds, so one run decides nothing about a setting or an experiment.
static std::string narrowOrificeWarning(const Scene& sc, const BuiltScene& b) {
  if (!sc.hopper.enabled || std::count(sc.stages.begin(), sc.stages.end(), "discharge") == 0)
    return "";
  const Model& m = b.model;
  double d = 0;  // the largest polyhedron's equivalent-volume diameter (m)
  std::string name;
  for (int i : b.particles) {
    const Shape& sh = m.shapes[m.bodies[i].shape];
    const double di = std::cbrt(6 * sh.volume / kPi);
    if (sh.type == ShapeType::Polyhedron && di > d) d = di, name = sc.particles[b.set_of[i]].name;
  }
  const double ratio = d > 0 ? sc.hopper.orifice / d : 1e300;
  if (ratio >= 8) return "";
  return "the orifice (" + fmt("%.3g", sc.hopper.orifice) + " m) is " + fmt("%.2g", ratio) +
         " equivalent diameters of the largest polyhedron ('" + name + "', " + fmt("%.3g", d) +
         " m). Through 12 cm (5.6 of the study's d20) facet's 322 dice blocked in 8 of 42 "
         "runs, their flow rates spread 29 % between packings, and a 1 % shorter time step "
         "alone moved one packing's flow rate by up to 17 % "
         "(scenes/studies/REPORT.md): compare settings or experiments over several seeds "
         "(scripts/study.py), not one run";
}

std::string describeScene(const Scene& sc, const BuiltScene& b) {
  const Model& m = b.model;
  std::ostringstream o;
  o << "scene: " << sc.name << " (" << sc.path << "), " << (sc.two_d ? "2D" : "3D") << ", seed "
    << sc.seed << "\n";
  for (const std::string& s : sc.overrides) o << "  --set " << s << "\n";
  o << "particles: " << b.particles.size() << " in " << sc.particles.size()
    << " set(s), total mass " << fmt("%.5g", b.total_mass) << " kg\n";
  for (size_t s = 0; s < sc.particles.size(); ++s) {
    const ParticleSet& p = sc.particles[s];
    int body = -1;
    for (int i : b.particles)
      if (b.set_of[i] == static_cast<int>(s)) body = i;
    const Shape& sh = m.shapes[m.bodies[body].shape];
    o << "  " << std::left << std::setw(10) << p.name << std::right << std::setw(5) << p.count
      << "  ";
    if (sh.type == ShapeType::Sphere)
      o << (sh.disc ? "disc" : "sphere") << " d = " << fmt("%.4g", 2 * sh.radius) << " m";
    else
      o << (sh.radius > 0 ? "rounded" : "sharp") << " polyhedron, " << sh.core.verts().size()
        << " vertices, " << sh.core.faces().size() << " faces"
        << (sh.radius > 0 ? ", r = " + fmt("%.3g", sh.radius) + " m" : "");
    o << ", " << fmt("%.4g", sh.volume) << " m^3, " << fmt("%.4g", m.bodies[body].mass)
      << " kg each, " << p.material << "\n";
  }
  if (sc.hopper.enabled) {
    const HopperSpec& h = sc.hopper;
    o << "hopper: width " << h.width << " m, height " << h.height << " m, half-angle "
      << h.half_angle_deg << " deg (wedge " << fmt("%.4g", h.wedgeHeight()) << " m high), orifice "
      << h.orifice << " m" << (sc.two_d ? "" : ", plate gap " + fmt("%.4g", h.gap) + " m")
      << ", walls " << h.wall_thickness << " m thick, " << h.material << "\n";
  }
  if (!sc.walls.empty()) o << "walls: " << sc.walls.size() << " more ([[wall]])\n";
  const StabilityInfo& st = m.stability();
  o << "time step: " << fmt("%.3g", m.options.dt) << " s"
    << (sc.dt_auto ? " (auto: contact time / " + fmt("%.0f", sc.steps_per_contact) +
                         ", at most half the critical step)"
                   : "")
    << "; critical " << fmt("%.3g", st.dt_critical) << " s, contact time "
    << fmt("%.3g", st.contact_time) << " s, " << fmt("%.0f", st.steps_per_contact)
    << " steps per contact\n";
  if (!st.limiting.empty()) o << "  limited by " << st.limiting << "\n";
  o << "method: patch law " << (m.options.patch_law == PatchLaw::Area ? "area" : "point")
    << ", friction "
    << (m.options.friction_mode == FrictionMode::PerPair          ? "per pair"
        : m.options.friction_mode == FrictionMode::PerPairDeepest ? "per pair at the deepest point"
                                                                  : "per point")
    << "\nstages:";
  for (const std::string& s : sc.stages) {
    o << " " << s;
    if (s == "fill") {
      const Region reg = fillRegion(sc, b);
      o << " (" << sc.fill.rate << " particles/s into x " << fmt("%.3g", reg.lo.x()) << ".."
        << fmt("%.3g", reg.hi.x()) << ", z " << fmt("%.3g", reg.lo.z()) << ".."
        << fmt("%.3g", reg.hi.z()) << " m)";
    }
    if (s == "settle")
      o << " (to " << sc.settle.ke_per_particle << " J per particle, at most " << sc.settle.max_time
        << " s)";
    if (s == "open") o << " (after " << sc.open.delay << " s)";
    if (s == "discharge")
      o << " (at most " << sc.discharge.max_time << " s, blocked after "
        << sc.discharge.blocked_after
        << " s without a particle out, out below z = " << fmt("%.3g", b.exit_z) << " m)";
    if (s == "run") o << " (" << sc.run.duration << " s)";
  }
  o << "\n";
  for (const std::string& w : st.warnings) o << "warning: " << w << "\n";
  const std::string narrow = narrowOrificeWarning(sc, b);
  if (!narrow.empty()) o << "warning: " << narrow << "\n";
  for (const std::string& n : b.notes) o << "note: " << n << "\n";
  return o.str();
}

void checkFit(const Scene& sc, const BuiltScene& b) {
  const Model& m = b.model;
  const bool fills = std::count(sc.stages.begin(), sc.stages.end(), "fill") > 0;
  const Region reg = fillRegion(sc, b);
  if (fills && sc.hopper.enabled)
    for (int k = 0; k < 3; ++k)
      if (reg.hi[k] < reg.lo[k])
        throw SceneError(sc.path +
                         ": particles cannot fit in the fill region: the default region "
                         "above the silo is empty (the particles are too large for the hopper)");
  std::mt19937_64 rng(12345);
  double volume = 0;
  for (size_t s = 0; s < sc.particles.size(); ++s) {
    int body = -1;
    for (int i : b.particles)
      if (b.set_of[i] == static_cast<int>(s)) body = i;
    const Shape& sh = m.shapes[m.bodies[body].shape];
    volume += sh.volume * sc.particles[s].count;
    if (!sc.hopper.enabled || sc.two_d) continue;
    double thinnest = 1e300;
    for (int t = 0; t < 4000 && thinnest >= sc.hopper.gap; ++t) {
      const Quat q = randomOrientation(rng, false);
      thinnest = std::min(thinnest, support(sh, q, Vec3::UnitY()) + support(sh, q, -Vec3::UnitY()));
    }
    if (thinnest >= sc.hopper.gap)
      throw SceneError(
          sc.path + ": particles '" + sc.particles[s].name +
          "' cannot fit between the plates: [hopper] gap = " + fmt("%.4g", sc.hopper.gap) +
          " m, and no orientation tried is thinner than " + fmt("%.4g", thinnest) + " m");
  }
  if (sc.hopper.enabled) {
    const HopperSpec& h = sc.hopper;
    const double zw = h.wedgeHeight();
    const double area = 0.5 * (h.width + h.orifice) * zw + h.width * (h.height - zw);  // (m^2)
    const double silo = area * (sc.two_d ? 1.0 : h.gap);
    const double packed = sc.two_d ? 0 : volume / 0.6;  // random packing near 60 % solid
    if (!sc.two_d && packed > silo)
      throw SceneError(sc.path + ": particles cannot fit in the silo: " + fmt("%.4g", volume) +
                       " m^3 of particles need about " + fmt("%.4g", packed) +
                       " m^3 at 60 % packing, the silo holds " + fmt("%.4g", silo) + " m^3");
  }
}

RunResult runScene(const Scene& scene, BuiltScene& built, const RunOptions& options) {
  if (!options.out_dir.empty()) std::filesystem::create_directories(options.out_dir);
  Runner runner(scene, built, options);
  return runner.run();
}

}  // namespace facet
