#include "run/checkpoint.h"

#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "core/fnv.h"
#include "io/files.h"
#include "scene/scene.h"

namespace facet {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFormat = "facet checkpoint 1";

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string hex(uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}
uint64_t unhex(const std::string& s) {
  return std::stoull(s, nullptr, 16);
}

// Doubles to 17 digits (the library's shortest round-trip form); NaN and infinities, which
// JSON has not, as strings.
json num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}
double num(const json& j) {
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    if (s == "nan") return std::nan("");
    if (s == "inf") return HUGE_VAL;
    if (s == "-inf") return -HUGE_VAL;
    throw std::runtime_error("'" + s + "' where a number was expected");
  }
  return j.get<double>();
}
json nums(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(num(x));
  return a;
}
std::vector<double> nums(const json& j) {
  std::vector<double> v;
  for (const json& x : j) v.push_back(num(x));
  return v;
}
json vecs(const std::vector<Vec3>& v) {
  json a = json::array();
  for (const Vec3& x : v) a.push_back({num(x.x()), num(x.y()), num(x.z())});
  return a;
}
std::vector<Vec3> vecs(const json& j) {
  std::vector<Vec3> v;
  for (const json& x : j) v.emplace_back(num(x.at(0)), num(x.at(1)), num(x.at(2)));
  return v;
}
json timed(const std::vector<std::pair<double, std::string>>& v) {
  json a = json::array();
  for (const auto& [t, s] : v) a.push_back({num(t), s});
  return a;
}
std::vector<std::pair<double, std::string>> timed(const json& j) {
  std::vector<std::pair<double, std::string>> v;
  for (const json& x : j) v.emplace_back(num(x.at(0)), x.at(1).get<std::string>());
  return v;
}

json profileJson(const Profile& p) {
  json j;
  j["seconds"] = nums({p.seconds.begin(), p.seconds.end()});
  j["steps"] = p.steps;
  return j;
}
Profile profileOf(const json& j) {
  Profile p;
  const std::vector<double> s = nums(j.at("seconds"));
  for (size_t k = 0; k < s.size() && k < p.seconds.size(); ++k) p.seconds[k] = s[k];
  p.steps = j.at("steps").get<long>();
  return p;
}

json curveJson(const std::vector<CurvePoint>& c) {
  json a = json::array();
  for (const CurvePoint& p : c)
    a.push_back({num(p.t), p.particles, num(p.mass), num(p.fraction), p.passed, num(p.passed_mass),
                 num(p.passed_fraction), num(p.resting_mass), num(p.wall_layer_resting_mass)});
  return a;
}
std::vector<CurvePoint> curveOf(const json& j) {
  std::vector<CurvePoint> c;
  for (const json& x : j) {
    CurvePoint p;
    p.t = num(x.at(0));
    p.particles = x.at(1).get<int>();
    p.mass = num(x.at(2));
    p.fraction = num(x.at(3));
    p.passed = x.at(4).get<int>();
    p.passed_mass = num(x.at(5));
    p.passed_fraction = num(x.at(6));
    p.resting_mass = num(x.at(7));
    p.wall_layer_resting_mass = num(x.at(8));
    c.push_back(p);
  }
  return c;
}

// What a run has found by the time of a checkpoint: before the discharge ends, only these
// fields of RunResult are set (the curve and crossing times are the counter's books).
json resultJson(const RunResult& r) {
  json j;
  j["stage"] = r.stage;
  j["render_wall"] = num(r.render_wall);
  j["steps"] = r.steps;
  j["dt"] = num(r.dt);
  j["fill_end"] = num(r.fill_end);
  j["settle_end"] = num(r.settle_end);
  j["open_time"] = num(r.open_time);
  j["settle_ke"] = num(r.settle_ke);
  j["settled"] = r.settled;
  j["packing_height"] = num(r.packing_height);
  json surface = json::array(), sets = json::array();
  for (const auto& [x, z] : r.packing.free_surface) surface.push_back({num(x), num(z)});
  for (const PackingStats::SetOrientation& o : r.packing.orientation)
    sets.push_back({o.set, o.particles, o.flat, o.facing_plates});
  j["packing"] = {{"free_surface", surface}, {"orientation", sets}};
  const FlowPattern& f = r.flow_pattern;
  j["flow_pattern"] = {f.measured,        num(f.time_since_open), num(f.fraction),
                       num(f.wall_speed), num(f.centre_speed),    f.wall_particles,
                       f.centre_particles};
  j["particles"] = r.particles;
  j["discharged"] = r.discharged;
  j["total_mass"] = num(r.total_mass);
  j["discharged_mass"] = num(r.discharged_mass);
  j["x_at_open"] = vecs(r.x_at_open);
  j["active_at_open"] = r.active_at_open;
  json stages = json::array();
  for (const StageStat& s : r.stages)
    stages.push_back({{"stage", stageName(s.stage)},
                      {"steps", s.steps},
                      {"sim_time", num(s.sim_time)},
                      {"wall_time", num(s.wall_time)},
                      {"dt", num(s.dt)},
                      {"profile", profileJson(s.profile)}});
  j["stages"] = stages;
  return j;
}

RunResult resultOf(const json& j) {
  RunResult r;
  r.stage = j.at("stage").get<std::string>();
  r.render_wall = num(j.at("render_wall"));
  r.steps = j.at("steps").get<long>();
  r.dt = num(j.at("dt"));
  r.fill_end = num(j.at("fill_end"));
  r.settle_end = num(j.at("settle_end"));
  r.open_time = num(j.at("open_time"));
  r.settle_ke = num(j.at("settle_ke"));
  r.settled = j.at("settled").get<bool>();
  r.packing_height = num(j.at("packing_height"));
  for (const json& p : j.at("packing").at("free_surface"))
    r.packing.free_surface.emplace_back(num(p.at(0)), num(p.at(1)));
  for (const json& o : j.at("packing").at("orientation"))
    r.packing.orientation.push_back(
        {o.at(0).get<std::string>(), o.at(1).get<int>(), o.at(2).get<int>(), o.at(3).get<int>()});
  const json& f = j.at("flow_pattern");
  r.flow_pattern.measured = f.at(0).get<bool>();
  r.flow_pattern.time_since_open = num(f.at(1));
  r.flow_pattern.fraction = num(f.at(2));
  r.flow_pattern.wall_speed = num(f.at(3));
  r.flow_pattern.centre_speed = num(f.at(4));
  r.flow_pattern.wall_particles = f.at(5).get<int>();
  r.flow_pattern.centre_particles = f.at(6).get<int>();
  r.particles = j.at("particles").get<int>();
  r.discharged = j.at("discharged").get<int>();
  r.total_mass = num(j.at("total_mass"));
  r.discharged_mass = num(j.at("discharged_mass"));
  r.x_at_open = vecs(j.at("x_at_open"));
  r.active_at_open = j.at("active_at_open").get<std::vector<uint8_t>>();
  for (const json& s : j.at("stages")) {
    StageStat st;
    if (!stageFromName(s.at("stage").get<std::string>(), st.stage))
      throw std::runtime_error("unknown stage '" + s.at("stage").get<std::string>() + "'");
    st.steps = s.at("steps").get<long>();
    st.sim_time = num(s.at("sim_time"));
    st.wall_time = num(s.at("wall_time"));
    st.dt = num(s.at("dt"));
    st.profile = profileOf(s.at("profile"));
    r.stages.push_back(st);
  }
  return r;
}

json booksJson(const DischargeCounter::Books& k) {
  json j;
  j["last_out"] = num(k.last_out);
  j["next_sample"] = num(k.next_sample);
  j["discharged"] = k.discharged;
  j["remaining"] = k.remaining;
  j["over"] = k.over;
  j["mass"] = num(k.mass);
  j["resting"] = {num(k.resting.total), num(k.resting.wall_layer)};
  j["curve"] = curveJson(k.curve);
  json passed = json::array();
  for (const DischargeCounter::Passage& p : k.passed)
    passed.push_back({num(p.t), num(p.mass), p.body});
  j["passed"] = passed;
  j["last_z"] = nums(k.last_z);
  j["crossed"] = nums(k.crossed);
  j["crossed_v"] = vecs(k.crossed_v);
  j["fall_z"] = nums(k.fall_z);
  j["last_t"] = num(k.last_t);
  j["passed_before"] = k.passed_before;
  j["passed_mass_before"] = num(k.passed_mass_before);
  return j;
}

DischargeCounter::Books booksOf(const json& j) {
  DischargeCounter::Books k;
  k.last_out = num(j.at("last_out"));
  k.next_sample = num(j.at("next_sample"));
  k.discharged = j.at("discharged").get<int>();
  k.remaining = j.at("remaining").get<int>();
  k.over = j.at("over").get<int>();
  k.mass = num(j.at("mass"));
  k.resting = {num(j.at("resting").at(0)), num(j.at("resting").at(1))};
  k.curve = curveOf(j.at("curve"));
  for (const json& p : j.at("passed"))
    k.passed.push_back({num(p.at(0)), num(p.at(1)), p.at(2).get<int>()});
  k.last_z = nums(j.at("last_z"));
  k.crossed = nums(j.at("crossed"));
  k.crossed_v = vecs(j.at("crossed_v"));
  k.fall_z = nums(j.at("fall_z"));
  k.last_t = num(j.at("last_t"));
  k.passed_before = j.at("passed_before").get<int>();
  k.passed_mass_before = num(j.at("passed_mass_before"));
  return k;
}

std::string snapshotName(int sequence) {
  char b[32];
  std::snprintf(b, sizeof b, "state_%04d.facet", sequence);
  return b;
}

}  // namespace

uint64_t runFingerprint(const Scene& sc, const Model& model) {
  Fnv f;
  f.text(readAll(sc.path));
  for (const std::string& o : sc.overrides) {
    const std::string key = o.substr(0, o.find('='));
    if (key == "scene.threads" || key == "scene.thread_tuning" || key.rfind("output.", 0) == 0 ||
        key.rfind("render.", 0) == 0)
      continue;
    f.text(o);
  }
  f.value(sc.seed);
  f.value(particleFingerprint(model));
  f.value(model.bodies.size());
  f.value(model.options.dt);
  for (StageKind s : sc.stages) f.value(static_cast<int>(s));
  return f.h;
}

uint64_t buildFingerprint() {
  const std::string exe = readAll("/proc/self/exe");
  if (exe.empty()) return 0;
  Fnv f;
  f.bytes(exe.data(), exe.size());
  return f.h;
}

double processCpuTime() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::string checkpointDir(const std::string& out_dir) {
  return out_dir + "/checkpoint";
}

bool hasCheckpoint(const std::string& out_dir) {
  std::error_code ec;
  return fs::exists(checkpointDir(out_dir) + "/progress.json", ec);
}

void writeCheckpoint(const std::string& out_dir, const Model& model, const State& state,
                     const SnapshotInfo& info, const RunProgress& p) {
  const std::string dir = checkpointDir(out_dir);
  fs::create_directories(dir);
  const std::string snap = snapshotName(p.sequence);
  writeSnapshot(dir + "/" + snap, model, state, info);
  json j;
  j["format"] = kFormat;
  j["snapshot"] = snap;
  j["state_hash"] = hex(stateHash(state));
  j["fingerprint"] = hex(p.fingerprint);
  j["build"] = hex(p.build);
  j["sequence"] = p.sequence;
  j["pieces"] = p.pieces;
  j["time_s"] = num(state.time);
  j["wall_time_s"] = num(p.wall_time);
  j["cpu_time_s"] = num(p.cpu_time);
  j["stage_index"] = p.stage_index;
  j["stage_t0"] = num(p.stage_t0);
  j["stage_steps0"] = p.stage_steps0;
  j["stage_wall_s"] = num(p.stage_wall);
  j["stage_done"] = p.stage_done;
  j["rng"] = p.rng;
  j["pending"] = p.pending;
  j["fill_done"] = p.fill_done;
  j["observer_next"] = nums(p.observer_next);
  j["snapshots_written"] = p.snapshots_written;
  j["pvd_particles"] = timed(p.pvd_particles);
  j["pvd_contacts"] = timed(p.pvd_contacts);
  j["log"] = p.log;
  j["result"] = resultJson(p.result);
  j["counter"] = p.counting ? booksJson(p.counter) : json(nullptr);
  // Bytes that are not UTF-8 (a path in the log, say) are replaced rather than refused.
  writeFileAtomic(dir + "/progress.json",
                  j.dump(1, ' ', false, json::error_handler_t::replace) + "\n");
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".facet" && e.path().filename() != snap) fs::remove(e.path(), ec);
}

State readCheckpoint(const std::string& out_dir, const Model& model, RunProgress& p,
                     SnapshotInfo& info) {
  const std::string dir = checkpointDir(out_dir);
  const std::string path = dir + "/progress.json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": no checkpoint to resume (the file is missing)");
  json j;
  std::string snap;
  try {
    j = json::parse(in);
    if (j.at("format").get<std::string>() != kFormat)
      throw std::runtime_error("format '" + j.at("format").get<std::string>() + "', expected '" +
                               kFormat + "'");
    snap = j.at("snapshot").get<std::string>();
    p.fingerprint = unhex(j.at("fingerprint").get<std::string>());
    p.build = unhex(j.at("build").get<std::string>());
    p.sequence = j.at("sequence").get<int>();
    p.pieces = j.at("pieces").get<int>();
    p.wall_time = num(j.at("wall_time_s"));
    p.cpu_time = num(j.at("cpu_time_s"));
    p.stage_index = j.at("stage_index").get<size_t>();
    p.stage_t0 = num(j.at("stage_t0"));
    p.stage_steps0 = j.at("stage_steps0").get<long>();
    p.stage_wall = num(j.at("stage_wall_s"));
    p.stage_done = j.at("stage_done").get<std::string>();
    p.rng = j.at("rng").get<std::string>();
    p.pending = j.at("pending").get<std::vector<int>>();
    p.fill_done = j.at("fill_done").get<size_t>();
    p.observer_next = nums(j.at("observer_next"));
    p.snapshots_written = j.at("snapshots_written").get<int>();
    p.pvd_particles = timed(j.at("pvd_particles"));
    p.pvd_contacts = timed(j.at("pvd_contacts"));
    p.log = j.at("log").get<std::string>();
    p.result = resultOf(j.at("result"));
    p.counting = !j.at("counter").is_null();
    if (p.counting) p.counter = booksOf(j.at("counter"));
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": not a readable checkpoint: " + e.what());
  }
  const State s = readSnapshot(dir + "/" + snap, model, info);
  if (hex(stateHash(s)) != j.at("state_hash").get<std::string>())
    throw std::runtime_error(dir + "/" + snap + ": its state is not the one " + path +
                             " was written with (hash " + hex(stateHash(s)) + ", expected " +
                             j.at("state_hash").get<std::string>() + ")");
  return s;
}

void removeCheckpoint(const std::string& out_dir) {
  std::error_code ec;
  fs::remove_all(checkpointDir(out_dir), ec);
}

}  // namespace facet
