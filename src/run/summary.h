// A run's summary as JSON (units in the key names; null for what did not happen) and its
// discharge curve as CSV.
#pragma once
#include <string>

#include "run/result.h"

namespace facet {

std::string summaryJson(const Scene& scene, const RunResult& result);
// time_since_open_s, particles_discharged, mass_discharged_kg, fraction_discharged
std::string dischargeCsv(const std::vector<CurvePoint>& curve);

}  // namespace facet
