#include "run/settle.h"

#include "core/simulator.h"

namespace facet {

double kineticEnergyPerParticle(const Simulator& sim, const std::vector<int>& particles) {
  int n = 0;
  for (int i : particles) n += sim.active(i);
  return n > 0 ? sim.kineticEnergy() / n : 0;
}

SettleResult settle(Simulator& sim, const std::vector<int>& particles, const SettleCriteria& c,
                    const std::function<void(double)>& after_step) {
  SettleResult r;
  const double t0 = c.started_at >= 0 ? c.started_at : sim.state().time;
  r.ke_per_particle = kineticEnergyPerParticle(sim, particles);
  while (true) {
    const double elapsed = sim.state().time - t0;
    if (sim.state().step % c.check_every == 0) {
      r.ke_per_particle = kineticEnergyPerParticle(sim, particles);
      if (r.ke_per_particle < c.ke_per_particle && elapsed >= c.min_time) {
        r.at_rest = true;
        return r;
      }
    }
    if (elapsed >= c.max_time) {
      r.ke_per_particle = kineticEnergyPerParticle(sim, particles);
      return r;
    }
    sim.step();
    if (after_step) after_step(r.ke_per_particle);
  }
}

}  // namespace facet
