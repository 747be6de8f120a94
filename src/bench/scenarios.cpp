#include "bench/scenarios.h"

#include <cmath>
#include <random>

#include "core/simulator.h"
#include "scene/scene.h"

namespace facet {

namespace {

// The seed materials are those of the study's scene files (scenes/), read once: the
// benchmarks and tests use the very values the validation scenes run with.
const Scene& seedScene(bool spheres) {
  static const Scene dice = loadScene(FACET_SOURCE_DIR "/scenes/slice_hopper_60_dice.toml");
  static const Scene balls = loadScene(FACET_SOURCE_DIR "/scenes/slice_hopper_60_spheres.toml");
  return spheres ? balls : dice;
}

Material materialNamed(const Scene& sc, const std::string& name) {
  for (const Material& m : sc.materials)
    if (m.name == name) return m;
  throw ModelError(sc.path + ": no [[material]] named '" + name + "'");
}

}  // namespace

Material seedDiceMaterial(DieKind kind) {
  return materialNamed(seedScene(false), seedDie(kind).name);
}

Material seedSphereMaterial() {
  return materialNamed(seedScene(true), "gumball");
}

Material seedWallMaterial(bool for_spheres) {
  return materialNamed(seedScene(for_spheres), "wall");
}

int addSeedDieShape(Model& m, DieKind kind, double rounding) {
  const DieSpec& d = seedDie(kind);
  const ConvexPolyhedron core =
      rounding > 0 ? roundedDieCore(kind, d.volume, rounding) : sharpDie(kind, d.volume);
  return m.addShape(makePolyhedron(core, rounding, d.name));
}

void addPlaneBox(Model& m, int material, double hx, double hy) {
  const int plane = m.addShape(makePlane("plane"));
  // Plane body frame: surface z = 0, outward normal +z.
  m.addWall(plane, material, Vec3::Zero(), Quat::Identity());
  // Side walls: outward normals point into the box, towards the particles.
  const Vec3 pos[4] = {{hx, 0, 0}, {-hx, 0, 0}, {0, hy, 0}, {0, -hy, 0}};
  for (const Vec3& p : pos) {
    const Vec3 n = -p.normalized();
    m.addWall(plane, material, p, Quat::FromTwoVectors(Vec3::UnitZ(), n));
  }
}

int buildDiceHeap(Model& m, uint64_t seed) {
  int wall = m.addMaterial(seedWallMaterial(false));
  addPlaneBox(m, wall, 0.10, 0.10);
  int shape[5], mat[5];
  for (int k = 0; k < 5; ++k) {
    const DieSpec& d = seedDice()[k];
    shape[k] = addSeedDieShape(m, d.kind);
    mat[k] = m.addMaterial(seedDiceMaterial(d.kind));
  }
  // The study's counts, in a random order.
  std::vector<int> order;
  for (int k = 0; k < 5; ++k)
    for (int i = 0; i < seedDice()[k].count; ++i) order.push_back(k);
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  int first = -1;
  for (int k : order) {
    const int id = m.addParticle(shape[k], mat[k]);
    if (first < 0) first = id;
  }
  m.options.dt = 1e-5;
  return first;
}

int buildSphereSlice(Model& m, uint64_t) {
  const int wall = m.addMaterial(seedWallMaterial(true));
  addPlaneBox(m, wall, 0.225, 0.0125);
  const int mat = m.addMaterial(seedSphereMaterial());
  m.pair_overrides = seedScene(true).pairs;  // the particle-wall rolling friction
  const int shape = m.addShape(makeSphere(0.01, "sphere"));
  int first = -1;
  for (int i = 0; i < 322; ++i) {
    const int id = m.addParticle(shape, mat);
    if (first < 0) first = id;
  }
  m.options.dt = 1e-5;
  return first;
}

void placeOnGrid(Simulator& sim, int first, double hx, double hy, double spacing, double z0,
                 uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const int nx = std::max(1, static_cast<int>(std::floor((2 * hx - 0.5 * spacing) / spacing)));
  const int ny = std::max(1, static_cast<int>(std::floor(2 * hy / spacing)));
  std::vector<int> ids;  // the dynamic bodies from `first` on
  for (int i = first; i < static_cast<int>(sim.model().bodies.size()); ++i)
    if (sim.model().bodies[i].mobility == Mobility::Dynamic) ids.push_back(i);
  const int n = static_cast<int>(ids.size());
  double rmax = 0;
  for (int id : ids)
    rmax = std::max(rmax, sim.model().shapes[sim.model().bodies[id].shape].bounding_radius);
  const double jitter = std::max(0.0, 0.45 * (spacing - 2 * rmax));
  for (int k = 0; k < n; ++k) {
    const int layer = k / (nx * ny), in = k % (nx * ny);
    const int ix = in % nx, iy = in / nx;
    const Vec3 x(-hx + spacing * (ix + 0.5 + 0.5 * (layer % 2)) + jitter * u(rng),
                 -hy + spacing * (iy + 0.5), z0 + spacing * (layer + 0.5));
    Quat q(u(rng), u(rng), u(rng), u(rng));
    if (q.norm() < 1e-3) q = Quat::Identity();
    sim.setPose(ids[k], x, q.normalized());
  }
}

}  // namespace facet
