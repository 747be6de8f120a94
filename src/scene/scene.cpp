#include "scene/scene.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "shapes/mesh_io.h"

namespace facet {
namespace {

namespace fs = std::filesystem;
using Vec2 = Eigen::Vector2d;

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

// One table of the scene file: typed, range-checked getters that remember which keys were
// read, so that done() can refuse the rest (a typo must not be ignored).
class Reader {
 public:
  Reader(const toml::table& t, std::string section, const std::string& file)
      : t_(t), section_(std::move(section)), file_(file) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    const toml::node* n = t_.get(key);
    std::ostringstream s;
    if (n)
      s << where(file_, n->source()) << ": [" << section_ << "] " << key << " = " << show(*n)
        << ": " << what;
    else
      s << where(file_, t_.source()) << ": [" << section_ << "] " << key << ": " << what;
    throw SceneError(s.str());
  }

  bool has(const std::string& key) const { return t_.get(key) != nullptr; }
  const toml::node* get(const std::string& key) {
    seen_.insert(key);
    return t_.get(key);
  }

  enum Range { Any, Positive, NonNegative, UnitInterval, Fraction };  // Fraction: (0, 1]
  double number(const std::string& key, double def, const char* unit, Range r = Any) {
    const toml::node* n = get(key);
    if (!n) return def;
    const auto v = n->value<double>();
    if (!v || n->is_boolean()) fail(key, std::string("expected a number in ") + unit);
    check(key, *v, unit, r);
    return *v;
  }
  double required(const std::string& key, const char* unit, Range r = Any) {
    if (!has(key)) fail(key, std::string("missing; expected a number in ") + unit);
    return number(key, 0, unit, r);
  }
  void check(const std::string& key, double v, const char* unit, Range r) const {
    const std::string u = std::string(" ") + unit;
    if (!std::isfinite(v)) fail(key, "expected a finite number");
    if (r == Positive && !(v > 0)) fail(key, "expected a value > 0" + u);
    if (r == NonNegative && !(v >= 0)) fail(key, "expected a value >= 0" + u);
    if (r == UnitInterval && !(v >= 0 && v <= 1)) fail(key, "expected a value in [0, 1]" + u);
    if (r == Fraction && !(v > 0 && v <= 1)) fail(key, "expected a value in (0, 1]" + u);
  }
  long integer(const std::string& key, long def, long min) {
    const toml::node* n = get(key);
    if (!n) return def;
    const auto v = n->value_exact<int64_t>();
    if (!v) fail(key, "expected a whole number");
    if (*v < min) fail(key, "expected a whole number >= " + std::to_string(min));
    return static_cast<long>(*v);
  }
  std::string text(const std::string& key, const std::string& def,
                   const std::vector<std::string>& allowed = {}) {
    const toml::node* n = get(key);
    if (!n) return def;
    const auto v = n->value_exact<std::string>();
    if (!v) fail(key, "expected a string" + oneOf(allowed));
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), *v) == allowed.end())
      fail(key, "expected" + oneOf(allowed));
    return *v;
  }
  bool flag(const std::string& key, bool def) {
    const toml::node* n = get(key);
    if (!n) return def;
    const auto v = n->value_exact<bool>();
    if (!v) fail(key, "expected true or false");
    return *v;
  }
  Vec3 vec3(const std::string& key, const Vec3& def, const char* unit) {
    const toml::node* n = get(key);
    if (!n) return def;
    return toVec3(key, *n, unit);
  }
  Vec3 toVec3(const std::string& key, const toml::node& n, const char* unit) const {
    const toml::array* a = n.as_array();
    Vec3 out;
    if (!a || a->size() != 3) fail(key, std::string("expected [x, y, z] in ") + unit);
    for (int k = 0; k < 3; ++k) {
      const auto v = (*a)[k].value<double>();
      if (!v || !std::isfinite(*v)) fail(key, std::string("expected [x, y, z] in ") + unit);
      out[k] = *v;
    }
    return out;
  }
  // Declares the keys valid in this table and refuses any other at once (a typo must not be
  // reported as a missing key, nor ignored), suggesting the closest known key.
  Reader& known(std::initializer_list<const char*> keys) {
    for (const char* k : keys) known_.push_back(k);
    for (auto&& [k, v] : t_) {
      const std::string key(k.str());
      if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
      std::ostringstream s;
      s << where(file_, v.source()) << ": [" << section_ << "] unknown key '" << key << "'";
      const std::string near = closest(key);
      if (!near.empty()) s << " (did you mean '" << near << "'?)";
      s << "; known here:";
      for (const std::string& kk : known_) s << " " << kk;
      throw SceneError(s.str());
    }
    return *this;
  }
  // Every key present must have been declared or read.
  void done() const {
    for (auto&& [k, v] : t_) {
      const std::string key(k.str());
      if (seen_.count(key) || std::find(known_.begin(), known_.end(), key) != known_.end())
        continue;
      throw SceneError(where(file_, v.source()) + ": [" + section_ + "] unknown key '" + key + "'");
    }
  }
  const toml::table& table() const { return t_; }
  const std::string& section() const { return section_; }

 private:
  // The known key within edit distance 2 of `key`, if any.
  std::string closest(const std::string& key) const {
    std::string best;
    size_t bestD = 3;
    for (const std::string& k : known_) {
      std::vector<size_t> row(k.size() + 1);
      for (size_t j = 0; j <= k.size(); ++j) row[j] = j;
      for (size_t i = 1; i <= key.size(); ++i) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= k.size(); ++j) {
          const size_t up = row[j];
          row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (key[i - 1] != k[j - 1])});
          diag = up;
        }
      }
      if (row[k.size()] < bestD) bestD = row[k.size()], best = k;
    }
    return best;
  }
  static std::string oneOf(const std::vector<std::string>& allowed) {
    if (allowed.empty()) return "";
    std::string s = " one of";
    for (const std::string& a : allowed) s += " \"" + a + "\"";
    return s;
  }
  const toml::table& t_;
  std::string section_, file_;
  std::set<std::string> seen_;
  std::vector<std::string> known_;
};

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

void applyOverride(toml::table& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError("--set '" + assignment + "': expected key.path=value");
  const std::string path = assignment.substr(0, eq), value = assignment.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value, std::string_view("--set"));
  } catch (const toml::parse_error&) {
    parsed = toml::parse("v = \"" + value + "\"", std::string_view("--set"));
  }
  std::vector<std::string> seg;
  std::stringstream ss(path);
  for (std::string s; std::getline(ss, s, '.');) seg.push_back(s);
  toml::table* cur = &root;
  for (size_t i = 0; i + 1 < seg.size(); ++i) {
    toml::node* n = cur->get(seg[i]);
    if (!n) {
      cur->insert(seg[i], toml::table{});
      n = cur->get(seg[i]);
    }
    if (n->is_table()) {
      cur = n->as_table();
    } else if (n->is_array_of_tables() && i + 2 < seg.size()) {
      toml::array& a = *n->as_array();
      const std::string& pick = seg[++i];
      toml::table* found = nullptr;
      for (toml::node& e : a) {
        const auto name = (*e.as_table())["name"].value<std::string>();
        if (name && *name == pick) found = e.as_table();
      }
      if (!found && !pick.empty() && std::all_of(pick.begin(), pick.end(), ::isdigit) &&
          std::stoul(pick) < a.size())
        found = a[std::stoul(pick)].as_table();
      if (!found)
        throw SceneError("--set " + path + ": no entry named or numbered '" + pick + "' in [[" +
                         seg[i - 1] + "]]");
      cur = found;
    } else {
      throw SceneError("--set " + path + ": '" + seg[i] + "' is not a table");
    }
  }
  cur->insert_or_assign(seg.back(), *parsed.get("v"));
}

Motion readMotion(Reader r) {
  Motion m;
  r.known({"type", "velocity", "axis", "pivot", "rate", "direction", "amplitude", "frequency",
           "start", "end"});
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

}  // namespace

const char* stageName(StageKind s) {
  switch (s) {
    case StageKind::Fill:
      return "fill";
    case StageKind::Settle:
      return "settle";
    case StageKind::Open:
      return "open";
    case StageKind::Discharge:
      return "discharge";
    case StageKind::Run:
      return "run";
  }
  return "?";
}

bool stageFromName(const std::string& name, StageKind& out) {
  for (StageKind s :
       {StageKind::Fill, StageKind::Settle, StageKind::Open, StageKind::Discharge, StageKind::Run})
    if (name == stageName(s)) {
      out = s;
      return true;
    }
  return false;
}

bool Scene::runs(StageKind s) const {
  return std::find(stages.begin(), stages.end(), s) != stages.end();
}

double HopperSpec::wedgeHeight() const {
  if (half_angle_deg >= 90) return 0;
  return 0.5 * (width - orifice) / std::tan(half_angle_deg * kPi / 180);
}

Scene loadScene(const std::string& path, const std::vector<std::string>& overrides) {
  Scene sc;
  sc.path = path;
  sc.dir = fs::path(path).parent_path().string();
  std::error_code ec;
  if (!fs::exists(path, ec)) throw SceneError(path + ": no such scene file");
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw SceneError(path + ":" + std::to_string(e.source().begin.line) +
                     ": TOML syntax: " + std::string(e.description()));
  }
  for (const std::string& o : overrides) applyOverride(root, o);
  sc.overrides = overrides;
  const std::string& f = path;

  // Top level: only these tables.
  const std::set<std::string> top = {"scene",     "method", "material", "pair",    "particles",
                                     "hopper",    "wall",   "fill",     "settle",  "open",
                                     "discharge", "run",    "output",   "measure", "render"};
  for (auto&& [k, v] : root)
    if (!top.count(std::string(k.str()))) {
      std::string known;
      for (const std::string& t : top) known += " " + t;
      throw SceneError(where(f, v.source()) + ": unknown table or key '" + std::string(k.str()) +
                       "' (known:" + known + ")");
    }

  if (const toml::table* t = subTable(root, "scene", f)) {
    Reader r(*t, "scene", f);
    r.known({"name", "seed", "dimension", "dt", "steps_per_contact", "gravity", "stages"});
    sc.name = r.text("name", fs::path(path).stem().string());
    sc.seed = static_cast<uint64_t>(r.integer("seed", 1, 0));
    const long dim = r.integer("dimension", 3, 2);
    if (dim != 2 && dim != 3) r.fail("dimension", "expected 2 or 3");
    sc.two_d = dim == 2;
    if (const toml::node* n = r.get("dt")) {
      if (n->value_exact<std::string>()) {
        if (*n->value_exact<std::string>() != "auto")
          r.fail("dt", "expected \"auto\" or a time step in s");
      } else {
        sc.dt_auto = false;
        sc.dt = r.number("dt", 0, "s", Reader::Positive);
        sc.dt_where = where(f, n->source()) + ": [scene] dt = " + show(*n);
      }
    }
    sc.steps_per_contact = r.number("steps_per_contact", 50, "steps", Reader::Positive);
    sc.options.gravity = r.vec3("gravity", Vec3(0, 0, -9.81), "m/s^2");
    if (const toml::node* n = r.get("stages")) {
      const toml::array* a = n->as_array();
      if (!a)
        r.fail("stages", "expected a list such as [\"fill\", \"settle\", \"open\", \"discharge\"]");
      for (const toml::node& e : *a) {
        const auto s = e.value_exact<std::string>();
        StageKind k;
        if (!s || !stageFromName(*s, k))
          r.fail("stages",
                 "each stage must be one of \"fill\" \"settle\" \"open\" \"discharge\" \"run\"");
        sc.stages.push_back(k);
      }
    }
    r.done();
  } else {
    sc.name = fs::path(path).stem().string();
  }
  sc.options.two_d = sc.two_d;

  if (const toml::table* t = subTable(root, "method", f)) {
    Reader r(*t, "method", f);
    r.known({"patch_law", "friction", "max_overlap_fraction", "broadphase_margin", "contact_points",
             "allow_unstable", "max_step_fraction"});
    sc.options.single_point = r.text("contact_points", "patch", {"patch", "deepest"}) == "deepest";
    sc.options.allow_unstable = r.flag("allow_unstable", false);
    sc.options.max_step_fraction =
        r.number("max_step_fraction", 0.5, "(of the particle or wall size)", Reader::Fraction);
    const std::string law = r.text("patch_law", "area", {"point", "area"});
    sc.options.patch_law = law == "point" ? PatchLaw::PerPoint : PatchLaw::Area;
    const std::string fr = r.text("friction", "pair", {"pair", "pair_deepest", "point"});
    sc.options.friction_mode = fr == "pair"           ? FrictionMode::PerPair
                               : fr == "pair_deepest" ? FrictionMode::PerPairDeepest
                                                      : FrictionMode::PerPoint;
    sc.options.max_overlap_fraction =
        r.number("max_overlap_fraction", 0.2, "(of the particle size)", Reader::Positive);
    sc.options.broadphase_margin = r.number("broadphase_margin", 5e-4, "m", Reader::Positive);
    r.done();
  } else {
    sc.options.patch_law = PatchLaw::Area;
  }

  std::set<std::string> materialNames;
  for (const toml::table* t : tableArray(root, "material", f)) {
    Reader r(*t, "material", f);
    r.known({"name", "density", "kn", "kt_over_kn", "youngs", "poisson", "restitution", "friction",
             "rolling", "cohesion_force", "cohesion_distance"});
    Material m;
    m.name = r.text("name", "");
    if (m.name.empty()) r.fail("name", "every material needs a name");
    if (!materialNames.insert(m.name).second)
      r.fail("name", "a material of this name exists already");
    m.density = r.required("density", "kg/m^3", Reader::Positive);
    m.kn = r.number("kn", 5e4, "N/m", Reader::Positive);
    m.kt_over_kn = r.number("kt_over_kn", 1.0, "(-)", Reader::NonNegative);
    m.youngs = r.number("youngs", 0, "Pa", Reader::NonNegative);
    m.poisson = r.number("poisson", 0.3, "(-)", Reader::NonNegative);
    if (!(m.poisson < 0.5)) r.fail("poisson", "expected a Poisson ratio in [0, 0.5)");
    m.restitution = r.required("restitution", "(-)", Reader::Fraction);
    m.friction = r.required("friction", "(-)", Reader::NonNegative);
    m.rolling = r.number("rolling", 0, "(-)", Reader::NonNegative);
    m.cohesion_force = r.number("cohesion_force", 0, "N", Reader::NonNegative);
    m.cohesion_distance = r.number("cohesion_distance", 0, "m", Reader::NonNegative);
    if ((m.cohesion_force > 0) != (m.cohesion_distance > 0))
      r.fail(m.cohesion_force > 0 ? "cohesion_force" : "cohesion_distance",
             "cohesion needs both cohesion_force (N) and cohesion_distance (m) > 0");
    r.done();
    sc.materials.push_back(m);
  }
  if (sc.materials.empty()) throw SceneError(f + ": the scene has no [[material]]");
  auto needMaterial = [&](Reader& r, const char* key) {
    const std::string name = r.text(key, "");
    if (name.empty()) r.fail(key, "missing; expected the name of a [[material]]");
    if (!materialNames.count(name)) r.fail(key, "no [[material]] has this name");
    return name;
  };

  for (const toml::table* t : tableArray(root, "pair", f)) {
    Reader r(*t, "pair", f);
    r.known({"materials", "restitution", "friction", "rolling"});
    PairOverride p;
    const toml::node* n = r.get("materials");
    const toml::array* a = n ? n->as_array() : nullptr;
    if (!a || a->size() != 2 || !(*a)[0].value<std::string>() || !(*a)[1].value<std::string>())
      r.fail("materials", "expected two material names, [\"a\", \"b\"]");
    p.a = *(*a)[0].value<std::string>();
    p.b = *(*a)[1].value<std::string>();
    for (const std::string& m : {p.a, p.b})
      if (!materialNames.count(m)) r.fail("materials", "no [[material]] named '" + m + "'");
    p.restitution = r.number("restitution", -1, "(-)");
    if (r.has("restitution")) r.check("restitution", p.restitution, "(-)", Reader::Fraction);
    p.friction = r.number("friction", -1, "(-)");
    if (r.has("friction")) r.check("friction", p.friction, "(-)", Reader::NonNegative);
    p.rolling = r.number("rolling", -1, "(-)");
    if (r.has("rolling")) r.check("rolling", p.rolling, "(-)", Reader::NonNegative);
    r.done();
    sc.pairs.push_back(p);
  }

  std::set<std::string> setNames;
  for (const toml::table* t : tableArray(root, "particles", f)) {
    Reader r(*t, "particles", f);
    r.known({"name", "shape", "count", "material", "diameter", "thickness", "volume", "edge",
             "size_scale", "unit_scale", "rounding", "positions", "velocity", "spin", "tilt",
             "rotation"});
    ParticleSet p;
    const std::string shape = r.text("shape", "");
    if (shape.empty()) r.fail("shape", "missing; expected \"sphere\", \"disc\" or a mesh file");
    p.name = r.text("name", shape);
    if (!setNames.insert(p.name).second) r.fail("name", "two particle sets have this name");
    p.material = needMaterial(r, "material");
    p.count = static_cast<int>(r.integer("count", 1, 1));
    int sizes = 0;
    for (const char* k : {"diameter", "volume", "edge", "size_scale"}) sizes += r.has(k);
    if (sizes > 1) r.fail("diameter", "give only one of diameter, volume, edge, size_scale");
    if (shape == "sphere" || shape == "disc") {
      p.kind = shape == "sphere" ? ParticleSet::Sphere : ParticleSet::Disc;
      p.diameter = r.required("diameter", "m", Reader::Positive);
      if (p.kind == ParticleSet::Disc) {
        p.thickness = r.required("thickness", "m", Reader::Positive);
        if (!sc.two_d) r.fail("shape", "a disc needs a 2D scene ([scene] dimension = 2)");
      }
      for (const char* k : {"volume", "edge", "size_scale", "unit_scale", "rounding"})
        if (r.has(k)) r.fail(k, "applies to mesh shapes only");
    } else {
      p.kind = ParticleSet::Mesh;
      p.source.file = resolve(sc.dir, shape);
      if (!fs::exists(p.source.file, ec))
        r.fail("shape", "no such file (" + p.source.file +
                            "); expected \"sphere\", \"disc\" or a mesh file");
      p.source.unit_scale = r.number("unit_scale", 1, "(file units to m)", Reader::Positive);
      p.source.rounding = r.number("rounding", -1, "m");
      if (r.has("rounding")) r.check("rounding", p.source.rounding, "m", Reader::NonNegative);
      if (r.has("diameter"))
        p.source.size = {SizeBy::EquivalentDiameter,
                         r.number("diameter", 0, "m", Reader::Positive)};
      if (r.has("volume"))
        p.source.size = {SizeBy::Volume, r.number("volume", 0, "m^3", Reader::Positive)};
      if (r.has("edge"))
        p.source.size = {SizeBy::EdgeLength, r.number("edge", 0, "m", Reader::Positive)};
      if (r.has("size_scale"))
        p.source.size = {SizeBy::Scale, r.number("size_scale", 0, "(-)", Reader::Positive)};
      if (r.has("thickness")) r.fail("thickness", "applies to discs only");
    }
    if (const toml::node* n = r.get("positions")) {
      const toml::array* a = n->as_array();
      if (!a) r.fail("positions", "expected a list of [x, y, z] in m");
      for (const toml::node& e : *a) p.positions.push_back(r.toVec3("positions", e, "m"));
      if (static_cast<int>(p.positions.size()) != p.count)
        r.fail("positions",
               "expected one position per particle (count = " + std::to_string(p.count) + ")");
    }
    p.velocity = r.vec3("velocity", Vec3::Zero(), "m/s");
    p.spin = r.vec3("spin", Vec3::Zero(), "rad/s");
    p.tilt_deg = r.number("tilt", 0, "deg");
    if (const toml::node* n = r.get("rotation")) {
      const toml::array* a = n->as_array();
      if (!a || a->size() != 4) r.fail("rotation", "expected [ax, ay, az, angle_deg]");
      Vec3 ax;
      for (int k = 0; k < 3; ++k) ax[k] = (*a)[k].value<double>().value_or(0);
      p.rotation_deg = (*a)[3].value<double>().value_or(0);
      if (!(ax.norm() > 0))
        r.fail("rotation", "expected a non-zero axis in [ax, ay, az, angle_deg]");
      if (r.has("tilt")) r.fail("rotation", "give tilt or rotation, not both");
      p.rotation_axis = ax.normalized();
      p.tilt_deg = 0;
    }
    r.done();
    sc.particles.push_back(p);
  }

  if (const toml::table* t = subTable(root, "hopper", f)) {
    Reader r(*t, "hopper", f);
    r.known({"width", "height", "gap", "half_angle", "orifice", "wall_thickness", "material"});
    HopperSpec& h = sc.hopper;
    h.enabled = true;
    h.width = r.required("width", "m", Reader::Positive);
    h.height = r.required("height", "m", Reader::Positive);
    h.gap = r.number("gap", sc.two_d ? 0 : 0.025, "m", Reader::NonNegative);
    if (!sc.two_d && !(h.gap > 0)) r.fail("gap", "a 3D slice hopper needs a plate gap > 0 m");
    h.half_angle_deg = r.required("half_angle", "deg", Reader::Positive);
    if (h.half_angle_deg > 90)
      r.fail("half_angle", "expected 0 < half_angle <= 90 deg (90 = flat bottom)");
    h.orifice = r.required("orifice", "m", Reader::Positive);
    if (!(h.orifice < h.width))
      r.fail("orifice",
             "expected an orifice smaller than the hopper width " + std::to_string(h.width) + " m");
    h.wall_thickness = r.number("wall_thickness", 0.01, "m", Reader::Positive);
    h.material = needMaterial(r, "material");
    if (!(h.wedgeHeight() < h.height))
      r.fail("half_angle", "the wedge (" + std::to_string(h.wedgeHeight()) +
                               " m high) does not fit under the height " +
                               std::to_string(h.height) + " m");
    r.done();
  }

  for (const toml::table* t : tableArray(root, "wall", f)) {
    Reader r(*t, "wall", f);
    r.known({"name", "type", "point", "normal", "center", "half_extents", "axis", "angle", "file",
             "unit_scale", "position", "material", "motion"});
    WallSpec w;
    const std::string type = r.text("type", "", {"plane", "box", "mesh"});
    if (type.empty()) r.fail("type", "missing; expected \"plane\", \"box\" or \"mesh\"");
    w.name = r.text("name", type);
    w.material = needMaterial(r, "material");
    w.axis = r.vec3("axis", Vec3::UnitY(), "(unit vector)");
    if (!(w.axis.norm() > 0)) r.fail("axis", "expected a non-zero axis");
    w.axis.normalize();
    w.angle_deg = r.number("angle", 0, "deg");
    if (type == "plane") {
      w.type = WallSpec::Plane;
      w.point = r.vec3("point", Vec3::Zero(), "m");
      w.normal = r.vec3("normal", Vec3::UnitZ(), "(unit vector towards the particles)");
      if (!(w.normal.norm() > 0)) r.fail("normal", "expected a non-zero normal");
      w.normal.normalize();
    } else if (type == "box") {
      w.type = WallSpec::Box;
      w.point = r.vec3("center", Vec3::Zero(), "m");
      w.half_extents = r.vec3("half_extents", Vec3::Zero(), "m");
      if (!(w.half_extents.minCoeff() > 0))
        r.fail("half_extents", "expected three half extents > 0 m");
    } else {
      w.type = WallSpec::Mesh;
      w.file = resolve(sc.dir, r.text("file", ""));
      if (w.file.empty()) r.fail("file", "missing; expected a mesh file");
      if (!fs::exists(w.file, ec)) r.fail("file", "no such file (" + w.file + ")");
      w.unit_scale = r.number("unit_scale", 1, "(file units to m)", Reader::Positive);
      w.point = r.vec3("position", Vec3::Zero(), "m");
    }
    if (const toml::node* n = r.get("motion")) {
      if (!n->is_table()) r.fail("motion", "expected a table { type = ... }");
      w.motion = readMotion(Reader(*n->as_table(), "wall.motion", f));
    }
    r.done();
    sc.walls.push_back(w);
  }

  if (const toml::table* t = subTable(root, "fill", f)) {
    Reader r(*t, "fill", f);
    r.known({"region_min", "region_max", "rate", "max_time", "speed", "order"});
    sc.fill.random_order = r.text("order", "random", {"random", "sets"}) == "random";
    sc.fill.region_given = r.has("region_min") || r.has("region_max");
    if (sc.fill.region_given) {
      if (!r.has("region_min") || !r.has("region_max"))
        r.fail(r.has("region_min") ? "region_max" : "region_min",
               "give both region_min and region_max (m)");
      sc.fill.lo = r.vec3("region_min", Vec3::Zero(), "m");
      sc.fill.hi = r.vec3("region_max", Vec3::Zero(), "m");
      for (int k = 0; k < 3; ++k)
        if (sc.fill.hi[k] < sc.fill.lo[k])
          r.fail("region_max", "expected region_max >= region_min in x, y and z");
    }
    sc.fill.rate = r.number("rate", 500, "particles/s", Reader::Positive);
    sc.fill.max_time = r.number("max_time", 5, "s", Reader::Positive);
    sc.fill.speed = r.number("speed", 0, "m/s", Reader::NonNegative);
    r.done();
  }
  if (const toml::table* t = subTable(root, "settle", f)) {
    Reader r(*t, "settle", f);
    r.known({"ke_per_particle", "max_time", "min_time"});
    sc.settle.ke_per_particle = r.number("ke_per_particle", 1e-6, "J", Reader::Positive);
    sc.settle.max_time = r.number("max_time", 3, "s", Reader::Positive);
    sc.settle.min_time = r.number("min_time", 0.05, "s", Reader::NonNegative);
    r.done();
  }
  if (const toml::table* t = subTable(root, "open", f)) {
    Reader r(*t, "open", f);
    r.known({"delay"});
    sc.open.delay = r.number("delay", 0, "s", Reader::NonNegative);
    r.done();
  }
  if (const toml::table* t = subTable(root, "discharge", f)) {
    Reader r(*t, "discharge", f);
    r.known({"max_time", "blocked_after", "exit_depth"});
    sc.discharge.max_time = r.number("max_time", 10, "s", Reader::Positive);
    sc.discharge.blocked_after = r.number("blocked_after", 1, "s", Reader::Positive);
    sc.discharge.exit_depth = r.number("exit_depth", 0.05, "m", Reader::Positive);
    r.done();
  }
  if (const toml::table* t = subTable(root, "run", f)) {
    Reader r(*t, "run", f);
    r.known({"duration"});
    sc.run.duration = r.number("duration", 1, "s", Reader::Positive);
    r.done();
  }
  if (const toml::table* t = subTable(root, "output", f)) {
    Reader r(*t, "output", f);
    r.known({"snapshot_interval", "vtk", "curve_interval"});
    sc.output.snapshot_interval = r.number("snapshot_interval", 0, "s", Reader::NonNegative);
    sc.output.vtk = r.flag("vtk", true);
    sc.output.curve_interval = r.number("curve_interval", 0.01, "s", Reader::Positive);
    r.done();
  }

  if (const toml::table* t = subTable(root, "render", f)) {
    Reader r(*t, "render", f);
    r.known({"fps", "movie_fps", "camera", "color", "speed_max", "width", "height", "frames",
             "distance", "fov", "eye", "target", "half_height"});
    Scene::Render& v = sc.render;
    v.fps = r.number("fps", 0, "frames per simulated second", Reader::NonNegative);
    v.movie_fps = r.number("movie_fps", 25, "frames/s", Reader::Positive);
    v.camera = r.text("camera", "front", {"front", "orifice", "perspective"});
    const std::string color = r.text("color", "kind", {"kind", "speed", "spin"});
    v.color = color == "speed"  ? ColorMode::Speed
              : color == "spin" ? ColorMode::Spin
                                : ColorMode::Kind;
    v.speed_max = r.number("speed_max", 1, "m/s", Reader::Positive);
    v.width = static_cast<int>(r.integer("width", 1280, 16));
    v.height = static_cast<int>(r.integer("height", 720, 16));
    if (v.width % 2 || v.height % 2 || v.width > 8192 || v.height > 8192)
      r.fail(v.width % 2 || v.width > 8192 ? "width" : "height",
             "expected an even size from 16 to 8192 px (the movie's H.264 needs even sizes)");
    v.frames = r.flag("frames", false);
    v.distance = r.number("distance", 1.5, "m", Reader::Positive);
    v.fov = r.number("fov", 30, "deg", Reader::Positive);
    v.custom_view = r.has("eye") || r.has("target");
    if (v.custom_view && !(r.has("eye") && r.has("target")))
      r.fail(r.has("eye") ? "target" : "eye", "give both eye and target (m)");
    v.eye = r.vec3("eye", Vec3::Zero(), "m");
    v.target = r.vec3("target", Vec3::Zero(), "m");
    if (v.custom_view && (v.eye - v.target).norm() <= 0)
      r.fail("eye", "expected an eye away from the target");
    v.half_height = r.number("half_height", 0, "m", Reader::NonNegative);
    r.done();
  }
  if (const toml::table* t = subTable(root, "measure", f)) {
    Reader r(*t, "measure", f);
    r.known({"type", "expected", "ramp_foot_x", "ramp_angle", "slide_onset"});
    sc.measure.type = r.text("type", "", {"rebound", "slide", "rollout", "repose"});
    if (sc.measure.type.empty())
      r.fail("type", "missing; expected \"rebound\", \"slide\", \"rollout\" or \"repose\"");
    sc.measure.expected = r.number("expected", -1, "(the input it should recover)");
    sc.measure.ramp_foot_x = r.number("ramp_foot_x", 0, "m");
    sc.measure.ramp_angle_deg = r.number("ramp_angle", 0, "deg", Reader::NonNegative);
    sc.measure.slide_onset = r.number("slide_onset", 1e-5, "m", Reader::Positive);
    if (sc.measure.type == "repose" && !sc.hopper.enabled)
      r.fail("type", "\"repose\" measures the heaps in a [hopper]");
    r.done();
  }

  // Stages: the default follows from what the scene has.
  if (sc.stages.empty()) {
    if (sc.hopper.enabled)
      sc.stages = {StageKind::Fill, StageKind::Settle, StageKind::Open, StageKind::Discharge};
    else
      sc.stages = {StageKind::Run};
  }
  const bool hasFill = sc.runs(StageKind::Fill);
  for (const ParticleSet& p : sc.particles)
    if (p.positions.empty() && !hasFill)
      throw SceneError(f + ": [[particles]] '" + p.name +
                       "' has no positions and the stages have no \"fill\": give positions = "
                       "[[x, y, z], ...] (m) or add \"fill\" to [scene] stages");
  for (StageKind s : sc.stages)
    if ((s == StageKind::Open || s == StageKind::Discharge) && !sc.hopper.enabled)
      throw SceneError(f + ": stage \"" + stageName(s) +
                       "\" needs a [hopper] (its gate and orifice)");
  if (sc.particles.empty()) throw SceneError(f + ": the scene has no [[particles]]");
  return sc;
}

}  // namespace facet
