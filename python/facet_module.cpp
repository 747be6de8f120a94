// The Python module `facet` (its compiled part, facet._facet): a thin binding over the run
// (run/runner.h). A run is described as on the command line: a scene file and `--set`
// overrides; the physics stays in C++, the arrays are copies of the state. Units: SI.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "core/simulator.h"
#include "run/runner.h"
#include "run/summary.h"

namespace py = pybind11;

namespace facet {
namespace {

// One array of n rows of 3 (or 4) numbers, copied from the state.
py::array_t<double> rows(const std::vector<Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) m(static_cast<py::ssize_t>(i), k) = v[i][k];
  return a;
}

template <class T>
py::array_t<T> column(const std::vector<T>& v) {
  py::array_t<T> a(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

py::object jsonToDict(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

class PyRun {
 public:
  PyRun(const std::string& scene, const std::vector<std::string>& set, const std::string& out,
        const std::string& start_from, bool quiet) {
    scene_ = loadScene(scene, set);
    buildScene(scene_, built_);
    checkFit(scene_, built_);
    opt_.out_dir = out;
    opt_.from = start_from;
    // No checkpoints: the module has no resume (a script drives its own stages and steps;
    // `facet run --resume` continues a command-line run).
    opt_.checkpoints = false;
    opt_.log = quiet ? nullptr : &std::cerr;
    run_ = std::make_unique<Run>(scene_, built_, opt_);
  }

  std::vector<std::string> stagesLeft() const {
    std::vector<std::string> names;
    for (StageKind s : run_->stagesLeft()) names.push_back(stageName(s));
    return names;
  }
  bool runStage(const std::string& name) {
    const auto left = run_->stagesLeft();
    if (left.empty()) throw std::runtime_error("run_stage: every stage of the scene has run");
    if (!name.empty() && name != stageName(left.front()))
      throw std::runtime_error("run_stage('" + name + "'): the next stage of the scene is '" +
                               stageName(left.front()) + "'");
    py::gil_scoped_release unlocked;
    return run_->runNextStage();
  }
  bool runAll() {
    py::gil_scoped_release unlocked;
    while (run_->runNextStage()) {
    }
    return false;
  }
  bool advance(long steps) {
    if (steps < 0) throw std::runtime_error("step(" + std::to_string(steps) + "): expected >= 0");
    py::gil_scoped_release unlocked;
    return run_->advance(steps);
  }
  py::object finish() { return jsonToDict(summaryJson(scene_, run_->finish())); }
  py::object summary() const { return jsonToDict(summaryJson(scene_, run_->result())); }

  const State& state() const { return run_->simulator().state(); }
  const Simulator& sim() const { return run_->simulator(); }
  py::array_t<double> orientations() const {
    const auto& q = state().q;
    py::array_t<double> a({static_cast<py::ssize_t>(q.size()), py::ssize_t{4}});
    auto m = a.mutable_unchecked<2>();
    for (size_t i = 0; i < q.size(); ++i) {
      const auto r = static_cast<py::ssize_t>(i);
      m(r, 0) = q[i].w(), m(r, 1) = q[i].x(), m(r, 2) = q[i].y(), m(r, 3) = q[i].z();
    }
    return a;
  }
  py::array_t<uint8_t> active() const { return column(state().active); }
  py::dict contacts() const {
    const auto& pairs = sim().contactPairs();
    const auto& pts = sim().contactPoints();
    std::vector<int> a, b, first, count, pair_of;
    for (size_t k = 0; k < pairs.size(); ++k) {
      a.push_back(pairs[k].a), b.push_back(pairs[k].b);
      first.push_back(pairs[k].first), count.push_back(pairs[k].count);
    }
    std::vector<Vec3> point, normal;
    std::vector<double> depth;
    for (const ContactPoint& p : pts)
      point.push_back(p.point), normal.push_back(p.normal), depth.push_back(p.depth);
    pair_of.assign(pts.size(), -1);
    for (size_t k = 0; k < pairs.size(); ++k)
      for (int j = 0; j < pairs[k].count; ++j)
        pair_of[static_cast<size_t>(pairs[k].first + j)] = static_cast<int>(k);
    std::vector<double> fn = sim().pairNormalForces(), ft = sim().pairTangentialForces();
    fn.resize(pairs.size()), ft.resize(pairs.size());
    py::dict d;
    d["a"] = column(a), d["b"] = column(b);
    d["normal_force"] = column(fn), d["tangential_force"] = column(ft);
    d["first"] = column(first), d["count"] = column(count);
    d["point"] = rows(point), d["normal"] = rows(normal), d["depth"] = column(depth);
    d["pair"] = column(pair_of);
    return d;
  }
  py::array_t<int> particles() const { return column(built_.particles); }
  py::array_t<int> setOf() const { return column(built_.set_of); }
  std::vector<std::string> setNames() const {
    std::vector<std::string> names;
    for (const auto& p : scene_.particles) names.push_back(p.name);
    return names;
  }
  void writeSnapshot(const std::string& path) const { run_->writeSnapshot(path); }
  std::string describe() const { return describeScene(scene_, built_); }
  double dt() const { return built_.model.options.dt; }
  double totalMass() const { return built_.total_mass; }
  bool ended() const { return run_->ended(); }

 private:
  Scene scene_;
  BuiltScene built_;
  RunOptions opt_;
  std::unique_ptr<Run> run_;
};

}  // namespace
}  // namespace facet

PYBIND11_MODULE(_facet, m) {
  using facet::PyRun;
  m.doc() = "facet's compiled core (use the package: import facet)";
  py::register_exception<facet::SceneError>(m, "SceneError", PyExc_ValueError);
  py::class_<PyRun>(m, "Run")
      .def(py::init<const std::string&, const std::vector<std::string>&, const std::string&,
                    const std::string&, bool>(),
           py::arg("scene"), py::arg("set") = std::vector<std::string>{}, py::arg("out") = "",
           py::arg("start_from") = "", py::arg("quiet") = true)
      .def_property_readonly("stages_left", &PyRun::stagesLeft)
      .def("run_stage", &PyRun::runStage, py::arg("name") = "")
      .def("run", &PyRun::runAll)
      .def("step", &PyRun::advance, py::arg("steps") = 1)
      .def("finish", &PyRun::finish)
      .def("summary", &PyRun::summary)
      .def_property_readonly("ended", &PyRun::ended)
      .def_property_readonly("time", [](const PyRun& r) { return r.state().time; })
      .def_property_readonly("steps", [](const PyRun& r) { return r.state().step; })
      .def_property_readonly("dt", &PyRun::dt)
      .def_property_readonly("total_mass", &PyRun::totalMass)
      .def_property_readonly("positions", [](const PyRun& r) { return facet::rows(r.state().x); })
      .def_property_readonly("orientations", &PyRun::orientations)
      .def_property_readonly("velocities", [](const PyRun& r) { return facet::rows(r.state().v); })
      .def_property_readonly("spins", [](const PyRun& r) { return facet::rows(r.state().w); })
      .def_property_readonly("forces", [](const PyRun& r) { return facet::rows(r.state().f); })
      .def_property_readonly("torques", [](const PyRun& r) { return facet::rows(r.state().tau); })
      .def_property_readonly("active", &PyRun::active)
      .def_property_readonly("particles", &PyRun::particles)
      .def_property_readonly("set_of", &PyRun::setOf)
      .def_property_readonly("set_names", &PyRun::setNames)
      .def("contacts", &PyRun::contacts)
      .def("kinetic_energy", [](const PyRun& r) { return r.sim().kineticEnergy(); })
      .def("potential_energy", [](const PyRun& r) { return r.sim().potentialEnergy(); })
      .def("write_snapshot", &PyRun::writeSnapshot, py::arg("path"))
      .def("describe", &PyRun::describe);
}
