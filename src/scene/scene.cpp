#include "scene/scene.h"

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>

#include "scene/reader.h"

namespace facet {
namespace {

namespace fs = std::filesystem;
using namespace scene_detail;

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

}  // namespace

const char* stageName(StageKind s) {
  static const char* const kNames[] = {"fill", "settle", "open", "discharge", "run"};
  static_assert(sizeof kNames / sizeof *kNames == static_cast<int>(StageKind::Run) + 1,
                "a name for each");
  return kNames[static_cast<int>(s)];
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

Scene loadScene(const std::string& path, const std::vector<std::string>& overrides) {
  Scene sc;
  sc.path = path;
  sc.dir = fs::path(path).parent_path().string();
  std::error_code ec;
  if (!fs::exists(path, ec)) throw SceneError(path + ": no such scene file");
  if (fs::is_directory(path, ec))
    throw SceneError(path + ": is a folder; expected a scene file (.toml)");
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

  readTables(root, f, sc);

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
  const WallSpec* gate = nullptr;
  for (const WallSpec& w : sc.walls)
    if (w.gate) gate = &w;
  for (StageKind s : sc.stages)
    if ((s == StageKind::Open || s == StageKind::Discharge) && !sc.hopper.enabled && !gate)
      throw SceneError(f + ": stage \"" + stageName(s) +
                       "\" needs a [hopper] (its gate and orifice) or a [[wall]] with gate = true");
  if (gate && sc.runs(StageKind::Discharge) && !(sc.discharge.orifice > 0))
    throw SceneError(f + ": [discharge] orifice: missing; a scene whose gate is a [[wall]] ('" +
                     gate->name +
                     "') needs the opening's diameter (m), to tell an arch over it from dead "
                     "zones beside it");
  if (gate && sc.open.slide && gate->type != WallSpec::Box)
    throw SceneError(f + ": [open] gate = \"slide\": the gate '" + gate->name +
                     "' is a plane, which has no edge to slide past the orifice; make it a box "
                     "or use gate = \"instant\"");
  if (sc.particles.empty()) throw SceneError(f + ": the scene has no [[particles]]");
  return sc;
}

}  // namespace facet
