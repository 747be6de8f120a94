// A run's summary as JSON (units in the key names; null for what did not happen), its
// discharge curve and its particles as CSV.
#pragma once
#include <string>

#include "run/result.h"

namespace facet {

std::string summaryJson(const Scene& scene, const RunResult& result);
// time_since_open_s, particles_discharged, mass_discharged_kg, fraction_discharged
std::string dischargeCsv(const std::vector<CurvePoint>& curve);
// One row per particle: body index, set, mass_kg, volume_m3, equivalent_diameter_m (of the
// sphere of the same volume); x, y, z_at_open_m (its position as the gate opened, if
// active then); crossed_orifice_s (time from opening to its crossing of the orifice plane)
// and vx, vy, vz_crossing_m_s (its velocity then); empty where it did not happen in this run.
struct BuiltScene;
std::string bodiesCsv(const BuiltScene& built, const RunResult& result);

}  // namespace facet
