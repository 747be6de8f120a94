#include "io/snapshot.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "core/bodies.h"
#include "io/files.h"

namespace facet {
namespace {

std::string hex(uint64_t v) {
  std::ostringstream o;
  o << std::hex << v;
  return o.str();
}

}  // namespace

void writeSnapshot(const std::string& path, const Model& model, const State& s,
                   const SnapshotInfo& info) {
  std::ostringstream o;
  o << std::setprecision(17);
  o << "facet-snapshot 3\n";
  o << "scene " << info.scene << "\n";
  o << "particles " << hex(particleFingerprint(model)) << "\n";
  o << "stage_done " << (info.stage_done.empty() ? "-" : info.stage_done) << "\n";
  o << "open_time " << info.open_time << "\n";
  o << "discharged " << info.discharged << " " << info.discharged_mass << "\n";
  o << "time " << s.time << " step " << s.step << "\n";
  o << "# forces_current energy_reference wall_work energy_added (J)\n";
  o << "books " << int(s.forces_current) << " " << s.energy_reference << " " << s.wall_work << " "
    << s.energy_added << "\n";
  o << "bodies " << s.x.size() << "\n";
  o << "# index active x y z (m) qw qx qy qz vx vy vz (m/s) Lx Ly Lz (kg m^2/s) wx wy wz (rad/s) "
       "fx fy fz (N) tx ty tz (N m) Iyy (kg m^2)\n";
  auto vec = [&](const Vec3& v) { o << " " << v.x() << " " << v.y() << " " << v.z(); };
  for (size_t i = 0; i < s.x.size(); ++i) {
    o << i << " " << int(s.active[i]);
    vec(s.x[i]);
    o << " " << s.q[i].w() << " " << s.q[i].x() << " " << s.q[i].y() << " " << s.q[i].z();
    vec(s.v[i]);
    vec(s.L[i]);
    vec(s.w[i]);
    vec(s.f[i]);
    vec(s.tau[i]);
    o << " " << s.inertia_y[i] << "\n";
  }
  o << "springs " << s.history.size() << "\n";
  o << "# key tangential (m) rolling (rad) last_step\n";
  for (const auto& [key, h] : s.history)  // in key order
    o << key << " " << h.tangential.x() << " " << h.tangential.y() << " " << h.tangential.z() << " "
      << h.rolling.x() << " " << h.rolling.y() << " " << h.rolling.z() << " " << h.last_step
      << "\n";
  o << "normals " << s.contact_normal.size() << "\n";
  o << "# key nx ny nz\n";
  for (const auto& [key, n] : s.contact_normal)
    o << key << " " << n.x() << " " << n.y() << " " << n.z() << "\n";  // sorted by key
  o << "end\n";
  writeFileAtomic(path, o.str());
}

State readSnapshot(const std::string& path, const Model& model, SnapshotInfo& info) {
  const std::size_t bodies = model.bodies.size();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw std::runtime_error(path + ": is a folder; expected a snapshot file (.facet)");
  if (!std::filesystem::exists(path, ec)) throw std::runtime_error(path + ": no such snapshot");
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the snapshot");
  int line = 0;
  std::string text;
  auto next = [&]() -> std::istringstream {
    while (std::getline(in, text)) {
      ++line;
      if (!text.empty() && text[0] != '#') return std::istringstream(text);
    }
    throw std::runtime_error(path + ": the snapshot ends early (line " + std::to_string(line) +
                             ")");
  };
  auto bad = [&](const std::string& what) {
    return std::runtime_error(path + ":" + std::to_string(line) + ": " + what + ": '" + text + "'");
  };
  std::string word;
  int version = 0;
  if (!(next() >> word >> version) || word != "facet-snapshot" || version < 1 || version > 3)
    throw bad("not a facet snapshot (expected 'facet-snapshot 3', 2 or 1)");
  {
    auto l = next();
    l >> word;
    std::getline(l >> std::ws, info.scene);
    if (word != "scene") throw bad("expected 'scene NAME'");
  }
  if (version >= 3) {
    if (!(next() >> word >> std::hex >> info.particles >> std::dec) || word != "particles")
      throw bad("expected 'particles FINGERPRINT'");
  }
  if (!(next() >> word >> info.stage_done) || word != "stage_done")
    throw bad("expected 'stage_done'");
  if (info.stage_done == "-") info.stage_done.clear();
  if (!(next() >> word >> info.open_time) || word != "open_time") throw bad("expected 'open_time'");
  if (!(next() >> word >> info.discharged >> info.discharged_mass) || word != "discharged")
    throw bad("expected 'discharged N MASS'");
  State s;
  std::string w2;
  if (!(next() >> word >> s.time >> w2 >> s.step) || word != "time")
    throw bad("expected 'time T step N'");
  if (version >= 2) {
    int current = 0;
    if (!(next() >> word >> current >> s.energy_reference >> s.wall_work >> s.energy_added) ||
        word != "books")
      throw bad("expected 'books FORCES_CURRENT E_REF WALL_WORK E_ADDED'");
    s.forces_current = current != 0;
  }
  std::size_t n = 0;
  if (!(next() >> word >> n) || word != "bodies") throw bad("expected 'bodies N'");
  if (n != bodies)
    throw std::runtime_error(path + ": the snapshot has " + std::to_string(n) +
                             " bodies, this scene " + std::to_string(bodies) +
                             " (a snapshot of another scene?)");
  const uint64_t mine = particleFingerprint(model);
  if (version >= 3 && info.particles != mine)
    throw std::runtime_error(
        path + ": the snapshot is of other particles than this scene's (scene '" + info.scene +
        "', particle fingerprint " + hex(info.particles) + ", this scene's " + hex(mine) +
        "): a different order, shape, size or density");
  s.x.resize(n);
  s.q.resize(n);
  s.v.resize(n);
  s.L.resize(n);
  s.w.assign(n, Vec3::Zero());
  s.f.resize(n);
  s.tau.resize(n);
  s.active.resize(n);
  s.inertia_y.assign(n, 0);
  auto vec = [](std::istream& l, Vec3& v) -> std::istream& { return l >> v.x() >> v.y() >> v.z(); };
  for (std::size_t i = 0; i < n; ++i) {
    auto l = next();
    std::size_t idx;
    int act;
    double qw, qx, qy, qz;
    l >> idx >> act;
    vec(l, s.x[i]) >> qw >> qx >> qy >> qz;
    vec(l, s.v[i]);
    vec(l, s.L[i]);
    if (version >= 2) vec(l, s.w[i]);
    vec(l, s.f[i]);
    vec(l, s.tau[i]);
    if (version >= 2) l >> s.inertia_y[i];
    if (!l || idx != i)
      throw bad("expected body " + std::to_string(i) + ": index active x y z qw qx qy qz v L " +
                (version >= 2 ? "w f tau Iyy" : "f tau"));
    s.q[i] = Quat(qw, qx, qy, qz);
    s.active[i] = act != 0;
  }
  std::size_t k = 0;
  if (!(next() >> word >> k) || word != "springs") throw bad("expected 'springs N'");
  for (std::size_t j = 0; j < k; ++j) {
    auto l = next();
    uint64_t key;
    SpringHistory h;
    if (!(l >> key >> h.tangential.x() >> h.tangential.y() >> h.tangential.z() >> h.rolling.x() >>
          h.rolling.y() >> h.rolling.z() >> h.last_step))
      throw bad("expected a spring: key t t t r r r last_step");
    s.history.push_back({key, h});
  }
  // Files written before the table was sorted list their springs in any order; a key given
  // twice keeps its last line.
  std::stable_sort(s.history.begin(), s.history.end(),
                   [](const SpringEntry& x, const SpringEntry& y) { return x.key < y.key; });
  for (std::size_t j = 1; j < s.history.size();)
    if (s.history[j].key == s.history[j - 1].key)
      s.history.erase(s.history.begin() + static_cast<std::ptrdiff_t>(j - 1));
    else
      ++j;
  if (version >= 2) {
    if (!(next() >> word >> k) || word != "normals") throw bad("expected 'normals N'");
    for (std::size_t j = 0; j < k; ++j) {
      auto l = next();
      uint64_t key;
      Vec3 nrm;
      if (!vec(l >> key, nrm)) throw bad("expected a contact normal: key nx ny nz");
      s.contact_normal.push_back({key, nrm});
    }
    // Files before the sorted list kept the pairs in any order.
    std::sort(s.contact_normal.begin(), s.contact_normal.end(),
              [](const PairDirection& x, const PairDirection& y) { return x.key < y.key; });
  } else {
    // Version 1 saved neither the spins, the 2D inertia nor the energy books: derive them,
    // and take the energy guard's reference here, as a fresh start does.
    for (std::size_t i = 0; i < n; ++i) {
      s.q[i].normalize();
      s.inertia_y[i] = inertiaAboutY(model.bodies[i], s.q[i]);
      if (model.bodies[i].mobility == Mobility::Dynamic)
        s.w[i] = angularVelocity(model, s, i, s.L[i]);
    }
    s.forces_current = true;
    s.energy_reference = kineticEnergy(model, s) + potentialEnergy(model, s);
  }
  if (!(next() >> word) || word != "end") throw bad("expected 'end'");
  return s;
}

}  // namespace facet
