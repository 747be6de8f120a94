// `facet run SCENE` and `facet check SCENE`.
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "io/output_folder.h"
#include "run/runner.h"

#ifdef FACET_HAVE_RENDER
#include "core/simulator.h"
#include "recorder.h"
#endif

namespace facet::cli {
namespace {

// Ctrl-C (SIGINT) and SIGTERM (what timeout and batch schedulers send) end a run the same
// way: at the end of the step, with the summary, log and curve written.
std::atomic<bool> g_stop{false};
extern "C" void onStopSignal(int) {
  g_stop = true;
}

// The overrides of the command line: --set in order, then --threads (the scene key).
std::vector<std::string> overrides(const RunArgs& a) {
  std::vector<std::string> sets = a.sets;
  if (a.threads >= 0) sets.push_back("scene.threads=" + std::to_string(a.threads));
  return sets;
}

// The command line's scene, read with its overrides, built and checked to fit.
struct Checked {
  Scene scene;
  BuiltScene built;
};
std::unique_ptr<Checked> loadChecked(const RunArgs& a) {
  auto c = std::make_unique<Checked>();
  c->scene = loadScene(a.scene, overrides(a));
  buildScene(c->scene, c->built);
  checkFit(c->scene, c->built);
  return c;
}

}  // namespace

int check(const RunArgs& a) {
  const auto c = loadChecked(a);
  const Scene& sc = c->scene;
  const BuiltScene& b = c->built;
  std::cout << describeScene(sc, b) << "check: " << a.scene << " is valid\n";
  return 0;
}

int run(const RunArgs& a) {
  const auto c = loadChecked(a);
  const Scene& sc = c->scene;
  BuiltScene& b = c->built;
  RunOptions o;
  o.out_dir = a.out.empty() ? "out/" + sc.name : a.out;
  o.from = a.from;
  o.resume = a.resume;
  o.checkpoints = sc.render.fps <= 0;
  if (a.resume && sc.render.fps > 0)
    throw SceneError(sc.path +
                     ": a run that draws frames ([render] fps > 0) writes no checkpoints and "
                     "cannot be resumed (the movie would hold only the part after one); run "
                     "it again with --replace, with --set render.fps=0 to be able to resume "
                     "it, and draw its snapshots afterwards (facet render --snapshots)");
  o.log = a.quiet ? nullptr : &std::cerr;
  o.stop = &g_stop;
  const OutputFolder folder(o.out_dir, a.replace, a.from, a.resume);
  if (!folder.replaced().empty() && !a.quiet)
    std::cerr << "replaced the earlier run's outputs in " << o.out_dir << ": " << folder.replaced()
              << "\n";
#ifdef FACET_HAVE_RENDER
  // [render] fps > 0: frames while it runs, into a movie (and PNG frames if asked).
  std::unique_ptr<render::FrameRecorder> rec;
  std::unique_ptr<Probe> frames;
  if (sc.render.fps > 0) {
    rec = std::make_unique<render::FrameRecorder>(sc, b, o.out_dir, o.log);
    frames = std::make_unique<Probe>(1.0 / sc.render.fps,
                                     [&](const Model&, const State& st) { rec->frame(st); });
    o.observers.push_back(frames.get());
  }
#else
  if (sc.render.fps > 0)
    std::cerr << "note: this facet was built without the renderer (FACET_RENDER=OFF); no frames\n";
#endif
  std::signal(SIGINT, onStopSignal);
  std::signal(SIGTERM, onStopSignal);
  const RunResult r = runScene(sc, b, o);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
#ifdef FACET_HAVE_RENDER
  if (rec) {
    const std::string what = rec->finish();
    if (o.log)
      *o.log << "render: " << what << " (" << sc.render.fps
             << " frames per simulated second, played at " << sc.render.movie_fps << " frames/s)"
             << std::endl;
  }
#endif
  // --quiet silences the log, never a failure.
  const bool failed = r.outcome == Outcome::BlowUp || r.outcome == Outcome::Error;
  if (a.quiet && (failed || !r.output_error.empty()))
    std::cerr << "facet run: " << outcomeName(r.outcome) << ": " << r.message
              << (r.output_error.empty() ? "" : "; " + r.output_error) << "\n";
  if (r.outcome == Outcome::Interrupted) return 130;
  if (failed || !r.output_error.empty()) return 1;
  return 0;
}

}  // namespace facet::cli
