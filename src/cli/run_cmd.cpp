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

struct Args {
  std::string scene, out, from;
  std::vector<std::string> sets;
  bool quiet = false, replace = false;
};

Args parse(int argc, char** argv, bool run) {
  Args a;
  for (int i = 0; i < argc; ++i) {
    const std::string s = argv[i];
    auto value = [&](const char* what) {
      if (i + 1 >= argc) throw std::runtime_error(s + " needs " + what);
      return std::string(argv[++i]);
    };
    if (s == "--set")
      a.sets.push_back(value("key.path=value"));
    else if (run && s == "--out")
      a.out = value("a directory");
    else if (run && s == "--from")
      a.from = value("a snapshot file (.facet)");
    else if (run && s == "--quiet")
      a.quiet = true;
    else if (run && s == "--replace")
      a.replace = true;
    else if (s == "--threads") {
      const std::string n = value("a thread count (0: every core)");
      char* end = nullptr;
      const long k = std::strtol(n.c_str(), &end, 10);
      if (n.empty() || *end != '\0' || k < 0 || k > 1024)
        throw std::runtime_error("--threads " + n +
                                 ": expected a thread count from 1 to 1024, or 0 for every core");
      a.sets.push_back("scene.threads=" + std::to_string(k));  // the scene key, overridden
    } else if (!s.empty() && s[0] == '-')
      throw std::runtime_error(
          "unknown option '" + s + "' (expected --set KEY=VALUE, --threads N" +
          std::string(run ? ", --out DIR, --from SNAPSHOT, --replace, --quiet" : "") + ")");
    else if (a.scene.empty())
      a.scene = s;
    else
      throw std::runtime_error("one scene file at a time ('" + a.scene + "' and '" + s + "')");
  }
  if (a.scene.empty())
    throw std::runtime_error(std::string("usage: facet ") + (run ? "run" : "check") +
                             " SCENE.toml [--set key=value ...] [--threads N]" +
                             (run ? " [--out DIR] [--from SNAPSHOT] [--replace] [--quiet]" : ""));
  return a;
}

// The command line's scene, read with its overrides, built and checked to fit.
struct Checked {
  Scene scene;
  BuiltScene built;
};
std::unique_ptr<Checked> loadChecked(const Args& a) {
  auto c = std::make_unique<Checked>();
  c->scene = loadScene(a.scene, a.sets);
  buildScene(c->scene, c->built);
  checkFit(c->scene, c->built);
  return c;
}

}  // namespace

int check(int argc, char** argv) {
  const Args a = parse(argc, argv, false);
  const auto c = loadChecked(a);
  const Scene& sc = c->scene;
  const BuiltScene& b = c->built;
  std::cout << describeScene(sc, b) << "check: " << a.scene << " is valid\n";
  return 0;
}

int run(int argc, char** argv) {
  const Args a = parse(argc, argv, true);
  const auto c = loadChecked(a);
  const Scene& sc = c->scene;
  BuiltScene& b = c->built;
  RunOptions o;
  o.out_dir = a.out.empty() ? "out/" + sc.name : a.out;
  o.from = a.from;
  o.log = a.quiet ? nullptr : &std::cerr;
  o.stop = &g_stop;
  const OutputFolder folder(o.out_dir, a.replace, a.from);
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
