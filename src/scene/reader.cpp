#include "scene/reader.h"

#include <filesystem>
#include <iomanip>

namespace facet::scene_detail {

namespace fs = std::filesystem;

std::string show(const toml::node& n) {
  std::ostringstream o;
  if (const auto d = n.value_exact<double>()) {
    o << std::setprecision(10) << *d;
  } else if (const auto t = n.value_exact<std::string>()) {
    o << '"' << *t << '"';
  } else {
    n.visit([&](auto&& v) { o << v; });
  }
  std::string s = o.str();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

std::string where(const std::string& file, const toml::source_region& src) {
  // Values from --set were parsed apart from the file and carry no line of it.
  if ((src.path && *src.path == "--set") || src.begin.line == 0) return "--set";
  return file + ":" + std::to_string(src.begin.line);
}

const toml::table* subTable(const toml::table& root, const char* key, const std::string& file) {
  const toml::node* n = root.get(key);
  if (!n) return nullptr;
  if (!n->is_table())
    throw SceneError(where(file, n->source()) + ": '" + key + "' must be a table ([" + key + "])");
  return n->as_table();
}

std::vector<const toml::table*> tableArray(const toml::table& root, const char* key,
                                           const std::string& file) {
  std::vector<const toml::table*> out;
  const toml::node* n = root.get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a || !a->is_array_of_tables())
    throw SceneError(where(file, n->source()) + ": '" + key + "' must be an array of tables ([[" +
                     key + "]])");
  for (const toml::node& e : *a) out.push_back(e.as_table());
  return out;
}

Motion readMotion(Reader r) {
  Motion m;
  r.known({"type", "velocity", "axis", "pivot", "rate", "direction", "amplitude", "frequency",
           "phase", "start", "end"});
  const std::string type = r.text("type", "none", {"none", "linear", "rotation", "sine"});
  if (type == "linear") {
    m.type = Motion::Linear;
    m.velocity = r.vec3("velocity", Vec3::Zero(), "m/s");
  } else if (type == "rotation") {
    m.type = Motion::Rotation;
    m.axis = r.vec3("axis", Vec3::UnitY(), "(unit vector)").normalized();
    m.pivot = r.vec3("pivot", Vec3::Zero(), "m");
    m.rate = r.required("rate", "rad/s");
  } else if (type == "sine") {
    m.type = Motion::Sine;
    m.axis = r.vec3("direction", Vec3::UnitZ(), "(unit vector)").normalized();
    m.amplitude = r.required("amplitude", "m", Reader::NonNegative);
    m.frequency = r.required("frequency", "Hz", Reader::Positive);
    m.phase = r.number("phase", 0, "deg") * kPi / 180;
  }
  m.t_start = r.number("start", 0, "s", Reader::NonNegative);
  m.t_end = r.number("end", 1e300, "s", Reader::NonNegative);
  r.done();
  return m;
}

std::string resolve(const std::string& dir, const std::string& file) {
  if (file.empty() || fs::path(file).is_absolute()) return file;
  return (fs::path(dir) / file).lexically_normal().string();
}

}  // namespace facet::scene_detail
