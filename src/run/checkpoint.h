// A run's checkpoint: its state (a snapshot) and how far the runner has got through the
// stages (which stage, since when, what the fill and the discharge counter have done, when
// each observer is next due), so that `facet run --resume` continues a run that a session's
// end, a batch scheduler or Ctrl-C stopped, bit for bit as if it had not stopped. Written
// into OUT/checkpoint/ every [output] checkpoint_interval of wall time and when the run is
// interrupted; removed when the run ends any other way.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "io/snapshot.h"
#include "run/discharge_counter.h"
#include "run/result.h"

namespace facet {

struct RunProgress {
  uint64_t fingerprint = 0;  // of the scene as run (runFingerprint)
  uint64_t build = 0;        // of the executable that wrote it (buildFingerprint)
  int sequence = 0;          // checkpoints written by the run so far, all pieces
  int pieces = 1;            // processes the run has taken so far, the writing one counted
  double wall_time = 0;      // of the whole run so far, every piece (s)
  double cpu_time = 0;       // CPU time of the whole run so far, every piece and thread (s)
  size_t stage_index = 0;    // the stage running (an index into Scene::stages)
  double stage_t0 = 0;       // when it began (simulated s)
  long stage_steps0 = 0;     // RunResult::steps as it began
  double stage_wall = 0;     // its wall time so far, every piece (s)
  std::string stage_done;    // the last stage completed ("" = none)
  std::string rng;           // the fill's generator as the standard library writes it
  std::vector<int> pending;  // the particles the fill pours, in order
  size_t fill_done = 0;      // of them, poured in
  std::vector<double> observer_next;  // per observer: its next call (simulated s)
  int snapshots_written = 0;
  std::vector<std::pair<double, std::string>> pvd_particles, pvd_contacts;  // (s), file
  std::string log;                                                          // the log so far
  RunResult result;       // so far: the stages done, the fill's, settle's and opening's results
  bool counting = false;  // the discharge has begun: `counter` holds its books
  DischargeCounter::Books counter;
};

// The scene as run: its file's bytes, the overrides that change what is simulated (threads,
// [output] and [render] do not), the seed, the particles, the bodies, the time step and the
// stages. A checkpoint is refused by a run whose fingerprint differs.
uint64_t runFingerprint(const Scene& scene, const Model& model);
// The running executable's bytes (0 if unreadable): a resumed run notes a different build.
uint64_t buildFingerprint();
// CPU time of this process so far, every thread (s).
double processCpuTime();

std::string checkpointDir(const std::string& out_dir);  // OUT/checkpoint
bool hasCheckpoint(const std::string& out_dir);
// The state as a snapshot (state_N.facet, N = progress.sequence), then progress.json, which
// names it and carries its state hash; then older snapshots go. Each file is written through
// a rename, so a kill at any moment leaves the last complete checkpoint readable.
void writeCheckpoint(const std::string& out_dir, const Model& model, const State& state,
                     const SnapshotInfo& info, const RunProgress& progress);
// Reads OUT/checkpoint for `model`. Throws std::runtime_error naming the file and what is
// wrong (missing, malformed, a snapshot that does not match its hash).
State readCheckpoint(const std::string& out_dir, const Model& model, RunProgress& progress,
                     SnapshotInfo& info);
void removeCheckpoint(const std::string& out_dir);

}  // namespace facet
