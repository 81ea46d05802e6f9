// grains.Scene: libdem's scene files run from Python (docs/python.md). Kept in its own file
// (the only one that includes libdem) so that a move of libdem's headers touches nothing else.
//
// Stepping: Simulation::run runs to the end of the last stage. drive() below runs one stage
// at a time (the later stages are moved out of Simulation::stages meanwhile; effects are
// owned by pointer, so nothing that refers to them moves) and pauses inside a stage with
// run()'s stop_requested flag, set by the observer. The stage_ended("interrupted") that a
// pause gives and the stage_started of the next call are not passed on to the run's
// outputs, so a run made of pauses writes the same files as one uninterrupted run. A pause
// that falls on a stage's last step lets the stage end instead (its end is written, and
// stage_index names the next stage).
#include <omp.h>

#include <chrono>
#include <optional>

#include "common.h"
#include "grains/checkpoint/checkpoint.h"
#include "grains/dem/bed.h"
#include "grains/demio/run_output.h"
#include "grains/scene/scene.h"

namespace grains::py_bind {
namespace {

using Clock = std::chrono::steady_clock;

// A Python value as TOML text for a --set override.
std::string toml_value(const py::handle& v, const std::string& key) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::float_>(v)) return py::repr(v).cast<std::string>();
  if (py::isinstance<py::str>(v))
    return py::module_::import("json").attr("dumps")(v).cast<std::string>();  // a TOML basic string
  if (py::isinstance<py::dict>(v)) {
    std::string t = "{";
    bool first = true;
    for (const auto& [k, x] : v.cast<py::dict>()) {
      t += (first ? "" : ", ") + py::module_::import("json").attr("dumps")(py::str(k)).cast<std::string>() + " = " +
           toml_value(x, key);
      first = false;
    }
    return t + "}";
  }
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    std::string t = "[";
    bool first = true;
    for (const py::handle x : v) t += (first ? "" : ", ") + toml_value(x, key), first = false;
    return t + "]";
  }
  throw py::type_error("set[\"" + key + "\"]: a " + py::str(v.get_type().attr("__name__")).cast<std::string>() +
                       " has no TOML form (use bool, int, float, str, list or dict)");
}

class PyScene {
 public:
  dem::Scene scene;
  std::unique_ptr<dem::RunOutput> out;
  std::vector<std::string> notes;  // from resuming a checkpoint
  bool paused = false;             // the last run stopped in the middle of a stage
  bool running = false;

  PyScene(const Path& path, const py::object& set, const py::object& out_dir, const py::object& resume,
          const std::string& numerics, bool progress) {
    if (numerics != "run" && numerics != "scene")
      throw py::value_error("numerics \"" + numerics + "\": expected run or scene");
    std::vector<std::string> overrides;
    if (!set.is_none())
      for (const auto& [k, v] : set.cast<py::dict>()) {
        const std::string key = py::str(k).cast<std::string>();
        overrides.push_back(key + "=" + toml_value(v, key));
      }
    const std::string checkpoint = resume.is_none() ? std::string() : resume.cast<Path>().string();
    std::string record;
    {
      py::gil_scoped_release release;
      scene = dem::load_scene(path.string(), overrides);
      if (!checkpoint.empty())
        dem::load_checkpoint(checkpoint, scene.sim, scene.hash, &record, &notes,
                             numerics == "scene" ? dem::ResumeNumerics::Scene : dem::ResumeNumerics::Run);
    }
    if (!out_dir.is_none())
      out = std::make_unique<dem::RunOutput>(scene, out_dir.cast<Path>().string(), !checkpoint.empty(),
                                             progress && scene.output.progress, record);
  }

  dem::World& world() { return scene.sim.world; }
};

// Forwards to the run's outputs (if any), pauses after `limit` steps, calls the Python
// callback every `every` steps and looks for Ctrl-C (and the callback's exceptions).
class Driver : public dem::Observer {
 public:
  Driver(PyScene& s, py::object self, py::object callback, std::int64_t every, std::int64_t limit)
      : s_(s), self_(std::move(self)), callback_(std::move(callback)), every_(every), limit_(limit) {}
  std::optional<py::error_already_set> error;
  bool interrupted = false;  // Ctrl-C or an exception: the run stopped on Python's request
  bool halt = false;         // stop after this step (limit, callback's False, interrupted)

  void stage_started(const dem::World& w, const dem::Stage& st, int i) override {
    if (s_.paused) {  // the same stage goes on: its start was passed on already
      s_.paused = false;
      return;
    }
    if (s_.out) s_.out->stage_started(w, st, i);
  }
  void stepped(const dem::World& w, const dem::Stage& st, int i, std::int64_t k) override {
    if (s_.out) s_.out->stepped(w, st, i, k);
    ++steps_;
    if (limit_ >= 0 && steps_ >= limit_) halt = true;
    const bool call = !callback_.is_none() && every_ > 0 && w.step_count % every_ == 0;
    const auto now = Clock::now();
    if (call || now - last_check_ > std::chrono::milliseconds(50)) {
      last_check_ = now;
      py::gil_scoped_acquire acquire;
      try {
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        if (call && callback_(self_).is(py::bool_(false))) halt = true;
      } catch (py::error_already_set& e) {
        error.emplace(std::move(e));
        interrupted = halt = true;
      }
    }
    // Pause inside the stage; on its last step the stage ends by itself (and drive stops).
    if (halt && s_.scene.sim.should_stop(i).empty()) s_.scene.sim.stop_requested = true;
  }
  void stage_ended(const dem::World& w, const dem::Stage& st, int i, const std::string& why) override {
    if (why == "interrupted") {
      s_.paused = true;
      return;
    }
    if (s_.out) s_.out->stage_ended(w, st, i, why);
  }

 private:
  PyScene& s_;
  py::object self_, callback_;
  std::int64_t every_, limit_, steps_ = 0;
  Clock::time_point last_check_ = Clock::now();
};

// Runs with the GIL released: to the end (limit < 0, !one_stage), `limit` steps, or to the
// end of the current stage.
void drive(py::object self, const py::object& callback, std::int64_t every, std::int64_t limit, bool one_stage) {
  PyScene& s = self.cast<PyScene&>();
  if (s.running) throw std::runtime_error("the scene is running already (in another thread or from its callback)");
  if (every < 1) throw py::value_error("every must be >= 1");
  if (!callback.is_none() && !PyCallable_Check(callback.ptr())) throw py::type_error("callback must be callable");
  dem::Simulation& sim = s.scene.sim;
  if (sim.stage_index >= static_cast<int>(sim.stages.size()) || limit == 0) return;
  Driver d(s, self, callback, every, limit);
  s.running = true;
  try {
    py::gil_scoped_release release;
    while (sim.stage_index < static_cast<int>(sim.stages.size())) {
      const auto cut = sim.stages.begin() + sim.stage_index + 1;
      std::vector<dem::Stage> later(std::make_move_iterator(cut), std::make_move_iterator(sim.stages.end()));
      sim.stages.erase(cut, sim.stages.end());
      struct Restore {
        dem::Simulation& sim;
        std::vector<dem::Stage>& later;
        ~Restore() {
          for (auto& st : later) sim.stages.push_back(std::move(st));
          sim.stop_requested = false;
        }
      } restore{sim, later};
      sim.run(&d);
      if (d.halt || one_stage) break;
    }
  } catch (...) {
    s.running = false;
    throw;
  }
  s.running = false;
  if (d.interrupted) {
    // As `grains run` on SIGINT: a checkpoint to resume from (the Scene can also go on). A
    // stop on a stage's last step ended the stage, whose end wrote one already.
    if (s.out && s.paused) {
      py::gil_scoped_release release;
      s.out->checkpoint(sim);
    }
    throw std::move(*d.error);
  }
}

// A NumPy view of a column of the particle (or pair) store: no copy, alive as long as the
// Scene, read-only unless `writeable`.
template <class T>
py::array view(const py::object& owner, T* data, std::size_t n, std::vector<py::ssize_t> tail, bool writeable) {
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(n)};
  shape.insert(shape.end(), tail.begin(), tail.end());
  py::array a;
  if constexpr (std::is_same_v<T, Vec3> || std::is_same_v<T, const Vec3>)
    a = py::array_t<double>(shape, reinterpret_cast<const double*>(data), owner);
  else if constexpr (std::is_same_v<T, Quat> || std::is_same_v<T, const Quat>)
    a = py::array_t<double>(shape, reinterpret_cast<const double*>(data), owner);
  else if constexpr (std::is_same_v<T, Mat3> || std::is_same_v<T, const Mat3>)
    // Eigen stores column-major: strides make rotations[k][r][c] the matrix's (r, c).
    a = py::array_t<double>(shape, {py::ssize_t(sizeof(Mat3)), py::ssize_t(sizeof(double)), py::ssize_t(3 * sizeof(double))},
                            reinterpret_cast<const double*>(data), owner);
  else
    a = py::array_t<std::remove_const_t<T>>(shape, data, owner);
  if (!writeable) a.attr("flags").attr("writeable") = false;
  return a;
}

}  // namespace

void bind_dem(py::module_& m) {
  m.def("set_threads", [](int n) {
        if (n < 1) throw py::value_error("threads " + std::to_string(n) + ": must be >= 1");
        omp_set_num_threads(n);
      }, py::arg("n"), "OpenMP threads of simulations and batch fits (`grains run --threads`).");
  m.def("get_threads", [] { return omp_get_max_threads(); });

  py::class_<PyScene> c(m, "Scene", R"doc(
A DEM scene file (docs/scene.md) loaded and ready to run: grains.Scene(path, set={...},
out=None, resume=None, numerics="run", progress=False).

set: --set style overrides {"particles[0].count": 30, "stages[1].stop.steps": 200, ...}
(bool, int, float, str, list and dict values, written as TOML). out: a run folder to write
what `grains run -o OUT` writes (series.csv, coordination.csv, log.txt, checkpoints, VTK);
None writes nothing. resume: a checkpoint of this scene to continue from (bit-identically);
numerics: whose numerical options a resumed run takes ("run": the checkpoint's, "scene").
Raises grains.SceneError / grains.CheckpointError with the CLI's messages.

run(), run_stage() and step(n) release the GIL; callback(scene) is called every `every`
steps with the GIL held and may read the views below (returning False pauses the run).
Ctrl-C (KeyboardInterrupt) stops after the current step; with `out` a checkpoint is written
first, as `grains run` does. A paused or interrupted Scene continues where it stopped.

Views (NumPy arrays without copies, read-only unless said): positions, velocities
(writeable), angular_velocities (writeable), forces, torques, orientations, rotations, ids,
masses, radii, and contacts. They are valid until the next step: a spatial re-sort (every
`sort_every` neighbour-list rebuilds) and a neighbour-list rebuild replace the buffers
behind them, after which an old view shows freed memory (garbage, or a crash for large
scenes). Take them anew in each callback (cheap) and copy (np.array(v), or
scene.snapshot()) what must be kept. Particle order changes with a re-sort:
`ids` gives each row's stable particle id.
)doc");
  c.def(py::init<const Path&, const py::object&, const py::object&, const py::object&, const std::string&, bool>(),
        py::arg("path"), py::kw_only(), py::arg("set") = py::none(), py::arg("out") = py::none(),
        py::arg("resume") = py::none(), py::arg("numerics") = "run", py::arg("progress") = false)
      .def("run", [](py::object self, const py::object& cb, std::int64_t every) { drive(self, cb, every, -1, false); },
           py::arg("callback") = py::none(), py::arg("every") = 1,
           "Runs to the end of the last stage (from wherever the scene stands).")
      .def("run_stage", [](py::object self, const py::object& cb, std::int64_t every) { drive(self, cb, every, -1, true); },
           py::arg("callback") = py::none(), py::arg("every") = 1,
           "Runs the current stage to its end (stage_index then names the next one).")
      .def("step", [](py::object self, std::int64_t n, const py::object& cb, std::int64_t every) {
            if (n < 0) throw py::value_error("n must be >= 0");
            drive(self, cb, every, n, false);
          }, py::arg("n") = 1, py::arg("callback") = py::none(), py::arg("every") = 1,
          "Runs n steps (across stage ends; fewer if the last stage ends first).")
      .def("checkpoint", [](PyScene& s, const std::optional<Path>& path) {
            py::gil_scoped_release release;
            if (!path) {
              if (!s.out) throw py::value_error("checkpoint(): no run folder (give out= or a path)");
              s.out->checkpoint(s.scene.sim);
            } else {
              dem::save_checkpoint(path->string(), s.scene.sim, s.scene.hash);
            }
          }, py::arg("path") = py::none(),
          "Writes a checkpoint: into the run folder (path None, with the outputs record resume= needs to cut the "
          "series back), or to `path`.")
      .def_property_readonly("finished", [](const PyScene& s) {
            return s.scene.sim.stage_index >= static_cast<int>(s.scene.sim.stages.size());
          })
      .def_property_readonly("time", [](PyScene& s) { return s.world().time; })
      .def_property_readonly("step_count", [](PyScene& s) { return s.world().step_count; })
      .def_property_readonly("dt", [](PyScene& s) { return s.world().opt.dt; })
      .def_property_readonly("critical_dt", [](const PyScene& s) { return s.scene.critical_dt; })
      .def_property_readonly("stage_index", [](const PyScene& s) { return s.scene.sim.stage_index; })
      .def_property_readonly("stage_step", [](const PyScene& s) { return s.scene.sim.stage_step; })
      .def_property_readonly("stage_names", [](const PyScene& s) {
            std::vector<std::string> n;
            for (const auto& st : s.scene.sim.stages) n.push_back(st.name);
            return n;
          })
      .def_property_readonly("warnings", [](const PyScene& s) { return s.scene.warnings; })
      .def_property_readonly("notes", [](const PyScene& s) { return s.notes; }, "What resuming said (numerics).")
      .def_property_readonly("out", [](const PyScene& s) -> py::object {
            return s.out ? py::object(py::str(s.out->dir())) : py::object(py::none());
          })
      .def_property_readonly("hash", [](const PyScene& s) { return s.scene.hash; })
      .def_property_readonly("n_particles", [](PyScene& s) { return s.world().particles().size(); })
      .def_property_readonly("kinetic_energy", [](PyScene& s) {
            return s.world().kinetic_translational() + s.world().kinetic_rotational();
          })
      .def_property_readonly("mean_coordination", [](PyScene& s) { return s.world().mean_coordination(); })
      .def_property_readonly("void_ratio", [](PyScene& s) { return s.world().void_ratio(); }, "The container's (box, else domain).")
      .def_property_readonly("bed_void_ratio", [](PyScene& s) { return dem::bed_measure(s.world()).void_ratio; },
                             "The bed's, below its free surface (docs/scene.md, series.csv).")
      .def_property_readonly("bed_surface", [](PyScene& s) { return dem::bed_measure(s.world()).surface; },
                             "Height of the bed's free surface (z).")
      .def_property_readonly("coordination", [](PyScene& s) {
            const auto z = s.world().coordination();
            return py::array_t<int>(static_cast<py::ssize_t>(z.size()), z.data());
          }, "Contacts per particle (a new array).")
      .def_property_readonly("positions", [](py::object self) {
            auto& p = self.cast<PyScene&>().world().particles();
            return view(self, p.x.data(), p.size(), {3}, false);
          }, "(N, 3) mass-centre positions (view, read-only: the neighbour list relies on them).")
      .def_property_readonly("velocities", [](py::object self) {
            auto& p = self.cast<PyScene&>().world().particles();
            return view(self, p.v.data(), p.size(), {3}, true);
          }, "(N, 3) velocities (view, writeable: a change acts from the next step).")
      .def_property_readonly("angular_velocities", [](py::object self) {
            auto& p = self.cast<PyScene&>().world().particles();
            return view(self, p.omega.data(), p.size(), {3}, true);
          }, "(N, 3) angular velocities, world frame (view, writeable).")
      .def_property_readonly("forces", [](py::object self) {
            auto& p = self.cast<PyScene&>().world().particles();
            return view(self, p.f.data(), p.size(), {3}, false);
          }, "(N, 3) total forces of the last force evaluation (view, read-only).")
      .def_property_readonly("torques", [](py::object self) {
            auto& p = self.cast<PyScene&>().world().particles();
            return view(self, p.t.data(), p.size(), {3}, false);
          }, "(N, 3) torques, world frame (view, read-only).")
      .def_property_readonly("orientations", [](py::object self) {
            auto& p = self.cast<PyScene&>().world().particles();
            return view(self, p.q.data(), p.size(), {4}, false);
          }, "(N, 4) unit quaternions world <- principal frame, in STORAGE order [x, y, z, w] (Eigen's; "
             "the rest of the module writes [w, x, y, z]) (view, read-only).")
      .def_property_readonly("rotations", [](py::object self) {
            auto& p = self.cast<PyScene&>().world().particles();
            return view(self, p.rot.data(), p.size(), {3, 3}, false);
          }, "(N, 3, 3) world <- shape rotation matrices (view, read-only; refreshed after each drift, for "
             "non-spherical grains only).")
      .def_property_readonly("ids", [](py::object self) {
            auto& p = self.cast<PyScene&>().world().particles();
            return view(self, p.id.data(), p.size(), {}, false);
          }, "(N,) stable particle ids (row order changes with spatial re-sorts).")
      .def_property_readonly("masses", [](py::object self) {
            auto& p = self.cast<PyScene&>().world().particles();
            return view(self, p.mass.data(), p.size(), {}, false);
          })
      .def_property_readonly("radii", [](py::object self) {
            auto& p = self.cast<PyScene&>().world().particles();
            return view(self, p.radius.data(), p.size(), {}, false);
          }, "(N,) bounding radii about the mass centres (view, read-only).")
      .def_property_readonly("contacts", [](py::object self) {
            auto& pr = self.cast<PyScene&>().world().pairs();
            const std::size_t n = pr.size();
            py::dict d;
            d["i"] = view(self, pr.i.data(), n, {}, false);
            d["j"] = view(self, pr.j.data(), n, {}, false);
            d["touching"] = view(self, pr.touching.data(), n, {}, false);
            d["force"] = view(self, pr.force.data(), pr.force.size(), {3}, false);
            d["normal"] = view(self, pr.normal.data(), pr.normal.size(), {3}, false);
            d["point"] = view(self, pr.point.data(), pr.point.size(), {3}, false);
            d["depth"] = view(self, pr.depth.data(), pr.depth.size(), {}, false);
            d["fn"] = view(self, pr.fn.data(), pr.fn.size(), {}, false);
            return d;
          }, R"doc(
The neighbour pairs (views, read-only): i, j (uint32 row indices into the particle arrays;
ids[i] for stable ids), touching (uint8, 1 for a contact), force (on j; -force on i), normal
(i -> j), point, depth, fn. Pairs that do not touch are in the list too: select with
contacts["touching"] == 1. Replaced at every neighbour-list rebuild.
)doc")
      .def("__repr__", [](PyScene& s) {
        return "<grains.Scene " + s.scene.path + ": " + std::to_string(s.world().particles().size()) + " particles, stage " +
               std::to_string(s.scene.sim.stage_index) + "/" + std::to_string(s.scene.sim.stages.size()) + ", step " +
               std::to_string(s.world().step_count) + ">";
      });
}

}  // namespace grains::py_bind
