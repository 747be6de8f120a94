// What a scene will do, said before it runs (facet check, and the head of every run's log),
// and the checks that refuse particles that cannot fit.
#pragma once
#include <string>

#include "scene/scene.h"

namespace facet {

// The one-screen summary: particles, masses, hopper, time steps, stages, warnings.
std::string describeScene(const Scene& scene, const BuiltScene& built);

// Refuses particles that cannot fit: between the plates of a slice hopper in any orientation,
// in the fill region, or (by volume) in the silo. Throws SceneError.
void checkFit(const Scene& scene, const BuiltScene& built);

}  // namespace facet
