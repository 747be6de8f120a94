// Internal to scene/: the TOML reading shared by the scene reader's files (the only code
// that includes toml++). Reader is one table with typed, range-checked getters whose errors
// name the file, the line, the key, the value and what was expected.
#pragma once
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace facet::scene_detail {

// A value as the error message shows it (at most 60 characters).
std::string show(const toml::node& n);
// "file:line" of a value, or "--set" for a value that came from an override.
std::string where(const std::string& file, const toml::source_region& src);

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
  long integer(const std::string& key, long def, long min,
               long max = std::numeric_limits<long>::max()) {
    const toml::node* n = get(key);
    if (!n) return def;
    const auto v = n->value_exact<int64_t>();
    if (!v) fail(key, "expected a whole number");
    if (*v < min || *v > max)
      fail(key, "expected a whole number " +
                    (max == std::numeric_limits<long>::max()
                         ? ">= " + std::to_string(min)
                         : "from " + std::to_string(min) + " to " + std::to_string(max)));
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

// The table `key` of root, or null; an error if `key` is there but not a table.
const toml::table* subTable(const toml::table& root, const char* key, const std::string& file);
// The array of tables `key` ([[key]]), empty if absent; an error if it is something else.
std::vector<const toml::table*> tableArray(const toml::table& root, const char* key,
                                           const std::string& file);
// A wall's motion table.
Motion readMotion(Reader r);
// `file` relative to the scene's folder `dir` (absolute paths as they are).
std::string resolve(const std::string& dir, const std::string& file);

// Reads every table of `root` but the top-level check into `scene` (read_tables.cpp).
void readTables(const toml::table& root, const std::string& file, Scene& scene);

}  // namespace facet::scene_detail
