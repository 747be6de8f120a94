// What a scene will do, said before it runs (facet check, and the head of every run's log),
// and the checks that refuse particles that cannot fit.
#pragma once
#include <string>

#include "scene/scene.h"

namespace facet {

// The one-screen summary: particles, masses, hopper, time steps, stages, warnings.
std::string describeScene(const Scene& scene, const BuiltScene& built);

// What facet check checks, and facet run before it starts. Refuses (SceneError) particles
// that cannot fit (between the plates of a slice hopper in any orientation, in the fill
// region), particles or a fill region outside the container (the hopper's inside, the
// particle side of every plane wall), particles placed overlapping each other or a wall,
// and stages shorter than one time step. Adds warnings (built.warnings) for particles of
// an absurd size (a file in millimetres read as metres) and output of an absurd volume.
void checkFit(const Scene& scene, BuiltScene& built);

// Overlaps deeper than `fraction` of the smaller particle's size in `sim`'s state: "" when
// there are none, else what and where (the bodies, the depths). Such a start releases the
// overlap's spring energy at once, which the energy guard would blame on the time step.
// Placed particles should not overlap at all (kPlacedOverlapFraction); a saved state holds
// the overlaps of a loaded packing (a d4 wedged against a plate under 322 dice: 1 % of its
// size), so a snapshot is held to kSavedOverlapFraction. Detects contacts in `sim` (use a
// simulator made for the check).
constexpr double kPlacedOverlapFraction = 0.01, kSavedOverlapFraction = 0.05;
std::string deepOverlaps(class Simulator& sim, const BuiltScene& built, double fraction);

}  // namespace facet
