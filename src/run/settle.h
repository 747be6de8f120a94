// Settling: stepping until the particles are at rest. One loop for the run's settle stage
// and the benchmarks' heaps.
#pragma once
#include <functional>
#include <vector>

namespace facet {

class Simulator;

struct SettleCriteria {
  double ke_per_particle = 1e-6;  // at rest below this mean kinetic energy (J)
  double min_time = 0;            // not before this much simulated time (s)
  double max_time = 3;            // give up after this much (s)
  int check_every = 200;          // steps between energy checks
  double started_at = -1;         // when the settle began (s); -1: now (a resumed one says)
};

struct SettleResult {
  bool at_rest = false;
  double ke_per_particle = 0;  // at the end (J)
};

// Kinetic energy per active particle of `particles` (J).
double kineticEnergyPerParticle(const Simulator& sim, const std::vector<int>& particles);

// Steps `sim` until the criteria say it is at rest or out of time. `after_step` (if given)
// is called after each step with the last measured energy per particle (J).
SettleResult settle(Simulator& sim, const std::vector<int>& particles, const SettleCriteria& c,
                    const std::function<void(double ke)>& after_step = {});

}  // namespace facet
