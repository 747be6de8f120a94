#include "run/runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>

#include "core/simulator.h"
#include "io/files.h"
#include "io/snapshot.h"
#include "io/text.h"
#include "io/vtp.h"
#include "run/checkpoint.h"
#include "run/describe.h"
#include "run/discharge_counter.h"
#include "run/fill.h"
#include "run/settle.h"
#include "run/summary.h"

namespace facet {
namespace {

using Clock = std::chrono::steady_clock;
struct Interrupted {};

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The pairs in contact at the last step with their force magnitudes, for the network file.
std::vector<PairForce> pairForcesOf(const Simulator& sim) {
  std::vector<PairForce> out;
  const auto& pairs = sim.contactPairs();
  const auto& fn = sim.pairNormalForces();
  const auto& ft = sim.pairTangentialForces();
  for (size_t k = 0; k < pairs.size() && k < fn.size(); ++k)
    out.push_back({pairs[k].a, pairs[k].b, fn[k], ft[k]});
  return out;
}

// The ParaView files of one state: name.vtp (particles) and name_contacts.vtp.
void writeParaView(const std::string& stem, const BuiltScene& b, const Simulator& sim) {
  writeParticlesVtp(stem + ".vtp", b.model, sim.state(), b.set_of);
  writeContactsVtp(stem + "_contacts.vtp", sim.state(), b.model, pairForcesOf(sim));
}

// Snapshots (.facet, and with [output] vtk the ParaView files, listed with their simulated
// times in particles.pvd and contacts.pvd) every [output] snapshot_interval, numbered.
class SnapshotWriter : public RunObserver {
 public:
  SnapshotWriter(const Scene& sc, const BuiltScene& b, const Simulator& sim, const std::string& dir,
                 const std::function<SnapshotInfo()>& info)
      : sc_(sc), b_(b), sim_(sim), dir_(dir), info_(info) {}
  double interval() const override { return sc_.output.snapshot_interval; }
  void observe(const Model&, const State& state) override {
    std::filesystem::create_directories(dir_ + "/snapshots");
    char name[64];
    std::snprintf(name, sizeof name, "snapshots/state_%04d", count_++);
    writeSnapshot(dir_ + "/" + name + ".facet", b_.model, state, info_());
    if (!sc_.output.vtk) return;
    writeParaView(dir_ + "/" + name, b_, sim_);
    particles_.emplace_back(state.time, std::string(name) + ".vtp");
    contacts_.emplace_back(state.time, std::string(name) + "_contacts.vtp");
    writePvd(dir_ + "/particles.pvd", particles_);
    writePvd(dir_ + "/contacts.pvd", contacts_);
  }
  int count() const { return count_; }
  // What a checkpoint keeps: the files written so far (a resumed run goes on numbering).
  void save(RunProgress& p) const {
    p.snapshots_written = count_;
    p.pvd_particles = particles_;
    p.pvd_contacts = contacts_;
  }
  void restore(const RunProgress& p) {
    count_ = p.snapshots_written;
    particles_ = p.pvd_particles;
    contacts_ = p.pvd_contacts;
  }

 private:
  const Scene& sc_;
  const BuiltScene& b_;
  const Simulator& sim_;
  std::string dir_;
  std::function<SnapshotInfo()> info_;
  int count_ = 0;
  std::vector<std::pair<double, std::string>> particles_, contacts_;
};

// A progress line every few wall seconds: simulated time, speed, the stage's own detail
// (asked for only when a line is due) and the time left.
class ProgressLines : public RunObserver {
 public:
  ProgressLines(double every, std::function<void(const std::string&)> say)
      : every_(every), say_(std::move(say)), start_(Clock::now()), last_(start_) {}
  // The stage now running: its name, start (s), time limit (s) and detail line.
  void stage(const std::string& name, double t0, double limit,
             std::function<std::string()> detail) {
    name_ = name, t0_ = t0, limit_ = limit, detail_ = std::move(detail);
    rate_ = 0;  // a stage runs at its own speed
  }
  // A run resumed at simulated time t: the next line's speed counts from there.
  void resumeAt(double t) { sim_at_last_ = t; }
  void observe(const Model& model, const State& st) override {
    const auto now = Clock::now();
    const double dwall = std::chrono::duration<double>(now - last_).count();
    if (dwall < every_ || !detail_) return;
    const double dsim = st.time - sim_at_last_;
    last_ = now;
    sim_at_last_ = st.time;
    // The time left from the speed of the last windows (simulated s per wall s), each
    // weighing half: one window alone swings with the machine's load. A window far longer
    // than a line's interval had the run stopped or starved (kill -STOP, a suspended
    // laptop): it says nothing of the speed once it runs, and is left out.
    const double window_rate = dsim / dwall;
    if (dwall <= 3 * every_ || rate_ <= 0)
      rate_ = rate_ > 0 ? 0.5 * rate_ + 0.5 * window_rate : window_rate;
    std::ostringstream s;
    s << "[" << name_ << "] t = " << fmt("%.4f", st.time) << " s, "
      << fmt("%.0f", dsim / model.options.dt / dwall) << " steps/s, " << detail_() << ", at most "
      << fmt("%.0f", rate_ > 0 ? std::max(0.0, limit_ - (st.time - t0_)) / rate_ : 0)
      << " s left in this stage (" << fmt("%.0f", since(start_)) << " s so far)";
    say_(s.str());
  }

 private:
  double every_;
  std::function<void(const std::string&)> say_;
  Clock::time_point start_, last_;
  double sim_at_last_ = 0, t0_ = 0, limit_ = 0;
  double rate_ = 0;  // the smoothed speed (simulated s per wall s)
  std::string name_;
  std::function<std::string()> detail_;
};

}  // namespace

class Runner {
 public:
  Runner(const Scene& sc, BuiltScene& b, const RunOptions& o)
      : sc_(sc),
        b_(b),
        opt_(o),
        sim_(b.model),
        rng_(sc.seed * 7919 + 17),
        measure_(sc.measure, sc, b),
        snapshots_(sc, b, sim_, o.out_dir, [this] { return snapshotInfo(); }),
        progress_(o.progress_every, [this](const std::string& line) { say(line); }) {
    r_.dt = b.model.options.dt;
    r_.particles = static_cast<int>(b.particles.size());
    r_.total_mass = b.total_mass;
    sim_.setProfiling(o.profile);
    if (measure_.active()) observers_.push_back({&measure_, 0, false});
    for (RunObserver* obs : o.observers) observers_.push_back({obs, 0, true});
    if (sc.output.snapshot_interval > 0 && !o.out_dir.empty())
      observers_.push_back({&snapshots_, 0, false});
    observers_.push_back({&progress_, 0, false});
    // A run that measures a calibration cannot be continued: the measurement would cover
    // only the part after the checkpoint.
    checkpoints_ = o.checkpoints && !o.out_dir.empty() && !measure_.active();
    if (checkpoints_ || o.resume) fingerprint_ = runFingerprint(sc, b.model);
  }

  // The scene's stages not yet run.
  std::vector<StageKind> stagesLeft() const {
    return {sc_.stages.begin() + static_cast<long>(std::min(next_, sc_.stages.size())),
            sc_.stages.end()};
  }
  bool ended() const { return ended_; }
  const Simulator& simulator() const { return sim_; }
  const RunResult& result() const { return r_; }
  SnapshotInfo snapshotInfo() const {
    SnapshotInfo i = info_;
    i.scene = sc_.name;
    i.open_time = r_.open_time;
    i.discharged = r_.discharged;
    i.discharged_mass = r_.discharged_mass;
    return i;
  }

  // The next stage. False once the run has ended (every stage done, or one ended it).
  bool runNextStage() {
    return guarded([&] {
      if (next_ >= sc_.stages.size()) {
        ended_ = true;
        return;
      }
      const StageKind stage = sc_.stages[next_];
      r_.stage = stageName(stage);
      if (!mid_stage_) {  // a stage resumed from a checkpoint keeps its start
        stage_t0_ = sim_.state().time;
        stage_steps0_ = r_.steps;
        stage_wall_before_ = 0;
      }
      mid_stage_ = false;
      stage_w0_ = Clock::now();
      sim_.resetProfile();
      b_.model.setTimeStep(stageTimeStep(stage));
      in_stage_ = true;
      runStage(stage);
      in_stage_ = false;
      r_.stages.push_back({stage, r_.steps - stage_steps0_, sim_.state().time - stage_t0_,
                           stage_wall_before_ + since(stage_w0_), sim_.profile(), dt()});
      ++next_;
      info_.stage_done = stageName(stage);
      if (opt_.stage_done && r_.outcome == Outcome::Complete) opt_.stage_done(stage, sim_.state());
      if (stage == StageKind::Settle && !opt_.out_dir.empty())
        writeSnapshot(opt_.out_dir + "/settled.facet", b_.model, sim_.state(), snapshotInfo());
      // Blocked or out of time: it ends here.
      if (r_.outcome != Outcome::Complete || next_ >= sc_.stages.size()) ended_ = true;
    });
  }

  // `n` steps at the current time step, outside any stage (observers and a sliding gate as
  // in a stage). False once the run has ended.
  bool advance(long n) {
    return guarded([&] {
      for (long k = 0; k < n; ++k) step();
    });
  }

  // The result, the log's last lines and the output files; the run ends.
  RunResult finish() {
    if (finished_) return r_;
    if (!started_) guarded([] {});
    finished_ = ended_ = true;
    if (r_.outcome == Outcome::Complete && r_.message.empty())
      r_.message = next_ >= sc_.stages.size()
                       ? "all stages done"
                       : "ended by the caller after " +
                             (next_ ? "stage " + std::string(stageName(sc_.stages[next_ - 1]))
                                    : std::string("no stage"));
    r_.measured = measure_.finish(sim_.model(), sim_.state());
    r_.sim_time = sim_.state().time;
    r_.wall_time = wall_before_ + since(start_);
    r_.pieces = pieces_;
    // A checkpoint is kept only for a run that can go on (interrupted); one that ended any
    // other way has nothing to continue. One this run could not start from (another scene's,
    // a broken one) is left as it is.
    if (begun_ && !opt_.out_dir.empty() && r_.outcome != Outcome::Interrupted)
      removeCheckpoint(opt_.out_dir);
    r_.fraction = b_.total_mass > 0 ? r_.discharged_mass / b_.total_mass : 0;
    const SteadyFlow f = steadyFlow(r_.curve);
    r_.flow_rate_mass = f.mass_rate;
    r_.flow_rate_count = f.count_rate;
    r_.flow_rate_passed = steadyFlowPassed(r_.curve).mass_rate;
    r_.steady_after = timeToSteady(r_.curve, r_.flow_rate_passed);
    report();
    writeOutputs();
    return r_;
  }

 private:
  // The start, once: the particles placed (or the snapshot restored), then checked.
  void begin() {
    start_ = Clock::now();
    cpu_at_start_ = processCpuTime();
    if (opt_.resume) {  // the run's own state, checked when it was written
      next_ = resumeCheckpoint();
      return;
    }
    say(describeScene(sc_, b_));
    next_ = opt_.from.empty() ? prepare() : resume();
    // A start with particles deep in each other or in a wall (placed so, or a snapshot
    // edited or of another set-up) is refused here, before the energy guard blames the time
    // step for the energy it releases.
    Simulator probe(b_.model);
    probe.restore(sim_.state());
    const std::string deep =
        deepOverlaps(probe, b_, opt_.from.empty() ? kPlacedOverlapFraction : kSavedOverlapFraction);
    if (!deep.empty()) throw SceneError((opt_.from.empty() ? sc_.path : opt_.from) + ": " + deep);
  }

  // Runs `f` after the start; whatever ends the run (Ctrl-C, a guard, an error) becomes its
  // outcome. False once the run has ended.
  template <class F>
  bool guarded(F f) {
    if (ended_) return false;
    try {
      if (!started_) {
        started_ = true;
        begin();
        begun_ = true;
      }
      f();
    } catch (const Interrupted&) {
      ended_ = true;
      r_.outcome = Outcome::Interrupted;
      r_.message = "interrupted (Ctrl-C or SIGTERM) at t = " + fmt("%.6g", sim_.state().time) +
                   " s in stage " + r_.stage + ", step " + std::to_string(sim_.state().step) +
                   (checkpointed_at_stop_ ? "; a checkpoint is in " + checkpointDir(opt_.out_dir) +
                                                ": `facet run` the scene with --out " +
                                                opt_.out_dir + " --resume to continue it"
                                          : "");
    } catch (const BlowUpError& e) {
      ended_ = true;
      r_.outcome = Outcome::BlowUp;
      r_.message = std::string(e.what()) + " (stage " + r_.stage + ")";
    } catch (const std::exception& e) {
      ended_ = true;
      r_.outcome = Outcome::Error;
      r_.message = std::string(e.what()) + " (stage " + r_.stage +
                   ", t = " + fmt("%.6g", sim_.state().time) + " s)";
    }
    return !ended_;
  }

  struct Scheduled {
    RunObserver* observer;
    double next;    // simulated time of its next call (s)
    bool external;  // its wall time counts as rendering
  };

  // The stage's own step (fill and settle may take fewer steps per contact: they prepare a
  // packing), or the scene's.
  double stageTimeStep(StageKind stage) const {
    const double n = stage == StageKind::Fill     ? sc_.fill.steps_per_contact
                     : stage == StageKind::Settle ? sc_.settle.steps_per_contact
                                                  : 0;
    return n > 0 ? b_.model.autoTimeStep(n) : r_.dt;
  }
  double dt() const { return b_.model.options.dt; }

  void runStage(StageKind stage) {
    switch (stage) {
      case StageKind::Fill:
        fill();
        break;
      case StageKind::Settle:
        settleStage();
        break;
      case StageKind::Open:
        open();
        break;
      case StageKind::Discharge:
        discharge();
        break;
      case StageKind::Run:
        plainRun();
        break;
    }
  }

  void say(const std::string& s) {
    log_ += s + "\n";
    if (opt_.log) *opt_.log << s << std::endl;
  }

  void report() {
    say("result: " + std::string(outcomeName(r_.outcome)) + ": " + r_.message);
    if (r_.steps == 0 && r_.outcome == Outcome::Complete)
      say("warning: the run took no time step: nothing was simulated");
    say("  " + std::to_string(r_.steps) + " steps, " + fmt("%.4g", r_.sim_time) +
        " s simulated in " + fmt("%.1f", r_.wall_time) + " s wall" +
        (r_.render_wall > 0 ? " (" + fmt("%.1f", r_.render_wall) + " s of it rendering)" : ""));
    if (r_.open_time >= 0)
      say("  discharged " + std::to_string(r_.discharged) + " of " + std::to_string(r_.particles) +
          " particles (" + fmt("%.1f", 100 * r_.fraction) + " % of the mass)" +
          (r_.blocked ? ", blocked " + fmt("%.3g", r_.blocked_at) + " s after opening" : "") +
          (r_.outcome == Outcome::Stopped
               ? ", flow ended " + fmt("%.3g", r_.blocked_at) + " s after opening"
               : "") +
          "; flow rate " + fmt("%.4g", r_.flow_rate_mass) + " kg/s, " +
          fmt("%.4g", r_.flow_rate_count) + " particles/s");
    if (r_.first_through >= 0)
      say("  past the orifice (the experiment's clock): the first " +
          fmt("%.4g", r_.first_through) + " s after opening, flow rate " +
          fmt("%.4g", r_.flow_rate_passed) + " kg/s" +
          (r_.steady_after >= 0
               ? ", steady (within 10 % over 0.1 s) by " + fmt("%.3g", r_.steady_after) + " s"
               : ", never steady within 10 % over 0.1 s"));
    if (!measure_.active()) return;
    const MeasureResult& mr = r_.measured;
    if (mr.done)
      say("measured: " + mr.quantity + " = " + fmt("%.4g", mr.value) +
          (mr.expected >= 0 ? " (the input it should recover: " + fmt("%.4g", mr.expected) + ", " +
                                  fmt("%+.1f", 100 * (mr.value / mr.expected - 1)) + " %)"
                            : "") +
          "\n  " + mr.detail);
    else
      say("measured: nothing (" +
          (mr.detail.empty() ? "the event did not happen in the run" : mr.detail) + ")");
  }

  // Particles with positions start there; the rest wait for the fill stage.
  size_t prepare() {
    if (b_.gate >= 0 && sc_.open.slide) slideGate(1e300);  // shut until the open stage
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
    return 0;
  }

  size_t resume() {
    SnapshotInfo in;
    const State s = readSnapshot(opt_.from, b_.model, in);
    if (in.scene != sc_.name)
      say("note: the snapshot is of scene '" + in.scene + "', this is '" + sc_.name + "'");
    sim_.restore(s);
    // A sliding gate opened before the snapshot goes on from where the opening put it.
    if (b_.gate >= 0 && sc_.open.slide) slideGate(in.open_time >= 0 ? in.open_time : 1e300);
    if (b_.vibrator >= 0 && in.open_time >= 0) startVibrator(in.open_time);
    info_ = in;
    r_.open_time = in.open_time;
    r_.discharged = in.discharged;
    r_.discharged_mass = in.discharged_mass;
    size_t first = 0;
    if (in.stage_done.empty()) {
      for (int i : b_.particles)
        if (!sim_.active(i)) pending_.push_back(i);
    } else {
      StageKind done;
      const auto it = stageFromName(in.stage_done, done)
                          ? std::find(sc_.stages.begin(), sc_.stages.end(), done)
                          : sc_.stages.end();
      if (it == sc_.stages.end())
        throw SceneError(opt_.from + ": its last stage '" + in.stage_done +
                         "' is not among this scene's stages");
      first = static_cast<size_t>(it - sc_.stages.begin()) + 1;
    }
    say("starting from " + opt_.from + " at t = " + fmt("%.6g", s.time) + " s, after stage '" +
        (in.stage_done.empty() ? "(none)" : in.stage_done) + "'");
    return first;
  }

  // After every step: the observers that are due (the measurement first), Ctrl-C.
  void afterStep() {
    ++r_.steps;
    const State& st = sim_.state();
    for (Scheduled& s : observers_) {
      if (st.time < s.next - 0.5 * dt()) continue;
      const auto w0 = Clock::now();
      s.observer->observe(sim_.model(), st);
      if (s.external) r_.render_wall += since(w0);
      s.next = st.time + s.observer->interval();
    }
    const bool stop = opt_.stop && opt_.stop->load();
    if (checkpoints_ && in_stage_ &&
        (stop || (sc_.output.checkpoint_interval > 0 &&
                  since(last_checkpoint_) >= sc_.output.checkpoint_interval))) {
      checkpoint();
      checkpointed_at_stop_ = stop;
    }
    if (stop) throw Interrupted{};
  }

  // The state and the runner's progress, written between two steps of a stage: the stage's
  // loop goes on from the top after the step, so everything it needs is in members.
  void checkpoint() {
    last_checkpoint_ = Clock::now();
    RunProgress p;
    p.fingerprint = fingerprint_;
    if (!build_) build_ = buildFingerprint();
    p.build = build_;
    p.sequence = ++sequence_;
    p.pieces = pieces_;
    p.wall_time = wall_before_ + since(start_);
    p.cpu_time = cpu_before_ + processCpuTime() - cpu_at_start_;
    p.stage_index = next_;
    p.stage_t0 = stage_t0_;
    p.stage_steps0 = stage_steps0_;
    p.stage_wall = stage_wall_before_ + since(stage_w0_);
    p.stage_done = info_.stage_done;
    std::ostringstream rng;
    rng << rng_;
    p.rng = rng.str();
    p.pending = pending_;
    p.fill_done = fill_done_;
    for (const Scheduled& s : observers_) p.observer_next.push_back(s.next);
    snapshots_.save(p);
    p.log = log_;
    p.result = r_;
    p.counting = counter_ != nullptr;
    if (counter_) p.counter = counter_->books();
    try {
      writeCheckpoint(opt_.out_dir, b_.model, sim_.state(), snapshotInfo(), p);
    } catch (const std::exception& e) {  // the run goes on; the last checkpoint stays
      say("warning: no checkpoint written at t = " + fmt("%.6g", sim_.state().time) +
          " s: " + e.what());
    }
  }

  // Continues the run whose checkpoint is in the output folder: the state, the stage it was
  // in and how far, and what had been counted. Returns the stage's index.
  size_t resumeCheckpoint() {
    if (!checkpoints_)
      throw SceneError(sc_.path + ": this run cannot be resumed: " +
                       (measure_.active() ? std::string("it measures a calibration ([measure])")
                                          : std::string("its checkpoints are off")));
    RunProgress p;
    SnapshotInfo in;
    const State s = readCheckpoint(opt_.out_dir, b_.model, p, in);
    const std::string file = checkpointDir(opt_.out_dir) + "/progress.json";
    if (p.fingerprint != fingerprint_)
      throw SceneError(file +
                       ": written by a run of another scene: the scene file, its --set "
                       "overrides (other than threads, [output] and [render]) or the seed "
                       "differ; run " +
                       sc_.path + " with the same ones, or without --resume");
    if (p.stage_index >= sc_.stages.size() ||
        stageName(sc_.stages[p.stage_index]) != p.result.stage)
      throw SceneError(file + ": stage " + std::to_string(p.stage_index) + " ('" + p.result.stage +
                       "') is not this scene's");
    if (p.observer_next.size() != observers_.size())
      throw SceneError(file + ": written with " + std::to_string(p.observer_next.size()) +
                       " observers, this run has " + std::to_string(observers_.size()) +
                       " (snapshots and measurements on or off)");
    sim_.restore(s);
    log_ = p.log;
    r_ = p.result;
    info_.stage_done = p.stage_done;
    std::istringstream(p.rng) >> rng_;
    pending_ = p.pending;
    fill_done_ = p.fill_done;
    stage_t0_ = p.stage_t0;
    stage_steps0_ = p.stage_steps0;
    stage_wall_before_ = p.stage_wall;
    wall_before_ = p.wall_time;
    cpu_before_ = p.cpu_time;
    pieces_ = p.pieces + 1;
    sequence_ = p.sequence;
    for (size_t k = 0; k < observers_.size(); ++k) observers_[k].next = p.observer_next[k];
    snapshots_.restore(p);
    if (b_.gate >= 0 && sc_.open.slide) slideGate(r_.open_time >= 0 ? r_.open_time : 1e300);
    if (b_.vibrator >= 0 && r_.open_time >= 0) startVibrator(r_.open_time);
    if (p.counting) {
      counter_ = std::make_unique<DischargeCounter>(sc_, b_, r_.open_time, s.time);
      counter_->restore(p.counter);
    }
    progress_.resumeAt(s.time);
    mid_stage_ = true;
    build_ = buildFingerprint();
    say("resuming from " + file + " at t = " + fmt("%.6g", s.time) + " s in stage " + r_.stage +
        " (piece " + std::to_string(pieces_) + " of the run; " + fmt("%.1f", wall_before_) +
        " s wall and " + fmt("%.1f", cpu_before_) + " s CPU before)" +
        (p.build != build_ ? "; note: written by another build of facet, so the run is the "
                             "same only if the physics did not change between them"
                           : ""));
    return p.stage_index;
  }

  void step() {
    sim_.step();
    if (sim_.state().time >= gate_clear_at_) {  // a sliding gate, out of the way
      sim_.deactivate(b_.gate);
      gate_clear_at_ = 1e300;
    }
    afterStep();
  }

  void fill() {
    const Region reg = fillRegion(sc_, b_);
    const size_t total = pending_.size();
    size_t& done = fill_done_;  // a member: a checkpoint keeps it
    progress_.stage(r_.stage, stage_t0_, total / sc_.fill.rate, [&] {
      return std::to_string(done) + " of " + std::to_string(total) + " particles in";
    });
    while (done < total) {
      const double elapsed = sim_.state().time - stage_t0_;
      const size_t due = std::min(total, static_cast<size_t>(sc_.fill.rate * elapsed) + 1);
      while (done < due && tryInsert(sim_, sc_, b_, pending_[done], reg, rng_)) ++done;
      if (elapsed > sc_.fill.max_time)
        throw SceneError("particles cannot fit in the fill region: " + std::to_string(done) +
                         " of " + std::to_string(total) + " poured in " +
                         fmt("%.3g", sc_.fill.max_time) +
                         " s ([fill] max_time); enlarge the region or lower the rate");
      step();
    }
    pending_.clear();
    fill_done_ = 0;
    r_.fill_end = sim_.state().time;
    say("fill: " + std::to_string(total) + " particles poured by t = " + fmt("%.4g", r_.fill_end) +
        " s");
  }

  void settleStage() {
    SettleCriteria c;
    c.ke_per_particle = sc_.settle.ke_per_particle;
    c.min_time = sc_.settle.min_time;
    c.max_time = sc_.settle.max_time;
    c.started_at = stage_t0_;
    double ke = 0;  // the last measured energy per particle (J)
    progress_.stage(r_.stage, stage_t0_, c.max_time, [&] {
      return "kinetic energy " + fmt("%.3g", ke) + " J per particle (target " +
             fmt("%.3g", c.ke_per_particle) + ")";
    });
    const SettleResult s = settle(sim_, b_.particles, c, [&](double measured) {
      ke = measured;
      afterStep();
    });
    r_.settled = s.at_rest;
    r_.settle_end = sim_.state().time;
    r_.settle_ke = s.ke_per_particle;
    r_.packing_height = packingHeight();
    say(std::string("settle: ") + (r_.settled ? "at rest" : "NOT at rest (time limit)") +
        " at t = " + fmt("%.4g", r_.settle_end) + " s, kinetic energy " +
        fmt("%.3g", r_.settle_ke) + " J per particle; packing height " +
        fmt("%.4g", r_.packing_height) + " m");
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
    progress_.stage(r_.stage, stage_t0_, sc_.open.delay, [] { return "waiting to open"; });
    while (sim_.state().time - stage_t0_ < sc_.open.delay - 0.5 * dt()) {
      step();
    }
    r_.open_time = sim_.state().time;
    r_.x_at_open = sim_.state().x;
    r_.active_at_open = sim_.state().active;
    // The packing as the gate opens (after settle, or from a snapshot of it).
    if (sc_.hopper.enabled) r_.packing = measurePacking(sc_, b_, sim_);
    if (b_.gate >= 0 && sc_.open.slide) {
      const double clear = slideGate(r_.open_time);
      say("open: the gate slides out along " +
          std::string(sc_.open.direction.x() > 0 ? "+x" : "+y") + " at " +
          fmt("%.3g", sc_.open.speed) + " m/s from t = " + fmt("%.6g", r_.open_time) +
          " s, clear of the orifice after " + fmt("%.3g", clear - r_.open_time) + " s");
    } else {
      if (b_.gate >= 0) sim_.deactivate(b_.gate);
      say("open: the gate is removed at t = " + fmt("%.6g", r_.open_time) + " s");
    }
    if (b_.vibrator >= 0) {
      startVibrator(r_.open_time);
      const Vibrator& v = sc_.hopper.vibrator;
      say("open: the vibrator on the " + std::string(v.side > 0 ? "+x" : "-x") + " wall (middle " +
          fmt("%.4g", v.height) + " m above the orifice, " + fmt("%.4g", v.length) +
          " m long) moves in and out by up to " + fmt("%.3g", 2 * v.amplitude) + " m at " +
          fmt("%.4g", v.frequency) + " Hz");
    }
  }

  // The hopper's vibrator moves from t0 (the gate's opening) on.
  void startVibrator(double t0) { b_.model.bodies[b_.vibrator].motion.t_start = t0; }

  // A sliding gate moves its whole length (or depth) from t0 and is removed once clear;
  // t0 = 1e300 keeps it still. Returns when it is clear (s).
  double slideGate(double t0) {
    Body& g = b_.model.bodies[b_.gate];
    const Shape& gs = b_.model.shapes[g.shape];
    const Vec3 d = sc_.open.direction;
    const double travel = extentAlong(gs, g.q0, d) + extentAlong(gs, g.q0, -d);  // (m)
    g.motion.t_start = t0;
    g.motion.t_end = t0 >= 1e300 ? t0 : t0 + travel / sc_.open.speed;
    gate_clear_at_ = g.motion.t_end;
    return g.motion.t_end;
  }

  void discharge() {
    if (r_.open_time < 0)
      throw SceneError("stage \"discharge\" needs the gate opened first (\"open\")");
    // A member (a checkpoint keeps its books); made here unless a checkpoint restored it.
    if (!counter_)
      counter_ = std::make_unique<DischargeCounter>(sc_, b_, r_.open_time, sim_.state().time,
                                                    r_.discharged, r_.discharged_mass);
    DischargeCounter& count = *counter_;
    const auto active = [&](int i) { return sim_.active(i); };
    const auto remove = [&](int i) { sim_.deactivate(i); };
    progress_.stage(r_.stage, stage_t0_, sc_.discharge.max_time, [&] {
      return std::to_string(r_.discharged) + " of " + std::to_string(r_.particles) + " out (" +
             fmt("%.1f", 100 * r_.discharged_mass / b_.total_mass) + " % of the mass)";
    });
    while (true) {
      const DischargeCounter::Verdict v =
          count.update(sim_.state().time, sim_.state().x, active, remove, &sim_.state().v);
      r_.discharged = count.discharged();
      r_.discharged_mass = count.dischargedMass();
      if (sc_.hopper.enabled && !r_.flow_pattern.measured &&
          r_.discharged_mass >= 0.5 * b_.total_mass) {
        r_.flow_pattern = measureFlowPattern(sc_, b_, sim_);
        r_.flow_pattern.measured = true;
        r_.flow_pattern.time_since_open = sim_.state().time - r_.open_time;
        r_.flow_pattern.fraction = r_.discharged_mass / b_.total_mass;
      }
      if (v == DischargeCounter::Verdict::Empty) {
        r_.message = "the silo is empty";
        break;
      }
      if (v != DischargeCounter::Verdict::Flowing) {
        r_.blocked_at = count.lastOut() - r_.open_time;
        if (v == DischargeCounter::Verdict::Blocked) {
          r_.outcome = Outcome::Blocked;
          r_.blocked = true;
          r_.message = "blocked: no particle left for " + fmt("%.3g", sc_.discharge.blocked_after) +
                       " s with " + std::to_string(count.overOrifice()) +
                       " resting over the orifice; the last left " + fmt("%.4g", r_.blocked_at) +
                       " s after opening";
        } else {
          r_.outcome = Outcome::Stopped;
          r_.message = "the flow ended " + fmt("%.4g", r_.blocked_at) + " s after opening; " +
                       std::to_string(count.remaining()) +
                       " particles rest beside the orifice (dead zones), " +
                       (count.overOrifice() > 0 ? std::to_string(count.overOrifice()) +
                                                      " perched over its edge without bridging it"
                                                : std::string("none over it"));
        }
        break;
      }
      if (sim_.state().time - r_.open_time >= sc_.discharge.max_time) {
        r_.outcome = Outcome::TimeLimit;
        r_.message = "[discharge] max_time " + fmt("%.3g", sc_.discharge.max_time) + " s reached";
        break;
      }
      step();
    }
    count.finish(sim_.state().time, sim_.state().x, active, &sim_.state().v);
    r_.curve = count.curve();
    r_.first_through = count.firstThrough();
    r_.crossed_at = count.crossingTimes();
    r_.crossed_v = count.crossingVelocities();
    counter_.reset();
  }

  // Runs for [run] duration, or until the scene's measurement has its answer.
  void plainRun() {
    progress_.stage(r_.stage, stage_t0_, sc_.run.duration, [] { return "running"; });
    while (sim_.state().time - stage_t0_ < sc_.run.duration - 0.5 * dt()) {
      step();
      if (measure_.answered()) break;
    }
  }

  void writeOutputs() {
    if (opt_.out_dir.empty()) return;
    const std::string& d = opt_.out_dir;
    try {
      if (!r_.curve.empty()) writeFileAtomic(d + "/discharge.csv", dischargeCsv(r_.curve));
      writeFileAtomic(d + "/bodies.csv", bodiesCsv(b_, r_));
      writeSnapshot(d + "/final.facet", b_.model, sim_.state(), snapshotInfo());
      if (sc_.output.vtk) writeParaView(d + "/final", b_, sim_);
      writeFileAtomic(d + "/summary.json", summaryJson(sc_, r_));
      say("outputs in " + d + "/: summary.json, log.txt, final.facet" +
          std::string(sc_.output.vtk ? ", final.vtp, final_contacts.vtp" : "") +
          std::string(sc_.output.vtk && snapshots_.count() ? ", particles.pvd, contacts.pvd" : "") +
          (r_.curve.empty() ? "" : ", discharge.csv") + ", bodies.csv" +
          (r_.settle_end >= 0 ? ", settled.facet" : "") +
          (snapshots_.count() ? ", snapshots/" : ""));
      writeFileAtomic(d + "/log.txt", log_);
    } catch (const std::exception& e) {
      r_.output_error = std::string("error writing the outputs: ") + e.what();
      say(r_.output_error);
    }
  }

  const Scene& sc_;
  BuiltScene& b_;
  const RunOptions& opt_;
  Simulator sim_;
  RunResult r_;
  std::mt19937_64 rng_;
  std::string log_;
  Clock::time_point start_;
  double stage_t0_ = 0;           // the running stage's start (simulated s)
  long stage_steps0_ = 0;         // r_.steps then
  double stage_wall_before_ = 0;  // its wall time in earlier pieces of the run (s)
  Clock::time_point stage_w0_;    // its start in this piece
  size_t next_ = 0;               // the next stage's index in sc_.stages
  bool started_ = false, ended_ = false, finished_ = false;
  bool begun_ = false;      // the start (placing, a snapshot or a checkpoint) succeeded
  bool in_stage_ = false;   // a stage's loop is running (checkpoints are written only then)
  bool mid_stage_ = false;  // the next stage is resumed, not begun
  // Checkpoints: on (an output folder, no frames, no measurement), the scene's fingerprint
  // and the executable's, written so far, and what earlier pieces of the run cost.
  bool checkpoints_ = false, checkpointed_at_stop_ = false;
  uint64_t fingerprint_ = 0, build_ = 0;
  int sequence_ = 0, pieces_ = 1;
  double wall_before_ = 0, cpu_before_ = 0, cpu_at_start_ = 0;  // (s)
  Clock::time_point last_checkpoint_ = Clock::now();
  size_t fill_done_ = 0;                       // of pending_, poured in
  std::unique_ptr<DischargeCounter> counter_;  // while the discharge runs
  double gate_clear_at_ = 1e300;               // when a sliding gate is clear and goes (s)
  std::vector<int> pending_;
  SnapshotInfo info_;
  Measurement measure_;
  SnapshotWriter snapshots_;
  ProgressLines progress_;
  std::vector<Scheduled> observers_;
};

RunResult runScene(const Scene& scene, BuiltScene& built, const RunOptions& options) {
  Run run(scene, built, options);
  while (run.runNextStage()) {
  }
  return run.finish();
}

Run::Run(const Scene& scene, BuiltScene& built, const RunOptions& options) {
  if (!options.out_dir.empty()) std::filesystem::create_directories(options.out_dir);
  runner_ = std::make_unique<Runner>(scene, built, options);
}
Run::~Run() = default;
std::vector<StageKind> Run::stagesLeft() const {
  return runner_->stagesLeft();
}
bool Run::runNextStage() {
  return runner_->runNextStage();
}
bool Run::advance(long steps) {
  return runner_->advance(steps);
}
bool Run::ended() const {
  return runner_->ended();
}
RunResult Run::finish() {
  return runner_->finish();
}
const RunResult& Run::result() const {
  return runner_->result();
}
const Simulator& Run::simulator() const {
  return runner_->simulator();
}
void Run::writeSnapshot(const std::string& path) const {
  facet::writeSnapshot(path, runner_->simulator().model(), runner_->simulator().state(),
                       runner_->snapshotInfo());
}

}  // namespace facet
