// Observers of a run: called after steps at their own interval of simulated time, with the
// model and the state (read-only). The renderer, snapshots and the tests' probes are
// observers; a probe can end the run through RunOptions::stop.
#pragma once
#include <atomic>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "core/model.h"
#include "core/profile.h"
#include "core/state.h"
#include "scene/scene.h"

namespace facet {

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  // Simulated time between calls (s); 0: after every step. The first call follows the
  // first step; the next when the time has advanced by the interval (within half a step).
  virtual double interval() const { return 0; }
  virtual void observe(const Model& model, const State& state) = 0;
};

// An observer made of a function, for tests and one-off probes.
class Probe : public RunObserver {
 public:
  using Fn = std::function<void(const Model&, const State&)>;
  Probe(double interval, Fn fn) : interval_(interval), fn_(std::move(fn)) {}
  double interval() const override { return interval_; }
  void observe(const Model& m, const State& s) override { fn_(m, s); }

 private:
  double interval_;
  Fn fn_;
};

struct RunOptions {
  std::string out_dir;  // empty: write nothing
  std::string from;     // a snapshot to start from (its completed stages are skipped)
  bool resume = false;  // continue the run whose checkpoint is in out_dir (checkpoint.h)
  // Write checkpoints into out_dir (never for a [measure] scene). The command line turns them
  // off when it draws frames: the movie would hold only the part after a checkpoint.
  bool checkpoints = true;
  std::ostream* log = nullptr;              // progress lines (also kept for out_dir/log.txt)
  double progress_every = 2.0;              // wall-clock seconds between progress lines
  const std::atomic<bool>* stop = nullptr;  // set by Ctrl-C: stop cleanly, write what exists
  std::vector<RunObserver*> observers;      // not owned; their wall time is render_wall
  bool profile = false;                     // time the step's stages (RunResult::stages[k].profile)
  // Called with the state at the end of each stage that completes (a benchmark keeps the
  // settled packing).
  std::function<void(StageKind, const State&)> stage_done;
};

}  // namespace facet
