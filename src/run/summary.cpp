#include "run/summary.h"

#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "scene/scene.h"

namespace facet {

std::string summaryJson(const Scene& sc, const RunResult& r) {
  using nlohmann::ordered_json;
  // Negative times and heights mean "did not happen": null.
  auto num = [](double v) -> ordered_json {
    if (std::isfinite(v) && v >= 0) return v;
    return nullptr;
  };
  ordered_json j;
  j["scene"] = sc.name;
  j["file"] = sc.path;
  j["status"] = outcomeName(r.outcome);
  j["message"] = r.message;
  j["stopped_in_stage"] = r.stage;
  j["blocked"] = r.blocked;
  j["settled"] = r.settled;
  j["overrides"] = sc.overrides;
  j["seed"] = sc.seed;
  j["particles"] = r.particles;
  j["particles_discharged"] = r.discharged;
  j["mass_discharged_kg"] = num(r.discharged_mass);
  j["fraction_discharged"] = num(r.fraction);
  j["flow_rate_kg_per_s"] = num(r.flow_rate_mass);
  j["flow_rate_particles_per_s"] = num(r.flow_rate_count);
  j["last_out_after_opening_s"] = num(r.blocked_at);
  // The orifice clock: counted when the centre last crossed the orifice plane going down.
  j["flow_rate_past_orifice_kg_per_s"] = num(r.flow_rate_passed);
  j["first_through_orifice_after_opening_s"] = num(r.first_through);
  j["steady_rate_after_opening_s"] = num(r.steady_after);
  j["packing_height_m"] = num(r.packing_height);
  if (!r.packing.free_surface.empty()) {
    ordered_json pk, surface = ordered_json::array(), sets = ordered_json::array();
    for (const auto& [x, z] : r.packing.free_surface) surface.push_back({x, z});
    pk["free_surface_x_z_m"] = surface;
    for (const PackingStats::SetOrientation& o : r.packing.orientation) {
      ordered_json e;
      e["set"] = o.set;
      e["particles"] = o.particles;
      e["flat_on_a_face"] = o.flat;
      e["a_face_to_the_plates"] = o.facing_plates;
      sets.push_back(e);
    }
    pk["orientation"] = sets;
    pk["flat_within_deg"] = PackingStats::kFlatDeg;
    j["packing"] = pk;
  }
  if (r.flow_pattern.measured) {
    ordered_json fp;
    fp["time_since_open_s"] = num(r.flow_pattern.time_since_open);
    fp["fraction_discharged"] = num(r.flow_pattern.fraction);
    fp["wall_band_speed_m_per_s"] = num(r.flow_pattern.wall_speed);
    fp["centre_band_speed_m_per_s"] = num(r.flow_pattern.centre_speed);
    fp["wall_band_particles"] = r.flow_pattern.wall_particles;
    fp["centre_band_particles"] = r.flow_pattern.centre_particles;
    // Null when a band is empty (a hopper with no particles left near its walls or centre).
    fp["wall_to_centre_speed"] =
        r.flow_pattern.wall_particles > 0 && r.flow_pattern.centre_particles > 0
            ? num(r.flow_pattern.ratio())
            : ordered_json(nullptr);
    j["flow_pattern_at_half"] = fp;
  }
  // The pile-up on the bottom walls when the discharge stage ended (packing.h, RestingMass).
  if (!r.curve.empty() && std::isfinite(r.curve.back().resting_mass)) {
    ordered_json rm;
    const CurvePoint& e = r.curve.back();
    rm["time_since_open_s"] = num(e.t);
    rm["mass_kg"] = num(e.resting_mass);
    rm["wall_layer_mass_kg"] = num(e.wall_layer_resting_mass);
    const double total = r.total_mass;
    rm["fraction_of_all"] = total > 0 ? num(e.resting_mass / total) : ordered_json(nullptr);
    rm["wall_layer_fraction_of_all"] =
        total > 0 ? num(e.wall_layer_resting_mass / total) : ordered_json(nullptr);
    j["resting_at_end"] = rm;
  }
  j["settle_kinetic_energy_per_particle_J"] = num(r.settle_ke);
  j["fill_end_s"] = num(r.fill_end);
  j["settle_end_s"] = num(r.settle_end);
  j["open_time_s"] = num(r.open_time);
  j["dt_s"] = num(r.dt);
  j["steps"] = r.steps;
  j["simulated_time_s"] = num(r.sim_time);
  j["render_wall_time_s"] = num(r.render_wall);
  j["wall_time_s"] = num(r.wall_time);
  j["pieces"] = r.pieces;  // 1 + the times it was resumed from a checkpoint
  ordered_json stages = ordered_json::array();
  for (const StageStat& st : r.stages) {
    ordered_json e;
    e["stage"] = stageName(st.stage);
    e["steps"] = st.steps;
    e["dt_s"] = num(st.dt);
    e["simulated_time_s"] = num(st.sim_time);
    e["wall_time_s"] = num(st.wall_time);
    stages.push_back(e);
  }
  j["stages"] = stages;
  if (!r.measured.quantity.empty()) {
    ordered_json m;
    m["quantity"] = r.measured.quantity;
    m["value"] = r.measured.done ? ordered_json(r.measured.value) : ordered_json(nullptr);
    m["expected"] = num(r.measured.expected);
    if (r.measured.corrected >= 0) m["corrected"] = r.measured.corrected;
    m["how"] = r.measured.detail;
    j["measured"] = m;
  }
  return j.dump(2) + "\n";
}

std::string dischargeCsv(const std::vector<CurvePoint>& curve) {
  std::ostringstream c;
  c << "time_since_open_s,particles_discharged,mass_discharged_kg,fraction_discharged,"
       "particles_past_orifice,mass_past_orifice_kg,fraction_past_orifice,resting_mass_kg,"
       "wall_layer_resting_mass_kg\n";
  c << std::setprecision(9);
  for (const CurvePoint& p : curve)
    c << p.t << "," << p.particles << "," << p.mass << "," << p.fraction << "," << p.passed << ","
      << p.passed_mass << "," << p.passed_fraction << "," << p.resting_mass << ","
      << p.wall_layer_resting_mass << "\n";
  return c.str();
}

std::string bodiesCsv(const BuiltScene& b, const RunResult& r) {
  std::ostringstream c;
  c << "body,set,mass_kg,volume_m3,equivalent_diameter_m,x_at_open_m,y_at_open_m,z_at_open_m,"
       "crossed_orifice_s,vx_crossing_m_s,vy_crossing_m_s,vz_crossing_m_s\n";
  c << std::setprecision(9);
  const size_t n = b.model.bodies.size();
  for (int i : b.particles) {
    const Body& body = b.model.bodies[i];
    const Shape& s = b.model.shapes[body.shape];
    c << i << "," << s.name << "," << body.mass << "," << s.volume << ","
      << std::cbrt(6 * s.volume / kPi);
    const bool was_in =
        r.x_at_open.size() == n && r.active_at_open.size() == n && r.active_at_open[i];
    for (int k = 0; k < 3; ++k) {
      c << ",";
      if (was_in) c << r.x_at_open[i][k];
    }
    const bool out = r.crossed_at.size() == n && r.crossed_at[i] >= 0;
    c << ",";
    if (out) c << r.crossed_at[i];
    for (int k = 0; k < 3; ++k) {
      c << ",";
      if (out && r.crossed_v.size() == n && std::isfinite(r.crossed_v[i][k]))
        c << r.crossed_v[i][k];
    }
    c << "\n";
  }
  return c.str();
}

}  // namespace facet
