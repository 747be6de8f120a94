// The shape library, mesh loading through assimp (formats, welding, errors, winding, hulls)
// and particle sizing, against closed forms.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/model.h"
#include "geometry/dice.h"
#include "geometry/mass_properties.h"
#include "shapes/library.h"
#include "shapes/mesh_io.h"

using namespace facet;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinRel;

namespace {

const std::string kShapes = std::string(FACET_SOURCE_DIR) + "/shapes";

std::string scratch(const std::string& name) {
  const std::string dir = std::string(FACET_SCRATCH_DIR) + "/shapes";
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

std::string write(const std::string& name, const std::string& text) {
  const std::string path = scratch(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

ShapeSource fromFile(const std::string& file, double rounding = -1) {
  ShapeSource s;
  s.file = file;
  s.rounding = rounding;
  return s;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A cube of edge 20 (file units) with one corner at the origin: 8 corners, 12 triangles.
const double kCube[8][3] = {{0, 0, 0},  {20, 0, 0},  {20, 20, 0},  {0, 20, 0},
                            {0, 0, 20}, {20, 0, 20}, {20, 20, 20}, {0, 20, 20}};
const int kCubeTris[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                              {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};

std::string objFrom(const std::vector<std::array<double, 3>>& v,
                    const std::vector<std::array<int, 3>>& t) {
  std::ostringstream o;
  for (const auto& p : v) o << "v " << p[0] << " " << p[1] << " " << p[2] << "\n";
  for (const auto& f : t) o << "f " << f[0] + 1 << " " << f[1] + 1 << " " << f[2] + 1 << "\n";
  return o.str();
}

std::vector<std::array<double, 3>> cubeVerts() {
  std::vector<std::array<double, 3>> v;
  for (const auto& p : kCube) v.push_back({p[0], p[1], p[2]});
  return v;
}
std::vector<std::array<int, 3>> cubeTris() {
  std::vector<std::array<int, 3>> t;
  for (const auto& f : kCubeTris) t.push_back({f[0], f[1], f[2]});
  return t;
}

std::string asciiStl() {
  std::ostringstream o;
  o << "solid cube\n";
  for (const auto& f : kCubeTris) {
    o << " facet normal 0 0 0\n  outer loop\n";
    for (int k : f)
      o << "   vertex " << kCube[k][0] << " " << kCube[k][1] << " " << kCube[k][2] << "\n";
    o << "  endloop\n endfacet\n";
  }
  o << "endsolid cube\n";
  return o.str();
}

std::string binaryStl() {
  std::string s(80, ' ');
  std::memcpy(&s[0], "binary cube", 11);
  auto put = [&](const void* p, std::size_t n) { s.append(static_cast<const char*>(p), n); };
  const std::uint32_t n = 12;
  put(&n, 4);
  for (const auto& f : kCubeTris) {
    const float zero[3] = {0, 0, 0};
    put(zero, 12);
    for (int k : f) {
      const float p[3] = {float(kCube[k][0]), float(kCube[k][1]), float(kCube[k][2])};
      put(p, 12);
    }
    const std::uint16_t attr = 0;
    put(&attr, 2);
  }
  return s;
}

std::string plyAscii() {
  std::ostringstream o;
  o << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
       "property float z\nelement face 12\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : kCube) o << p[0] << " " << p[1] << " " << p[2] << "\n";
  for (const auto& f : kCubeTris) o << "3 " << f[0] << " " << f[1] << " " << f[2] << "\n";
  return o.str();
}

std::string off() {
  std::ostringstream o;
  o << "OFF\n8 6 0\n";
  for (const auto& p : kCube) o << p[0] << " " << p[1] << " " << p[2] << "\n";
  // Quads, counter-clockwise from outside.
  o << "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n";
  return o.str();
}

}  // namespace

TEST_CASE("shape library: the checked-in files are what the generator writes", "[shapes]") {
  const std::string dir = scratch("library");
  writeShapeLibrary(dir);
  int files = 0;
  for (const LibraryShape& s : shapeLibrary()) {
    INFO(s.file << ": regenerate the library with `facet shapes --out shapes`");
    CHECK(slurp(dir + "/" + s.file) == slurp(kShapes + "/" + s.file));
    ++files;
  }
  CHECK(slurp(dir + "/README.md") == slurp(kShapes + "/README.md"));
  CHECK(files == 16);  // 5 dice sharp and rounded, 6 polygons
}

TEST_CASE("shape library: dice files load with the study's volumes within 0.5 %", "[shapes]") {
  for (const DieSpec& d : seedDice()) {
    for (bool rounded : {false, true}) {
      const std::string file = kShapes + "/" + d.name + (rounded ? "_rounded.obj" : ".obj");
      INFO(file);
      const LoadedParticle p = loadParticle(fromFile(file));
      CHECK(p.mesh.declares_core == rounded);
      CHECK(p.mesh.warnings.empty());
      CHECK(p.form.rounding == (rounded ? kSeedEdgeRadius : 0.0));
      const Shape s = makePolyhedron(p.form.core, p.form.rounding, d.name);
      CHECK_THAT(s.volume, WithinRel(d.volume, 0.005));
      // The file holds the exact geometry to 17 digits, but assimp stores coordinates as
      // float32 (Debian's build), so what comes back is exact to about 1e-7.
      const ConvexPolyhedron exact =
          rounded ? roundedDieCore(d.kind, d.volume, kSeedEdgeRadius) : sharpDie(d.kind, d.volume);
      CHECK_THAT(polyhedronMoments(p.form.core).volume,
                 WithinRel(polyhedronMoments(exact).volume, 1e-6));
      CHECK(p.form.core.faces().size() == exact.faces().size());  // kites stay kites
      if (d.kind == DieKind::D10) {
        double zlo = 1, zhi = -1;
        for (const Vec3& v : p.form.core.verts())
          zlo = std::min(zlo, v.z()), zhi = std::max(zhi, v.z());
        CHECK_THAT(zhi - zlo + 2 * p.form.rounding, WithinRel(kSeedD10ApexHeight, 1e-6));
      }
    }
  }
}

TEST_CASE("shape library: regular polygon prisms have the closed-form area and corners",
          "[shapes]") {
  for (int n = 3; n <= 8; ++n) {
    INFO("polygon" << n);
    const LoadedParticle p =
        loadParticle(fromFile(kShapes + "/polygon" + std::to_string(n) + ".obj"));
    const double R = 0.005, t = 0.005;
    const double area = 0.5 * n * R * R * std::sin(2 * kPi / n);
    CHECK_THAT(polyhedronMoments(p.form.core).volume, WithinRel(area * t, 1e-6));
    CHECK(p.form.core.faces().size() == static_cast<std::size_t>(n + 2));
    // The polygon lies in the x-z plane: two faces normal to y carry all n corners.
    int caps = 0;
    for (const PolyFace& f : p.form.core.faces())
      if (std::abs(std::abs(f.normal.y()) - 1) < 1e-9) {
        CHECK(f.verts.size() == std::size_t(n));
        ++caps;
      }
    CHECK(caps == 2);
  }
}

TEST_CASE("meshes: OBJ, ASCII and binary STL, PLY and OFF load and weld to the same cube",
          "[shapes]") {
  const std::pair<std::string, std::string> files[] = {
      {"cube.obj", objFrom(cubeVerts(), cubeTris())},
      {"cube_ascii.stl", asciiStl()},
      {"cube_binary.stl", binaryStl()},
      {"cube.ply", plyAscii()},
      {"cube.off", off()}};
  for (const auto& [name, text] : files) {
    INFO(name);
    const MeshShape m = loadMeshShape(write(name, text), 0.001);  // millimetres
    CHECK(m.welded_vertices == 8);
    CHECK(m.triangles == 12);
    CHECK(m.warnings.empty());
    CHECK_THAT(m.mesh_volume, WithinRel(8e-6, 1e-12));
    CHECK_THAT(m.hull_volume, WithinRel(8e-6, 1e-12));
    CHECK(m.hull.faces().size() == 6);  // coplanar triangles merged into squares
  }
}

// The cube as binary PLY; with float_indices, the face indices are floats and the last
// one is last_index (a file the fuzzer wrote: an index no integer holds).
std::string plyBinary(bool little, bool float_indices = false, float last_index = 7,
                      float first_x = 0.0f) {
  std::string s = std::string("ply\nformat ") +
                  (little ? "binary_little_endian" : "binary_big_endian") +
                  " 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face 12\nproperty list uchar " +
                  (float_indices ? "float" : "int") + " vertex_indices\nend_header\n";
  auto put = [&](const void* p, int n) {
    std::string b(static_cast<const char*>(p), n);
    if (!little) std::reverse(b.begin(), b.end());
    s += b;
  };
  for (const auto& p : kCube)
    for (int k = 0; k < 3; ++k) {
      const float v = &p == &kCube[0] && k == 0 ? first_x : static_cast<float>(p[k]);
      put(&v, 4);
    }
  for (const auto& f : kCubeTris) {
    s += '\3';
    for (int k = 0; k < 3; ++k) {
      if (float_indices) {
        const float i = &f == &kCubeTris[11] && k == 2 ? last_index : static_cast<float>(f[k]);
        put(&i, 4);
      } else {
        const int32_t i = f[k];
        put(&i, 4);
      }
    }
  }
  return s;
}

TEST_CASE("meshes: PLY files that crash or hang a reader that trusts the header are errors",
          "[shapes][badinput]") {
  // Binary PLY in both byte orders, indices as integers or floats, reads as the same cube.
  for (bool little : {true, false})
    for (bool float_indices : {false, true}) {
      const MeshShape m =
          loadMeshShape(write("cube_binary.ply", plyBinary(little, float_indices)), 0.001);
      CHECK_THAT(m.hull_volume, WithinRel(8e-6, 1e-12));
    }
  auto error = [](const std::string& path, bool closed) {
    try {
      readTriangleMesh(path, 1.0, nullptr, closed);
    } catch (const MeshError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string ascii = plyAscii();
  std::string binHeader = ascii;
  binHeader.replace(binHeader.find("ascii"), 5, "binary_little_endian");
  std::string badIndex = ascii;
  badIndex.replace(badIndex.rfind(' '), 1, " 4000000");  // the last index: 7 -> 4 000 000 7
  std::string noEnd = ascii;
  noEnd.erase(noEnd.find("end_header"), 11);
  std::string shortBody = plyBinary(true);
  shortBody.resize(shortBody.size() - 20);
  std::string hugeCount = ascii;
  hugeCount.replace(hugeCount.find("vertex 8"), 8, "vertex 4000000000");
  const std::pair<std::string, std::string> cases[] = {
      {plyBinary(true, true, 3e38f), "uses vertex 3.000000005e+38, but there are 8"},
      {plyBinary(false, true, -1e20f), "uses vertex -1.00000002e+20, but there are 8"},
      {plyBinary(true, true, 6.5f), "uses vertex 6.5, but there are 8"},
      {plyBinary(true, false, 7, std::numeric_limits<float>::quiet_NaN()), "not a finite"},
      {plyBinary(false, true, std::numeric_limits<float>::infinity()), "not a finite"},
      {binHeader, "the body is ASCII text"},
      {badIndex, "uses vertex 40000007, but there are 8 vertices"},
      {noEnd, "no 'end_header'"},
      {shortBody, "the body ends before"},
      {hugeCount, "more than the file's"}};
  int n = 0;
  for (const auto& [text, why] : cases) {
    const std::string path = write("bad" + std::to_string(n++) + ".ply", text);
    INFO(path);
    for (bool closed : {true, false})  // as a particle and as a wall mesh
      CHECK_THAT(error(path, closed), Contains(path) && Contains("bad PLY file") && Contains(why));
  }
}

TEST_CASE("meshes: bad files are errors that name the file and the reason", "[shapes]") {
  auto error = [](const std::string& path) {
    try {
      loadMeshShape(path);
    } catch (const MeshError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string missing = scratch("no_such_file.obj");
  CHECK_THAT(error(missing), Contains(missing) && Contains("no such file"));
  const std::string empty = write("empty.obj", "");
  CHECK_THAT(error(empty), Contains(empty) && Contains("empty"));
  const std::string junk = write("junk.stl", "this is not a mesh\n\x01\x02\x03");
  CHECK_THAT(error(junk), Contains(junk));
  CHECK(error(junk) != "no error");

  auto open = cubeTris();
  open.pop_back();
  open.pop_back();  // one side of the cube missing
  const std::string openPath = write("open.obj", objFrom(cubeVerts(), open));
  CHECK_THAT(error(openPath), Contains(openPath) && Contains("open") && Contains("4 edges"));

  const std::string tri = write("triangle.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  CHECK_THAT(error(tri), Contains("3 distinct vertices"));

  // A tetrahedron squashed flat: closed, but no volume.
  const std::string flat = write("flat.obj", objFrom({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}},
                                                     {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}}));
  CHECK_THAT(error(flat), Contains(flat) && Contains("flat"));

  // Two tetrahedra sharing an edge: that edge has four triangles.
  const std::string bowtie = write(
      "bowtie.obj",
      objFrom({{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}}, {{0, 2, 3},
                                                                                     {0, 1, 2},
                                                                                     {0, 3, 1},
                                                                                     {1, 3, 2},
                                                                                     {0, 4, 5},
                                                                                     {0, 1, 4},
                                                                                     {0, 5, 1},
                                                                                     {1, 5, 4}}));
  CHECK_THAT(error(bowtie), Contains("more than two triangles"));

  CHECK_THROWS_AS(loadMeshShape(write("cube_scale.obj", objFrom(cubeVerts(), cubeTris())), -1),
                  MeshError);
}

TEST_CASE("meshes: mirrored or mixed winding is turned outward, with a warning", "[shapes]") {
  auto mirrored = cubeTris();
  for (auto& t : mirrored) std::swap(t[1], t[2]);
  const MeshShape m = loadMeshShape(write("inside_out.obj", objFrom(cubeVerts(), mirrored)), 0.001);
  REQUIRE(m.warnings.size() == 1);
  CHECK_THAT(m.warnings[0], Contains("inward"));
  CHECK_THAT(m.mesh_volume, WithinRel(8e-6, 1e-12));

  auto mixed = cubeTris();
  std::swap(mixed[4][1], mixed[4][2]);
  const MeshShape k = loadMeshShape(write("one_flipped.obj", objFrom(cubeVerts(), mixed)), 0.001);
  REQUIRE(k.warnings.size() == 1);
  CHECK_THAT(k.warnings[0], Contains("1 of 12 triangles"));
  CHECK_THAT(k.mesh_volume, WithinRel(8e-6, 1e-12));

  // The shape's faces point outward either way.
  for (const MeshShape* s : {&m, &k}) {
    const Vec3 c(0.01, 0.01, 0.01);
    for (const PolyFace& f : s->hull.faces())
      CHECK(f.normal.dot(s->hull.verts()[f.verts[0]] - c) > 0);
  }
}

TEST_CASE("meshes: a non-convex mesh becomes its hull, with the volume the hull adds", "[shapes]") {
  // An L-shaped prism (area 3, height 1); its hull adds a triangle of area 1/2.
  const std::vector<std::array<double, 3>> L = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0},
                                                {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
  std::vector<std::array<double, 3>> v = L;
  for (auto p : L) v.push_back({p[0], p[1], 1});
  std::vector<std::array<int, 3>> t;
  for (int k = 1; k < 5; ++k) t.push_back({0, k + 1, k}), t.push_back({6, 6 + k, 6 + k + 1});
  for (int k = 0; k < 6; ++k) {
    const int a = k, b = (k + 1) % 6;
    t.push_back({a, b, 6 + b});
    t.push_back({a, 6 + b, 6 + a});
  }
  const MeshShape m = loadMeshShape(write("ell.obj", objFrom(v, t)));
  CHECK_THAT(m.mesh_volume, WithinRel(3.0, 1e-12));
  CHECK_THAT(m.hull_volume, WithinRel(3.5, 1e-12));
  REQUIRE(m.warnings.size() == 1);
  CHECK_THAT(m.warnings[0], Contains("not convex") && Contains("0.5 m^3") && Contains("16.7 %"));
}

TEST_CASE("meshes: a box placed off the origin and rotated comes back centred and principal",
          "[shapes]") {
  const Vec3 h(0.01, 0.02, 0.03), c(0.3, -0.2, 0.5);
  const Mat3 R = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  std::vector<std::array<double, 3>> v;
  for (const auto& p : kCube) {
    const Vec3 local((p[0] / 10 - 1) * h.x(), (p[1] / 10 - 1) * h.y(), (p[2] / 10 - 1) * h.z());
    const Vec3 x = R * local + c;
    v.push_back({x.x(), x.y(), x.z()});
  }
  std::ostringstream text;
  text.precision(17);
  for (const auto& p : v) text << "v " << p[0] << " " << p[1] << " " << p[2] << "\n";
  for (const auto& f : kCubeTris)
    text << "f " << f[0] + 1 << " " << f[1] + 1 << " " << f[2] + 1 << "\n";
  const LoadedParticle p = loadParticle(fromFile(write("box_moved.obj", text.str())));
  Mat3 Rb;
  Vec3 cb;
  const Shape s = makePolyhedron(p.form.core, 0, "box", &Rb, &cb);
  const double V = 8 * h.x() * h.y() * h.z();
  // assimp's float32 coordinates: about 2e-8 m of rounding at 0.5 m from the origin.
  CHECK_THAT(s.volume, WithinRel(V, 1e-5));
  // sizeParticle re-centred the core on its centroid; the body frame is the box's own axes.
  CHECK(cb.norm() < 1e-15);
  // Principal moments come ascending: about the longest side (z) first.
  const Vec3 a = 2 * h;
  const Vec3 expect(V * (a.x() * a.x() + a.y() * a.y()) / 12,
                    V * (a.x() * a.x() + a.z() * a.z()) / 12,
                    V * (a.y() * a.y() + a.z() * a.z()) / 12);
  CHECK_THAT(s.inertia_per_density.x(), WithinRel(expect.x(), 1e-5));
  CHECK_THAT(s.inertia_per_density.y(), WithinRel(expect.y(), 1e-5));
  CHECK_THAT(s.inertia_per_density.z(), WithinRel(expect.z(), 1e-5));
  for (int k = 0; k < 3; ++k) CHECK(std::abs(std::abs(Rb.col(k).dot(R.col(2 - k))) - 1) < 1e-8);
}

TEST_CASE("sizing: by scale, volume, edge length and equivalent diameter", "[shapes]") {
  const ConvexPolyhedron cube = sharpDie(DieKind::D6, 1e-6);  // edge 1 cm
  const double r = 0.001;
  auto volume = [](const ParticleForm& f) {
    return f.rounding > 0 ? steinerVolume(f.core, f.rounding) : polyhedronMoments(f.core).volume;
  };
  // Sharp.
  CHECK_THAT(volume(sizeParticle(cube, 0, false, {SizeBy::Scale, 2})), WithinRel(8e-6, 1e-12));
  CHECK_THAT(volume(sizeParticle(cube, 0, false, {SizeBy::Volume, 3e-6})), WithinRel(3e-6, 1e-12));
  CHECK_THAT(volume(sizeParticle(cube, 0, false, {SizeBy::EdgeLength, 0.0156})),
             WithinRel(std::pow(0.0156, 3), 1e-12));
  CHECK_THAT(volume(sizeParticle(cube, 0, false, {SizeBy::EquivalentDiameter, 0.02})),
             WithinRel(kPi / 6 * 8e-6, 1e-12));
  // Rounded from the outer solid: the core shrinks so the particle keeps the sized volume.
  const ParticleForm worn = sizeParticle(cube, r, false, {SizeBy::EdgeLength, 0.0156});
  CHECK(worn.rounding == r);
  CHECK_THAT(volume(worn), WithinRel(std::pow(0.0156, 3), 1e-12));
  CHECK(longestEdge(worn.core) < 0.0156 - r);
  const ParticleForm asIs = sizeParticle(cube, r, false, {});
  CHECK_THAT(volume(asIs), WithinRel(1e-6, 1e-12));
  // Rounded from a core: a scale grows core and rounding together.
  const ParticleForm grown = sizeParticle(cube, r, true, {SizeBy::Scale, 3});
  CHECK(grown.rounding == 3 * r);
  CHECK_THAT(volume(grown), WithinRel(27 * steinerVolume(cube, r), 1e-12));
  CHECK_THAT(volume(sizeParticle(cube, r, true, {SizeBy::Volume, 5e-6})), WithinRel(5e-6, 1e-12));
  // A rounding whose sphere alone is larger than the particle is refused.
  CHECK_THROWS_WITH(sizeParticle(cube, 0.01, false, {}), Contains("too large"));
  CHECK_THROWS_WITH(sizeParticle(cube, 0, false, {SizeBy::Volume, -1}), Contains("> 0"));
  // A core file's radius is its own; another one is refused.
  CHECK_THROWS_WITH(loadParticle(fromFile(kShapes + "/d6_rounded.obj", 0.002)),
                    Contains("d6_rounded.obj") && Contains("core of a rounded shape"));
}

TEST_CASE("discs: a cylinder's inertia, contacts of a circle, 2D only", "[shapes]") {
  const double R = 0.01, t = 0.004;
  const Shape d = makeDisc(R, t);
  const double V = kPi * R * R * t;
  CHECK_THAT(d.volume, WithinRel(V, 1e-14));
  CHECK_THAT(d.inertia_per_density.y(), WithinRel(V * R * R / 2, 1e-14));
  CHECK_THAT(d.inertia_per_density.x(), WithinRel(V * (3 * R * R + t * t) / 12, 1e-14));
  Model model;
  model.addMaterial(Material{});
  model.bodies.push_back(Body{});
  model.bodies.back().shape = model.addShape(d);
  model.options.dt = 1e-6;
  CHECK_THROWS_WITH(model.finalize(), Contains("2D"));
}

TEST_CASE(
    "meshes: every input the fuzzer crashed or hung assimp with is an error or a "
    "valid shape",
    "[shapes][badinput]") {
  // tests/data/fuzz_crashes/: inputs scripts/fuzz.sh found (mesh_*: the mesh loader). Each
  // read to the end (facet's PLY reader) gives an error naming the file or a closed shape.
  int n = 0, errors = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(FACET_SOURCE_DIR) +
                                                           "/tests/data/fuzz_crashes")) {
    if (e.path().filename().string().rfind("mesh_", 0) != 0) continue;
    ++n;
    const std::string path = e.path().string();
    INFO(path);
    try {
      const MeshShape m = loadMeshShape(path);
      CHECK(m.hull_volume > 0);
      CHECK(std::isfinite(m.hull_volume));
    } catch (const MeshError& err) {
      ++errors;
      CHECK_THAT(err.what(), Contains(path));
    }
    try {
      const TriangleMesh t = readTriangleMesh(path, 1.0, nullptr, false);
      CHECK(!t.tris.empty());
    } catch (const MeshError& err) {
      CHECK_THAT(err.what(), Contains(path));
    }
  }
  CHECK(n >= 4);
  CHECK(errors >= 3);  // the list of two, the bad first line, the header's non-text bytes
}
