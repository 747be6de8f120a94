#include <filesystem>

#include "io/text.h"
#include "scene/reader.h"

namespace facet::scene_detail {
namespace {

namespace fs = std::filesystem;

// One function per table of the scene file, in the order they are read; they share the scene
// being filled and the material names seen so far.
class TableReader {
 public:
  TableReader(const toml::table& root_table, const std::string& file, Scene& scene)
      : root(root_table), f(file), path(file), sc(scene) {}

  void readAll() {
    sceneTable();
    method();
    materials();
    pairs();
    particles();
    hopper();
    walls();
    stageTables();
    render();
    measure();
  }

 private:
  // Reads the table `name` of the root, if there, with `read`: only `keys` are allowed, and
  // every key present must be read.
  template <class Read>
  void table(const char* name, std::initializer_list<const char*> keys, Read read) {
    const toml::table* t = subTable(root, name, f);
    if (!t) return;
    Reader r(*t, name, f);
    r.known(keys);
    read(r);
    r.done();
  }

  // [scene]: name, seed, dimension, time step, gravity, stages
  void sceneTable() {
    if (const toml::table* t = subTable(root, "scene", f)) {
      Reader r(*t, "scene", f);
      r.known({"name", "seed", "dimension", "dt", "steps_per_contact", "gravity", "stages",
               "threads", "thread_tuning"});
      sc.name = r.text("name", fs::path(path).stem().string());
      checkName(r, sc.name);
      const long threads = r.integer("threads", 0, 0);
      if (threads > 1024)
        r.fail("threads", "expected a thread count from 1 to 1024, or 0 for every core");
      sc.options.threads = static_cast<int>(threads);
      sc.options.thread_tuning = r.flag("thread_tuning", true);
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
        if (!a || a->empty())
          r.fail("stages",
                 "expected a list such as [\"fill\", \"settle\", \"open\", \"discharge\"] "
                 "(leave the key out for the default)");
        for (const toml::node& e : *a) {
          const auto s = e.value_exact<std::string>();
          StageKind k;
          if (!s || !stageFromName(*s, k))
            r.fail("stages",
                   "each stage must be one of \"fill\" \"settle\" \"open\" \"discharge\" \"run\"");
          if (sc.runs(k)) r.fail("stages", std::string("\"") + stageName(k) + "\" twice");
          sc.stages.push_back(k);
        }
        // A discharge needs the gate opened before it; the gate opens once.
        const auto at = [&](StageKind k) {
          return std::find(sc.stages.begin(), sc.stages.end(), k) - sc.stages.begin();
        };
        if (sc.runs(StageKind::Discharge) && at(StageKind::Open) > at(StageKind::Discharge))
          r.fail("stages", "\"discharge\" needs \"open\" before it (the gate is shut)");
        if (sc.runs(StageKind::Fill) && at(StageKind::Fill) != 0)
          r.fail("stages", "\"fill\" must come first (it places the poured particles)");
      }
      r.done();
    } else {
      sc.name = fs::path(path).stem().string();
    }
    if (sc.name.empty() || sc.name.find_first_not_of(kNameChars) != std::string::npos ||
        sc.name == "." || sc.name == "..")
      throw SceneError(f + ": the file's name '" + sc.name +
                       "' cannot name the output folder; give [scene] name");
    sc.options.two_d = sc.two_d;
  }

  // A scene's name names its output folder (out/<name>): a name, not a path.
  static constexpr const char* kNameChars =
      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-+";
  static void checkName(Reader& r, const std::string& name) {
    if (name.empty() || name.find_first_not_of(kNameChars) != std::string::npos || name == "." ||
        name == ".." || name.size() > 200)
      r.fail("name",
             "expected a name of letters, digits and . _ - + (it names the output folder "
             "out/<name>, so no '/' and not '.' or '..')");
  }

  // [method]: contact model and guards
  void method() {
    if (const toml::table* t = subTable(root, "method", f)) {
      Reader r(*t, "method", f);
      r.known({"patch_law", "friction", "max_overlap_fraction", "broadphase_margin",
               "broadphase_skin", "contact_points", "allow_unstable", "max_step_fraction",
               "manifold", "sharp_law"});
      sc.options.sharp_law = r.text("sharp_law", "volume", {"volume", "points"}) == "volume"
                                 ? SharpLaw::Volume
                                 : SharpLaw::Points;
      const std::string mf = r.text("manifold", "coherent", {"coherent", "exhaustive", "validate"});
      sc.options.manifold = mf == "coherent"     ? ManifoldMethod::Coherent
                            : mf == "exhaustive" ? ManifoldMethod::Exhaustive
                                                 : ManifoldMethod::Validate;
      sc.options.single_point =
          r.text("contact_points", "patch", {"patch", "deepest"}) == "deepest";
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
      if (r.has("broadphase_skin"))
        sc.options.broadphase_skin =
            r.number("broadphase_skin", 0, "m (0: off)", Reader::NonNegative);
      r.done();
    } else {
      sc.options.patch_law = PatchLaw::Area;
    }
  }

  // [[material]]
  void materials() {
    for (const toml::table* t : tableArray(root, "material", f)) {
      Reader r(*t, "material", f);
      r.known({"name", "density", "kn", "kt_over_kn", "youngs", "shear_modulus", "poisson",
               "restitution", "friction", "rolling", "cohesion_force", "cohesion_distance"});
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
      // As papers print it (EDEM takes G): Young's modulus E = 2 G (1 + nu).
      if (r.has("shear_modulus")) {
        if (r.has("youngs")) r.fail("shear_modulus", "give youngs or shear_modulus (Pa), not both");
        m.youngs = 2 * (1 + m.poisson) * r.number("shear_modulus", 0, "Pa", Reader::Positive);
      }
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
  }

  // The value of `key` naming a [[material]] already read.
  std::string needMaterial(Reader& r, const char* key) {
    const std::string name = r.text(key, "");
    if (name.empty()) r.fail(key, "missing; expected the name of a [[material]]");
    if (!materialNames.count(name)) r.fail(key, "no [[material]] has this name");
    return name;
  }

  // [[pair]]: overrides of the combined pair values
  void pairs() {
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
  }

  // [[particles]]: the particle sets
  void particles() {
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
      // 0 keeps a set in the file without bodies (a mix whose share of one kind is varied).
      p.count = static_cast<int>(r.integer("count", 1, 0, kMaxParticles));
      total_ += p.count;
      if (total_ > kMaxParticles)
        r.fail("count", "the sets add up to " + std::to_string(total_) +
                            " particles; a scene holds at most " + std::to_string(kMaxParticles) +
                            " (about 0.4 kB of memory each)");
      int sizes = 0;
      for (const char* k : {"diameter", "volume", "edge", "size_scale"}) sizes += r.has(k);
      if (sizes > 1) r.fail("diameter", "give only one of diameter, volume, edge, size_scale");
      if (shape == "sphere" || shape == "disc") {
        p.form = shape == "sphere" ? ParticleSet::Sphere : ParticleSet::Disc;
        p.diameter = r.required("diameter", "m", Reader::Positive);
        if (p.form == ParticleSet::Disc) {
          p.thickness = r.required("thickness", "m", Reader::Positive);
          if (!sc.two_d) r.fail("shape", "a disc needs a 2D scene ([scene] dimension = 2)");
        }
        for (const char* k : {"volume", "edge", "size_scale", "unit_scale", "rounding"})
          if (r.has(k)) r.fail(k, "applies to mesh shapes only");
      } else {
        p.form = ParticleSet::Mesh;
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
    if (!sc.particles.empty() && total_ == 0)
      throw SceneError(f +
                       ": [[particles]]: every set has count = 0; expected at least one "
                       "particle");
  }

  // [hopper]: the slice hopper
  void hopper() {
    if (const toml::table* t = subTable(root, "hopper", f)) {
      Reader r(*t, "hopper", f);
      r.known({"width", "height", "gap", "half_angle", "orifice", "wall_thickness", "material",
               "vibrator"});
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
        r.fail("orifice", "expected an orifice smaller than the hopper width " +
                              std::to_string(h.width) + " m");
      h.wall_thickness = r.number("wall_thickness", 0.01, "m", Reader::Positive);
      h.material = needMaterial(r, "material");
      if (!(h.wedgeHeight() < h.height))
        r.fail("half_angle", "the wedge (" + std::to_string(h.wedgeHeight()) +
                                 " m high) does not fit under the height " +
                                 std::to_string(h.height) + " m");
      if (const toml::node* n = r.get("vibrator")) {
        if (!n->is_table()) r.fail("vibrator", "expected a table [hopper.vibrator]");
        vibrator(Reader(*n->as_table(), "hopper.vibrator", f), h);
      }
      r.done();
    }
  }

  // [hopper.vibrator]: a stretch of one inclined wall that moves in and out once the gate opens
  void vibrator(Reader r, HopperSpec& h) {
    r.known({"wall", "height", "length", "amplitude", "frequency"});
    Vibrator& v = h.vibrator;
    v.enabled = true;
    v.side = r.text("wall", "+x", {"+x", "-x"}) == "+x" ? 1 : -1;
    if (h.half_angle_deg >= 90)
      r.fail("wall", "a flat-bottomed hopper (half_angle = 90) has no inclined wall for it");
    v.length = r.number("length", 0.02, "m", Reader::Positive);
    v.height = r.required("height", "m", Reader::Positive);
    const double c = std::cos(h.half_angle_deg * kPi / 180);  // height per length along it
    const double lo = 0.5 * v.length * c, hi = h.wedgeHeight() - 0.5 * v.length * c;
    if (!(v.height >= lo && v.height <= hi))
      r.fail("height", "expected the vibrator (" + fmt("%.4g", v.length) +
                           " m long) on the inclined wall: its middle between " + fmt("%.4g", lo) +
                           " and " + fmt("%.4g", hi) + " m above the orifice");
    v.amplitude = r.required("amplitude", "m", Reader::Positive);
    v.frequency = r.required("frequency", "Hz", Reader::Positive);
    r.done();
  }

  // [[wall]]: planes, boxes and meshes, with their motions
  void walls() {
    for (const toml::table* t : tableArray(root, "wall", f)) {
      Reader r(*t, "wall", f);
      r.known({"name", "type", "point", "normal", "center", "half_extents", "axis", "angle", "file",
               "unit_scale", "position", "material", "motion", "gate"});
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
      w.gate = r.flag("gate", false);
      if (w.gate) {
        if (w.type == WallSpec::Mesh)
          r.fail("gate", "a gate is a \"plane\" or a \"box\" wall, not a mesh");
        if (sc.hopper.enabled) r.fail("gate", "the [hopper] has its own gate");
        if (w.motion.type != Motion::None)
          r.fail("gate", "a gate does not move before the \"open\" stage: drop its motion");
        for (const WallSpec& other : sc.walls)
          if (other.gate) r.fail("gate", "a second gate: '" + other.name + "' is one already");
      }
      r.done();
      sc.walls.push_back(w);
    }
  }

  // [fill], [settle], [open], [discharge], [run], [output]
  void stageTables() {
    table("fill",
          {"region", "region_min", "region_max", "rate", "max_time", "speed", "order",
           "steps_per_contact"},
          [&](Reader& r) {
            sc.fill.random_order = r.text("order", "random", {"random", "sets"}) == "random";
            sc.fill.whole_silo = r.text("region", "top", {"top", "silo"}) == "silo";
            if (sc.fill.whole_silo && (r.has("region_min") || r.has("region_max")))
              r.fail("region",
                     "region = \"silo\" is the whole hopper: give it or "
                     "region_min and region_max, not both");
            if (sc.fill.whole_silo && !sc.hopper.enabled)
              r.fail("region", "region = \"silo\" needs a [hopper]");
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
            if (r.has("steps_per_contact"))
              sc.fill.steps_per_contact =
                  r.number("steps_per_contact", 0, "steps", Reader::Positive);
          });
    table("settle", {"ke_per_particle", "max_time", "min_time", "steps_per_contact"},
          [&](Reader& r) {
            sc.settle.ke_per_particle = r.number("ke_per_particle", 1e-6, "J", Reader::Positive);
            sc.settle.max_time = r.number("max_time", 3, "s", Reader::Positive);
            sc.settle.min_time = r.number("min_time", 0.05, "s", Reader::NonNegative);
            if (r.has("steps_per_contact"))
              sc.settle.steps_per_contact =
                  r.number("steps_per_contact", 0, "steps", Reader::Positive);
          });
    table("open", {"delay", "gate", "speed", "direction"}, [&](Reader& r) {
      sc.open.delay = r.number("delay", 0, "s", Reader::NonNegative);
      sc.open.slide = r.text("gate", "instant", {"instant", "slide"}) == "slide";
      sc.open.speed = r.number("speed", 0.5, "m/s", Reader::Positive);
      sc.open.direction =
          r.text("direction", "x", {"x", "y"}) == "x" ? Vec3::UnitX() : Vec3::UnitY();
      if (!sc.open.slide && (r.has("speed") || r.has("direction")))
        r.fail(r.has("speed") ? "speed" : "direction", "applies to gate = \"slide\" only");
    });
    table("discharge", {"max_time", "blocked_after", "exit_depth", "orifice"}, [&](Reader& r) {
      sc.discharge.max_time = r.number("max_time", 10, "s", Reader::Positive);
      sc.discharge.blocked_after = r.number("blocked_after", 1, "s", Reader::Positive);
      sc.discharge.exit_depth = r.number("exit_depth", 0.05, "m", Reader::Positive);
      if (r.has("orifice")) {
        if (sc.hopper.enabled) r.fail("orifice", "the [hopper] gives the orifice; drop this key");
        sc.discharge.orifice =
            r.number("orifice", 0, "m (the round opening's diameter)", Reader::Positive);
      }
    });
    table("run", {"duration"},
          [&](Reader& r) { sc.run.duration = r.number("duration", 1, "s", Reader::Positive); });
    table("output", {"snapshot_interval", "vtk", "curve_interval", "checkpoint_interval"},
          [&](Reader& r) {
            sc.output.snapshot_interval =
                r.number("snapshot_interval", 0, "s", Reader::NonNegative);
            sc.output.checkpoint_interval =
                r.number("checkpoint_interval", 600, "s of wall time (0: only when interrupted)",
                         Reader::NonNegative);
            sc.output.vtk = r.flag("vtk", true);
            sc.output.curve_interval = r.number("curve_interval", 0.01, "s", Reader::Positive);
          });
  }

  // [render]: frames and movies while running
  void render() {
    table("render",
          {"fps", "movie_fps", "camera", "color", "speed_max", "width", "height", "frames",
           "distance", "fov", "eye", "target", "half_height", "walls"},
          [&](Reader& r) {
            Scene::Render& v = sc.render;
            v.fps = r.number("fps", 0, "frames per simulated second", Reader::NonNegative);
            v.movie_fps = r.number("movie_fps", 25, "frames/s", Reader::Positive);
            v.camera = r.text("camera", "front", {"front", "orifice", "perspective"});
            const std::string color = r.text("color", "kind", {"kind", "speed", "spin"});
            v.color = color == "speed"  ? ColorMode::Speed
                      : color == "spin" ? ColorMode::Spin
                                        : ColorMode::Set;
            v.speed_max = r.number("speed_max", 1, "m/s", Reader::Positive);
            v.width = static_cast<int>(r.integer("width", 1280, 16, 8192));
            v.height = static_cast<int>(r.integer("height", 720, 16, 8192));
            if (v.width % 2 || v.height % 2 || v.width > 8192 || v.height > 8192)
              r.fail(
                  v.width % 2 || v.width > 8192 ? "width" : "height",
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
            v.walls = r.text("walls", "solid", {"solid", "cut", "transparent"});
          });
  }

  // [measure]: a calibration measurement
  void measure() {
    table("measure", {"type", "expected", "ramp_foot_x", "ramp_angle", "slide_onset"},
          [&](Reader& r) {
            sc.measure.type = r.text("type", "", {"rebound", "slide", "rollout", "repose"});
            if (sc.measure.type.empty())
              r.fail("type", "missing; expected \"rebound\", \"slide\", \"rollout\" or \"repose\"");
            sc.measure.expected = r.number("expected", -1, "(the input it should recover)");
            sc.measure.ramp_foot_x = r.number("ramp_foot_x", 0, "m");
            sc.measure.ramp_angle_deg = r.number("ramp_angle", 0, "deg", Reader::NonNegative);
            sc.measure.slide_onset = r.number("slide_onset", 1e-5, "m", Reader::Positive);
            if (sc.measure.type == "repose" && !sc.hopper.enabled)
              r.fail("type", "\"repose\" measures the heaps in a [hopper]");
          });
  }

  const toml::table& root;
  long total_ = 0;          // particles in the sets read so far
  const std::string& f;     // the file, for messages
  const std::string& path;  // the same file, for its name
  Scene& sc;
  std::set<std::string> materialNames;
  std::error_code ec;
};

}  // namespace

void readTables(const toml::table& root, const std::string& file, Scene& scene) {
  TableReader(root, file, scene).readAll();
}

}  // namespace facet::scene_detail
