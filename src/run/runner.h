// Running a scene: its stages in order (fill, settle, open, discharge, run), the observers
// (rendering, snapshots, probes), progress lines and the output files. The command line is a
// thin layer over runScene.
#pragma once
#include "run/describe.h"
#include "run/observer.h"
#include "run/result.h"

namespace facet {

// Runs the stages. Returns normally for every outcome (result.outcome says which); output
// files are written through temporary names, so each is complete or absent.
RunResult runScene(const Scene& scene, BuiltScene& built, const RunOptions& options);

}  // namespace facet
