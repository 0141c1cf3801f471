// The Python module slamlab._slamlab: the same scenario loader, simulation, run loop,
// metrics, writers and renderers as the slamlab command, bound through the estimator
// registry (every estimator is made by name, none is bound by class). python/slamlab/
// __init__.py re-exports it with the docstrings the stubs (.pyi) repeat.

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "app/commands.hpp"
#include "app/outputs.hpp"
#include "app/scenario_setup.hpp"
#include "core/estimator.hpp"
#include "core/estimator_registry.hpp"
#include "io/input_checks.hpp"
#include "metrics/alignment.hpp"
#include "metrics/chi_square.hpp"
#include "metrics/metrics.hpp"
#include "record/run_loop.hpp"
#include "replay/input_error.hpp"
#include "replay/mrclam.hpp"
#include "replay/replay.hpp"
#include "results/record_io.hpp"
#include "results/replay_results.hpp"
#include "results/results.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_filters.hpp"
#include "sim/simulation.hpp"

namespace py = pybind11;

namespace slamlab {
namespace {

// The arrays below are views of the record's own vectors: these layouts make a
// std::vector<Pose2> an (N, 3) array of doubles, and so on.
static_assert(sizeof(Pose2) == 3 * sizeof(double));
static_assert(sizeof(Eigen::Matrix3d) == 9 * sizeof(double));
static_assert(sizeof(Control) == 2 * sizeof(double));
static_assert(sizeof(Eigen::Vector2d) == 2 * sizeof(double));
static_assert(sizeof(TruthSample) == 4 * sizeof(double));
static_assert(sizeof(ControlEvent) == 3 * sizeof(double));

constexpr auto kD = static_cast<py::ssize_t>(sizeof(double));

// What a Result holds: the record and its scores, shared by every array viewing them.
struct RunData {
  RunRecord record;
  std::vector<FilterMetrics> metrics;
  std::vector<ReplayScores> replay_scores;  // a replay's (aligned scores); empty for a run
  bool replay = false;
  std::string metrics_json;  // metrics.json, as the command writes it
  // From the scenario, for render().
  int width_px = 1280, height_px = 720;
  double ellipse_sigma = 3.0, ellipse_magnification = 1.0;
  bool view3d = false;
};
using Data = std::shared_ptr<const RunData>;

// A capsule owning a reference to `owner`: the base of a view, so the data outlive the array.
template <typename T>
py::capsule keep_alive(const std::shared_ptr<T>& owner) {
  auto* keep = new std::shared_ptr<T>(owner);
  return py::capsule(keep, [](void* p) { delete static_cast<std::shared_ptr<T>*>(p); });
}

// A read-only numpy view of memory owned by `owner`.
template <typename Scalar, typename T>
py::array view(const std::shared_ptr<T>& owner, const Scalar* data, std::vector<py::ssize_t> shape,
               std::vector<py::ssize_t> strides) {
  bool empty = false;
  for (py::ssize_t n : shape) empty = empty || n == 0;
  if (empty || data == nullptr) return py::array_t<Scalar>(shape);  // nothing to share
  py::array_t<Scalar> a(shape, strides, data, keep_alive(owner));
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array poses_view(const Data& d, const std::vector<Pose2>& poses) {
  return view<double>(d, poses.empty() ? nullptr : poses.front().data(),
                      {static_cast<py::ssize_t>(poses.size()), 3}, {3 * kD, kD});
}

py::array covariances_view(const Data& d, const std::vector<Eigen::Matrix3d>& covs) {
  // Eigen is column-major: element (i, j) of step k is at k*9 + j*3 + i.
  return view<double>(d, covs.empty() ? nullptr : covs.front().data(),
                      {static_cast<py::ssize_t>(covs.size()), 3, 3}, {9 * kD, kD, 3 * kD});
}

template <typename Scalar>
py::array vector_view(const Data& d, const std::vector<Scalar>& v) {
  return view<Scalar>(d, v.empty() ? nullptr : v.data(), {static_cast<py::ssize_t>(v.size())},
                      {static_cast<py::ssize_t>(sizeof(Scalar))});
}

py::array landmarks_array(const std::vector<Landmark>& landmarks) {
  py::array_t<double> a({static_cast<py::ssize_t>(landmarks.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    const auto r = static_cast<py::ssize_t>(i);
    m(r, 0) = landmarks[i].id;
    m(r, 1) = landmarks[i].x_m;
    m(r, 2) = landmarks[i].y_m;
  }
  return a;
}

py::array scan_array(const Scan& scan) {
  py::array_t<double> a({static_cast<py::ssize_t>(scan.size()), py::ssize_t{4}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const auto r = static_cast<py::ssize_t>(i);
    m(r, 0) = scan[i].landmark_id;
    m(r, 1) = scan[i].range_m;
    m(r, 2) = scan[i].bearing_rad;
    m(r, 3) = scan[i].signature;
  }
  return a;
}

// An integer stored in a float column (ids, signatures): refused unless exact.
int integer_of(double v, const char* what, py::ssize_t row) {
  if (!std::isfinite(v) || v != std::floor(v) || std::fabs(v) > 2147483647.0) {
    throw py::value_error(std::string("sightings[") + std::to_string(row) + "]: " + what +
                          ": expected an integer, found " + format_double(v));
  }
  return static_cast<int>(v);
}

// Sightings from Python: an (K, 3) or (K, 4) array-like of (id, range_m, bearing_rad
// [, signature]).
Scan scan_from(const py::object& sightings) {
  const py::array_t<double, py::array::c_style | py::array::forcecast> a =
      py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(sightings);
  if (!a) throw py::value_error("sightings: expected an array-like of numbers");
  if (a.size() == 0) return {};
  if (a.ndim() != 2 || (a.shape(1) != 3 && a.shape(1) != 4)) {
    throw py::value_error(
        "sightings: expected shape (K, 3) or (K, 4): rows (id, range_m, bearing_rad[, "
        "signature])");
  }
  const auto m = a.unchecked<2>();
  Scan scan;
  for (py::ssize_t r = 0; r < a.shape(0); ++r) {
    Sighting s;
    s.landmark_id = integer_of(m(r, 0), "id", r);
    s.range_m = m(r, 1);
    s.bearing_rad = m(r, 2);
    if (!std::isfinite(s.range_m) || !std::isfinite(s.bearing_rad)) {
      throw py::value_error("sightings[" + std::to_string(r) +
                            "]: expected a finite range and bearing");
    }
    if (a.shape(1) == 4) s.signature = integer_of(m(r, 3), "signature", r);
    scan.push_back(s);
  }
  return scan;
}

std::vector<Landmark> landmarks_from(const py::object& rows) {
  std::vector<Landmark> out;
  if (rows.is_none()) return out;
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(rows);
  if (!a) throw py::value_error("known_map: expected an array-like of numbers");
  if (a.size() == 0) return out;
  if (a.ndim() != 2 || (a.shape(1) != 3 && a.shape(1) != 4)) {
    throw py::value_error(
        "known_map: expected shape (L, 3) or (L, 4): rows (id, x_m, y_m[, "
        "signature])");
  }
  const auto m = a.unchecked<2>();
  for (py::ssize_t r = 0; r < a.shape(0); ++r) {
    Landmark l;
    l.id = integer_of(m(r, 0), "id", r);
    l.x_m = m(r, 1);
    l.y_m = m(r, 2);
    if (a.shape(1) == 4) l.signature = integer_of(m(r, 3), "signature", r);
    out.push_back(l);
  }
  return out;
}

Problem problem_of(const std::string& mode, const char* key) {
  if (const std::optional<Problem> p = problem_from_name(mode)) return *p;
  throw py::value_error(std::string(key) + ": expected slam or localization, found '" + mode + "'");
}

AssociationMethod method_of(const std::string& name) {
  for (AssociationMethod m :
       {AssociationMethod::kKnown, AssociationMethod::kNearest, AssociationMethod::kJcbb}) {
    if (name == association_method_name(m)) return m;
  }
  throw py::value_error("association: expected known, nearest or jcbb, found '" + name + "'");
}

py::object json_loads(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

// ---- Scenario

struct PyScenario {
  Scenario s;
};

PyScenario scenario_from_text(const std::string& text, const std::string& label) {
  return PyScenario{parse_scenario(text, label)};
}

// ---- Results

struct Track {
  Data data;
  std::size_t index = 0;
  const FilterTrack& track() const { return data->record.filters[index]; }
  const FilterMetrics& metrics() const { return data->metrics[index]; }
};

py::dict landmark_table(const Track& t) {
  const std::vector<LandmarkError>& rows = t.metrics().landmarks;
  const auto n = static_cast<py::ssize_t>(rows.size());
  py::array_t<int> id(n), observations(n), first_seen(n);
  py::array_t<bool> mapped(n);
  py::array_t<double> true_x(n), true_y(n), est_x(n), est_y(n), error(n), std_x(n), std_y(n);
  const double nan = std::nan("");
  for (py::ssize_t i = 0; i < n; ++i) {
    const LandmarkError& e = rows[static_cast<std::size_t>(i)];
    id.mutable_at(i) = e.id;
    observations.mutable_at(i) = e.observations;
    first_seen.mutable_at(i) = e.first_seen_step;
    mapped.mutable_at(i) = e.mapped;
    true_x.mutable_at(i) = e.true_x_m;
    true_y.mutable_at(i) = e.true_y_m;
    est_x.mutable_at(i) = e.mapped ? e.est_x_m : nan;
    est_y.mutable_at(i) = e.mapped ? e.est_y_m : nan;
    error.mutable_at(i) = e.mapped ? e.error_m : nan;
    std_x.mutable_at(i) = e.mapped ? e.std_x_m : nan;
    std_y.mutable_at(i) = e.mapped ? e.std_y_m : nan;
  }
  py::dict d;
  d["id"] = id;
  d["true_x"] = true_x;
  d["true_y"] = true_y;
  d["mapped"] = mapped;
  d["est_x"] = est_x;
  d["est_y"] = est_y;
  d["error_m"] = error;
  d["std_x"] = std_x;
  d["std_y"] = std_y;
  d["observations"] = observations;
  d["first_seen_step"] = first_seen;
  return d;
}

py::dict final_map(const Track& t) {
  const FilterTrack& track = t.track();
  static const std::vector<LandmarkEstimate> kNone;
  const std::vector<LandmarkEstimate>& map =
      track.snapshots.empty() ? kNone : track.snapshots.back().landmarks;
  const auto n = static_cast<py::ssize_t>(map.size());
  py::array_t<int> id(n), observations(n);
  py::array_t<double> mean({n, py::ssize_t{2}}), cov({n, py::ssize_t{2}, py::ssize_t{2}});
  auto m = mean.mutable_unchecked<2>();
  auto c = cov.mutable_unchecked<3>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const LandmarkEstimate& e = map[static_cast<std::size_t>(i)];
    id.mutable_at(i) = e.id;
    observations.mutable_at(i) = e.observations;
    for (int r = 0; r < 2; ++r) {
      m(i, r) = e.mean_m(r);
      for (int k = 0; k < 2; ++k) c(i, r, k) = e.cov_m2(r, k);
    }
  }
  py::dict d;
  d["id"] = id;
  d["mean"] = mean;
  d["covariance"] = cov;
  d["observations"] = observations;
  d["first_seen_step"] = py::array_t<int>(py::cast(track.first_seen_step));
  return d;
}

struct Result {
  Data data;
};

std::shared_ptr<RunData> finish(RunRecord record, bool replay) {
  auto d = std::make_shared<RunData>();
  d->record = std::move(record);
  d->replay = replay;
  for (const FilterTrack& track : d->record.filters) {
    if (replay) {
      d->replay_scores.push_back(score_replay(d->record, track));
      d->metrics.push_back(d->replay_scores.back().metrics);
    } else {
      d->metrics.push_back(compute_metrics(d->record, track));
    }
  }
  d->metrics_json = replay ? replay_metrics_json(d->record, d->replay_scores)
                           : metrics_json(d->record, d->metrics);
  return d;
}

Result run(const PyScenario& scenario, const std::vector<std::string>& filters,
           const std::optional<std::uint64_t>& seed) {
  Scenario s = scenario.s;
  apply_overrides(&s, filters, seed, "filters");
  std::shared_ptr<RunData> d;
  {
    py::gil_scoped_release release;
    // As `slamlab run` does it, so the numbers are the same.
    int snapshot_every = 1;
    RunRecord record = simulate_and_estimate(s, s.render.every_steps, {}, &snapshot_every);
    std::string list;
    for (const std::string& f : s.filters) list += (list.empty() ? "" : ",") + f;
    record.command_line = "slamlab.run(" + s.source_path + ", filters=" + list +
                          ", seed=" + std::to_string(s.sim.seed) + ")";
    d = finish(std::move(record), false);
  }
  d->width_px = s.render.width_px;
  d->height_px = s.render.height_px;
  d->ellipse_sigma = s.render.ellipse_sigma;
  d->ellipse_magnification = s.render.ellipse_magnification;
  d->view3d = s.render.view3d;
  return Result{std::move(d)};
}

ProgressMode progress_of(const std::string& p) {
  if (p == "auto") return ProgressMode::kAuto;
  if (p == "always") return ProgressMode::kAlways;
  if (p == "never") return ProgressMode::kNever;
  throw py::value_error("progress: expected auto, always or never, found '" + p + "'");
}

void render(const Result& r, const std::string& out_dir, bool frames, int every, int jobs,
            const std::optional<bool>& view3d, const std::string& camera,
            const std::string& progress) {
  const RunData& d = *r.data;
  if (every < 0) throw py::value_error("every: expected a number >= 0 (0: the run's)");
  if (jobs < 1 || jobs > 256) throw py::value_error("jobs: expected 1 to 256");
  if (camera != "fixed" && camera != "follow") {
    throw py::value_error("camera: expected fixed or follow, found '" + camera + "'");
  }
  OutputOptions out;
  out.frames = frames;
  out.every_steps = every > 0 ? every : d.record.snapshot_every;
  if (frames) {
    check_frame_count(static_cast<std::uint64_t>(d.record.step_count()), out.every_steps, "every");
  }
  out.jobs = jobs;
  out.width_px = d.width_px;
  out.height_px = d.height_px;
  out.ellipse_sigma = d.ellipse_sigma;
  out.ellipse_magnification = d.ellipse_magnification;
  out.progress = progress_of(progress);
  out.view3d = view3d.value_or(d.view3d);
  out.camera = camera;
  py::gil_scoped_release release;
  OutputFolder folder(out_dir);
  if (d.replay) {
    write_replay_results(d.record, d.replay_scores, folder.staging());
    write_file_atomically((std::filesystem::path(folder.staging()) / "run.json").string(),
                          record_to_json(d.record));
    render_outputs(d.record, d.metrics, out, folder.staging());
  } else {
    write_run_outputs(d.record, d.metrics, out, folder.staging());
  }
  folder.commit();
}

// ---- Replay

struct Recording {
  std::shared_ptr<const ReplayInput> input;
};

Result replay(const Recording& rec, const std::string& mode,
              const std::vector<std::string>& filters, bool dead_reckoning, int every) {
  const Problem problem = problem_of(mode, "mode");
  if (every < 0) throw py::value_error("every: expected a number >= 0 (0: automatic)");
  ReplayOptions options = mrclam_replay_options(problem, mrclam_noise_defaults());
  if (!filters.empty()) options.filters = filters;
  for (const std::string& f : options.filters) {
    if (!find_estimator(f)) throw py::value_error("filters: unknown filter '" + f + "'");
  }
  options.dead_reckoning = dead_reckoning;
  std::shared_ptr<RunData> d;
  {
    py::gil_scoped_release release;
    // As `slamlab replay mrclam` does it (src/app/replay_command.cpp).
    constexpr long kAutomaticFrames = 200;
    const long events = static_cast<long>(rec.input->controls.size() + rec.input->sightings.size());
    RunLoopOptions loop;
    loop.estimators = options.estimators();
    loop.snapshot_every =
        every > 0
            ? every
            : static_cast<int>(std::max(1L, (events + kAutomaticFrames - 1) / kAutomaticFrames));
    RunRecord record = run_estimators(replay_inputs(*rec.input, options), loop);
    record.command_line = "slamlab.replay(" + rec.input->source_path + ", mode=" + mode + ")";
    d = finish(std::move(record), true);
  }
  return Result{std::move(d)};
}

// ---- Estimators

struct PyEstimator {
  std::unique_ptr<Estimator> e;
};

PyObject* g_estimator_error = nullptr;  // slamlab.EstimatorError, made at import

void check(const Status& status, const char* operation) {
  if (!status) {
    PyErr_SetString(g_estimator_error, (std::string(operation) + ": " + status.reason()).c_str());
    throw py::error_already_set();
  }
}

}  // namespace
}  // namespace slamlab

using namespace slamlab;

PYBIND11_MODULE(_slamlab, m) {
  m.doc() = "slamlab's compiled core; use the package slamlab, which re-exports it.";

  static py::exception<ScenarioError> scenario_error(m, "ScenarioError", PyExc_ValueError);
  scenario_error.doc() =
      "A bad scenario: the message names the file (or <dict>), the key as a JSON path, what "
      "was expected and what was found.";
  static py::exception<ReplayInputError> replay_error(m, "ReplayInputError", PyExc_ValueError);
  replay_error.doc() = "A missing or malformed dataset file: the message names the file and line.";
  static py::exception<Status> estimator_error(m, "EstimatorError", PyExc_RuntimeError);
  estimator_error.doc() =
      "A predict or update that failed numerically (e.g. a covariance no longer positive "
      "definite); the estimator is left as it was before the failed step's operation.";
  g_estimator_error = estimator_error.ptr();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ScenarioError& e) {
      PyErr_SetString(scenario_error.ptr(), e.what());
    } catch (const ReplayInputError& e) {
      PyErr_SetString(replay_error.ptr(), e.what());
    } catch (const UsageError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const std::invalid_argument& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  m.def("estimator_names", &estimator_names,
        "Every registered estimator's name, in the order `slamlab --help` lists them.");
  m.def(
      "estimator_info",
      [](const std::string& name) {
        const EstimatorInfo* info = find_estimator(name);
        if (!info) throw py::value_error("unknown estimator '" + name + "'");
        py::list problems;
        for (Problem p : info->problems) problems.append(problem_name(p));
        py::dict d;
        d["name"] = info->name;
        d["problems"] = problems;
        d["sample_based"] = info->sample_based;
        d["description"] = info->description;
        return d;
      },
      py::arg("name"),
      "The registry's entry of one estimator: {'name', 'problems', 'sample_based', "
      "'description'}.");

  m.def(
      "chi_square_quantile",
      [](double probability, double dof) {
        if (!(probability > 0.0 && probability < 1.0)) {
          throw py::value_error("probability: expected a number in (0, 1)");
        }
        if (!(dof > 0.0 && std::isfinite(dof))) throw py::value_error("dof: expected a number > 0");
        return chi_square_quantile(probability, dof);
      },
      py::arg("probability"), py::arg("dof"),
      "The chi-square quantile: x with P(X <= x) = probability for dof degrees of freedom "
      "(the bounds of the NEES and NIS bands; metrics/chi_square.hpp).");

  // ---- Scenario
  py::class_<PyScenario>(m, "Scenario",
                         "A scenario, read and checked as `slamlab validate` does (see "
                         "scenarios/README.md for the keys).")
      .def_static(
          "from_file", [](const std::string& path) { return PyScenario{load_scenario(path)}; },
          py::arg("path"),
          "Reads a scenario file. Raises ScenarioError (a ValueError) naming the file and the "
          "key, with the message `slamlab validate` prints.")
      .def_static("from_json", &scenario_from_text, py::arg("text"), py::arg("label") = "<json>",
                  "A scenario from JSON text; `label` stands for the file in messages and gives "
                  "the default name.")
      .def_property_readonly(
          "name", [](const PyScenario& s) { return s.s.name; }, "The scenario's name.")
      .def_property_readonly(
          "description", [](const PyScenario& s) { return s.s.description; }, "Its description.")
      .def_property_readonly(
          "mode", [](const PyScenario& s) { return problem_name(s.s.problem); },
          "'slam' or 'localization'.")
      .def_property_readonly(
          "filters", [](const PyScenario& s) { return s.s.filters; },
          "The estimators the scenario lists, in order.")
      .def_property_readonly(
          "seed", [](const PyScenario& s) { return s.s.sim.seed; }, "The random seed.")
      .def_property_readonly(
          "dt_s", [](const PyScenario& s) { return s.s.sim.dt_s; }, "Control period [s].")
      .def_property_readonly(
          "duration_s", [](const PyScenario& s) { return s.s.sim.duration_s; },
          "Duration limit [s].")
      .def_property_readonly(
          "source", [](const PyScenario& s) { return s.s.source_path; },
          "The file it was read from, or the label ('<dict>', '<json>').")
      .def_property_readonly(
          "text", [](const PyScenario& s) { return s.s.source_text; }, "Its JSON text.")
      .def_property_readonly(
          "landmarks", [](const PyScenario& s) { return landmarks_array(s.s.sim.landmarks); },
          "The true map, an (L, 3) array of (id, x_m, y_m), world frame.")
      .def(
          "estimator_setup",
          [](const PyScenario& s, const std::string& name) {
            if (!find_estimator(name)) throw py::value_error("unknown estimator '" + name + "'");
            // What run() builds this estimator from (src/record/run_loop.hpp).
            const RunInputs in =
                simulated_inputs(s.s.sim, SimulatedRun{}, s.s.problem, s.s.unscented);
            return estimator_setup_for(name, in);
          },
          py::arg("name"),
          "The EstimatorSetup run() builds the named estimator from: the true initial pose "
          "with Sigma_0, the scenario's noise model, the known map (localization), and the "
          "association, particle and unscented settings; its random seed derived from the "
          "scenario seed and the name.")
      .def("_set_name", [](PyScenario& s, const std::string& n) { s.s.name = n; })
      .def("__repr__", [](const PyScenario& s) {
        std::string list;
        for (const std::string& f : s.s.filters) list += (list.empty() ? "" : ", ") + f;
        return "<slamlab.Scenario " + s.s.name + ": " + problem_name(s.s.problem) + ", " +
               std::to_string(s.s.sim.landmarks.size()) + " landmarks, filters " + list +
               ", seed " + std::to_string(s.s.sim.seed) + ">";
      });

  // ---- Results
  py::class_<Track>(m, "Track",
                    "What one estimator produced over a run. Arrays are read-only views of "
                    "the run's own memory (no copy), except landmarks and landmark_table.")
      .def_property_readonly(
          "name", [](const Track& t) { return t.track().name; }, "The estimator's name.")
      .def_property_readonly(
          "status", [](const Track& t) { return track_status_name(t.track().status); },
          "'ok', or 'diverged' (see reason and diverged_step).")
      .def_property_readonly(
          "reason", [](const Track& t) { return t.track().reason; }, "Why it diverged.")
      .def_property_readonly(
          "diverged_step", [](const Track& t) { return t.track().diverged_step; },
          "The step it diverged at, -1 if it did not.")
      .def_property_readonly(
          "association_method", [](const Track& t) { return t.track().association_method; },
          "'known', 'nearest' or 'jcbb'.")
      .def_property_readonly(
          "steps", [](const Track& t) { return static_cast<int>(t.track().mean.size()); },
          "Steps it ran, n (the run's steps unless it diverged).")
      .def_property_readonly(
          "mean", [](const Track& t) { return poses_view(t.data, t.track().mean); },
          "Pose estimate per step, (n, 3): x_m, y_m, theta_rad (world frame).")
      .def_property_readonly(
          "covariance", [](const Track& t) { return covariances_view(t.data, t.track().pose_cov); },
          "Pose covariance per step, (n, 3, 3) on (x [m], y [m], theta [rad]).")
      .def_property_readonly(
          "nees", [](const Track& t) { return vector_view(t.data, t.metrics().nees); },
          "Pose NEES per step, (n,), 3 degrees of freedom; NaN where undefined. Empty "
          "without truth.")
      .def_property_readonly(
          "nis", [](const Track& t) { return vector_view(t.data, t.track().nis); },
          "NIS of each step's correction, (n,); NaN where nothing corrected; empty for "
          "estimators without an innovation.")
      .def_property_readonly(
          "nis_dof", [](const Track& t) { return vector_view(t.data, t.track().nis_dof); },
          "Degrees of freedom of nis, (n,) int: 2 per sighting applied.")
      .def_property_readonly("landmarks", &final_map,
                             "SLAM: the final map as a dict of arrays: id (M,), mean (M, 2) "
                             "[m], covariance (M, 2, 2) [m^2], observations (M,), "
                             "first_seen_step (M,). Localization: empty arrays.")
      .def_property_readonly(
          "landmark_table", &landmark_table,
          "The true-vs-estimated landmark table (landmarks.csv; the report's Table 2): a dict "
          "of (L,) arrays id, true_x, true_y, mapped, est_x, est_y, error_m, std_x, std_y, "
          "observations, first_seen_step [m]; NaN estimates for landmarks never mapped.")
      .def_property_readonly(
          "runtime_us_per_step", [](const Track& t) { return t.track().runtime_us_per_step; },
          "Estimator time per step [us] (this machine, this run).")
      .def("__repr__", [](const Track& t) {
        return "<slamlab.Track " + t.track().name + ": " + track_status_name(t.track().status) +
               ", " + std::to_string(t.track().mean.size()) + " steps>";
      });

  py::class_<Result>(m, "Result",
                     "A finished run or replay: inputs, truth, every estimator's track and "
                     "the metrics. N is the number of steps; step 0 is the start. Arrays are "
                     "read-only views of the run's memory unless said otherwise.")
      .def_property_readonly(
          "name", [](const Result& r) { return r.data->record.scenario_name; },
          "The scenario's (or recording's) name.")
      .def_property_readonly(
          "title", [](const Result& r) { return display_title(r.data->record); },
          "What pictures are headed with.")
      .def_property_readonly(
          "mode", [](const Result& r) { return problem_name(r.data->record.problem); },
          "'slam' or 'localization'.")
      .def_property_readonly(
          "seed", [](const Result& r) { return r.data->record.seed; }, "The run's seed.")
      .def_property_readonly(
          "dt_s", [](const Result& r) { return r.data->record.dt_s; }, "Nominal step [s].")
      .def_property_readonly(
          "steps", [](const Result& r) { return r.data->record.step_count(); }, "N.")
      .def_property_readonly(
          "snapshot_every", [](const Result& r) { return r.data->record.snapshot_every; },
          "Steps between the kept landmark snapshots: render()'s default frame interval.")
      .def_property_readonly(
          "t_s", [](const Result& r) { return vector_view(r.data, r.data->record.t_s); },
          "Time of each step, (N,) [s].")
      .def_property_readonly(
          "true_pose",
          [](const Result& r) {
            if (!r.data->record.has_truth) {
              return py::array(py::array_t<double>(std::vector<py::ssize_t>{0, 3}));
            }
            return poses_view(r.data, r.data->record.true_pose);
          },
          "True pose per step, (N, 3): x_m, y_m, theta_rad (world frame).")
      .def_property_readonly(
          "commands",
          [](const Result& r) {
            const std::vector<Control>& c = r.data->record.command;
            return view<double>(r.data, c.empty() ? nullptr : &c.front().v_mps,
                                {static_cast<py::ssize_t>(c.size()), 2}, {2 * kD, kD});
          },
          "Command applied from step k-1 to k, (N, 2): v_mps, omega_radps (row 0 unused).")
      .def(
          "scan",
          [](const Result& r, int k) {
            if (k < 0 || k >= r.data->record.step_count()) {
              throw py::index_error("step: expected 0 to " +
                                    std::to_string(r.data->record.step_count() - 1));
            }
            return scan_array(r.data->record.scan[static_cast<std::size_t>(k)]);
          },
          py::arg("step"),
          "The sightings of step k, a (K, 4) array (copy) of (id, range_m, bearing_rad, "
          "signature) in the robot frame: what Estimator.update takes.")
      .def_property_readonly(
          "true_landmarks",
          [](const Result& r) { return landmarks_array(r.data->record.true_landmarks); },
          "The true map, (L, 3) array (copy) of (id, x_m, y_m).")
      .def_property_readonly(
          "waypoints_m",
          [](const Result& r) {
            const std::vector<Eigen::Vector2d>& w = r.data->record.waypoints_m;
            return view<double>(r.data, w.empty() ? nullptr : w.front().data(),
                                {static_cast<py::ssize_t>(w.size()), 2}, {2 * kD, kD});
          },
          "The path's waypoints, (W, 2) [m].")
      .def_property_readonly(
          "parameters", [](const Result& r) { return r.data->record.parameters; },
          "The report's table of inputs, as (label, value) pairs.")
      .def_property_readonly(
          "filters",
          [](const Result& r) {
            py::dict d;
            for (std::size_t i = 0; i < r.data->record.filters.size(); ++i) {
              d[py::str(r.data->record.filters[i].name)] = Track{r.data, i};
            }
            return d;
          },
          "Every estimator's Track, by name, in the order run.")
      .def_property_readonly(
          "metrics", [](const Result& r) { return json_loads(r.data->metrics_json); },
          "metrics.json as a dict, exactly as `slamlab run` writes it (shared/spec/cli.md).")
      .def(
          "metrics_json", [](const Result& r) { return r.data->metrics_json; },
          "The text of metrics.json.")
      .def(
          "run_json", [](const Result& r) { return record_to_json(r.data->record); },
          "The text of run.json (the whole record; doubles in shortest round-trip form).")
      .def(
          "trajectory_csv",
          [](const Result& r) { return trajectory_csv(r.data->record, r.data->metrics); },
          "The text of trajectory.csv.")
      .def(
          "landmarks_csv", [](const Result& r) { return landmarks_csv(r.data->metrics); },
          "The text of landmarks.csv.")
      .def("__repr__", [](const Result& r) {
        std::string list;
        for (const FilterTrack& t : r.data->record.filters) {
          list += (list.empty() ? "" : ", ") + t.name;
        }
        return "<slamlab.Result " + r.data->record.scenario_name + ": " +
               std::to_string(r.data->record.step_count()) + " steps, filters " + list + ">";
      });

  m.def("_run", &run, py::arg("scenario"), py::arg("filters"), py::arg("seed"));
  m.def("_render", &render, py::arg("result"), py::arg("out"), py::arg("frames"), py::arg("every"),
        py::arg("jobs"), py::arg("view3d"), py::arg("camera"), py::arg("progress"));

  // ---- Replay
  py::class_<Recording>(m, "Recording",
                        "Recorded robot data (slamlab.mrclam.load): events in time order, "
                        "seconds from the recording's start.")
      .def_property_readonly(
          "name", [](const Recording& r) { return r.input->name; }, "e.g. 'mrclam6-robot2'.")
      .def_property_readonly(
          "title", [](const Recording& r) { return r.input->title; }, "For pictures.")
      .def_property_readonly(
          "source", [](const Recording& r) { return r.input->source_path; }, "Folder read.")
      .def_property_readonly(
          "controls",
          [](const Recording& r) {
            const std::vector<ControlEvent>& c = r.input->controls;
            return view<double>(r.input, c.empty() ? nullptr : &c.front().t_s,
                                {static_cast<py::ssize_t>(c.size()), 3}, {3 * kD, kD});
          },
          "Commands, (C, 3): t_s, v_mps, omega_radps (view).")
      .def_property_readonly(
          "truth",
          [](const Recording& r) {
            const std::vector<TruthSample>& t = r.input->truth;
            return view<double>(r.input, t.empty() ? nullptr : &t.front().t_s,
                                {static_cast<py::ssize_t>(t.size()), 4}, {4 * kD, kD});
          },
          "Ground truth, (T, 4): t_s, x_m, y_m, theta_rad (view).")
      .def_property_readonly(
          "sightings",
          [](const Recording& r) {
            const std::vector<SightingEvent>& s = r.input->sightings;
            py::array_t<double> a({static_cast<py::ssize_t>(s.size()), py::ssize_t{5}});
            auto w = a.mutable_unchecked<2>();
            for (std::size_t i = 0; i < s.size(); ++i) {
              const auto k = static_cast<py::ssize_t>(i);
              w(k, 0) = s[i].t_s;
              w(k, 1) = s[i].z.landmark_id;
              w(k, 2) = s[i].z.range_m;
              w(k, 3) = s[i].z.bearing_rad;
              w(k, 4) = s[i].z.signature;
            }
            return a;
          },
          "Landmark sightings, (S, 5) copy: t_s, id, range_m, bearing_rad, signature.")
      .def_property_readonly(
          "landmarks", [](const Recording& r) { return landmarks_array(r.input->landmarks); },
          "The map's truth, (L, 3): id, x_m, y_m.")
      .def_property_readonly(
          "notes", [](const Recording& r) { return r.input->notes; },
          "What the reader dropped or repaired, as (label, value) pairs.")
      .def("__repr__", [](const Recording& r) {
        return "<slamlab.Recording " + r.input->name + ": " +
               std::to_string(r.input->controls.size()) + " commands, " +
               std::to_string(r.input->sightings.size()) + " sightings>";
      });
  m.def(
      "_mrclam_load",
      [](const std::string& dir, int robot) {
        if (robot < 1 || robot > 5) {
          throw py::value_error("robot: expected 1 to 5, found " + std::to_string(robot));
        }
        std::shared_ptr<ReplayInput> in;
        {
          py::gil_scoped_release release;
          in = std::make_shared<ReplayInput>(read_mrclam(dir, robot));
        }
        return Recording{std::move(in)};
      },
      py::arg("dataset_dir"), py::arg("robot"));
  m.def("_replay", &replay, py::arg("recording"), py::arg("mode"), py::arg("filters"),
        py::arg("dead_reckoning"), py::arg("every"));

  // ---- Estimators
  py::class_<EstimatorSetup>(
      m, "EstimatorSetup",
      "Everything an estimator is made from (core/estimator.hpp). Each estimator reads only "
      "the settings its registry entry lists, and checks them when made.")
      .def(py::init<>())
      .def_property(
          "problem", [](const EstimatorSetup& s) { return problem_name(s.problem); },
          [](EstimatorSetup& s, const std::string& p) { s.problem = problem_of(p, "problem"); },
          "'slam' or 'localization'.")
      .def_readwrite("initial_pose", &EstimatorSetup::initial_pose,
                     "Initial pose estimate (x_m, y_m, theta_rad).")
      .def_readwrite("initial_cov", &EstimatorSetup::initial_cov, "Sigma_0, (3, 3).")
      .def_property(
          "control_cov", [](const EstimatorSetup& s) { return s.noise.control_cov; },
          [](EstimatorSetup& s, const Eigen::Matrix2d& c) { s.noise.control_cov = c; },
          "M, (2, 2) on (v [m/s], omega [rad/s]).")
      .def_property(
          "process_cov", [](const EstimatorSetup& s) { return s.noise.process_cov; },
          [](EstimatorSetup& s, const Eigen::Matrix3d& c) { s.noise.process_cov = c; },
          "R, (3, 3), additive on (x, y, theta).")
      .def_property(
          "sensor_cov", [](const EstimatorSetup& s) { return s.noise.sensor_cov; },
          [](EstimatorSetup& s, const Eigen::Matrix2d& c) { s.noise.sensor_cov = c; },
          "Q, (2, 2) on (range [m], bearing [rad]).")
      .def_property(
          "known_map", [](const EstimatorSetup& s) { return landmarks_array(s.known_map); },
          [](EstimatorSetup& s, const py::object& rows) { s.known_map = landmarks_from(rows); },
          "Localization: the map, (L, 3) or (L, 4) rows (id, x_m, y_m[, signature]).")
      .def_readwrite("random_seed", &EstimatorSetup::random_seed,
                     "Seed of the estimator's own random numbers (particle filters).")
      .def_property(
          "unscented",
          [](const EstimatorSetup& s) {
            return std::vector<double>{s.unscented.alpha, s.unscented.beta, s.unscented.kappa};
          },
          [](EstimatorSetup& s, const std::vector<double>& v) {
            if (v.size() != 3) throw py::value_error("unscented: expected (alpha, beta, kappa)");
            s.unscented.alpha = v[0];
            s.unscented.beta = v[1];
            s.unscented.kappa = v[2];
          },
          "UKF: (alpha, beta, kappa).")
      .def_property(
          "gate_probability", [](const EstimatorSetup& s) { return s.innovation_gate.probability; },
          [](EstimatorSetup& s, double p) { s.innovation_gate.probability = p; },
          "Gaussian filters: chi-square innovation gate per sighting, 0 for none.")
      .def_property(
          "gate_reopen_after",
          [](const EstimatorSetup& s) { return s.innovation_gate.reopen_after; },
          [](EstimatorSetup& s, int n) { s.innovation_gate.reopen_after = n; },
          "Sightings gated out in a row before the gate reopens (0: never).")
      .def_property(
          "association",
          [](const EstimatorSetup& s) { return association_method_name(s.association.method); },
          [](EstimatorSetup& s, const std::string& n) { s.association.method = method_of(n); },
          "'known' (trust the sensor's ids), 'nearest' or 'jcbb'.")
      .def_property(
          "pairing_gate_probability",
          [](const EstimatorSetup& s) { return s.association.pairing_gate_probability; },
          [](EstimatorSetup& s, double p) { s.association.pairing_gate_probability = p; },
          "Association: chi-square gate for pairing a sighting with a landmark.")
      .def_property(
          "new_landmark_probability",
          [](const EstimatorSetup& s) { return s.association.new_landmark_probability; },
          [](EstimatorSetup& s, double p) { s.association.new_landmark_probability = p; },
          "Association: gate beyond which a sighting starts a new landmark.")
      .def_property(
          "use_signature", [](const EstimatorSetup& s) { return s.association.use_signature; },
          [](EstimatorSetup& s, bool b) { s.association.use_signature = b; },
          "Association: pair only sightings and landmarks of the same signature.")
      .def_property(
          "candidate_range_m",
          [](const EstimatorSetup& s) { return s.association.candidate_range_m; },
          [](EstimatorSetup& s, double r) { s.association.candidate_range_m = r; },
          "Association: landmarks predicted beyond this range are not offered (0: all) [m].")
      .def_property(
          "sensor_range_m", [](const EstimatorSetup& s) { return s.association.sensor_range_m; },
          [](EstimatorSetup& s, double r) { s.association.sensor_range_m = r; },
          "Pruning: the sensor's reach for the in-view test (0: unknown) [m].")
      .def_property(
          "jcbb_max_nodes", [](const EstimatorSetup& s) { return s.association.jcbb_max_nodes; },
          [](EstimatorSetup& s, long n) { s.association.jcbb_max_nodes = n; },
          "JCBB: search budget per scan.")
      .def_property(
          "prune_misses", [](const EstimatorSetup& s) { return s.association.prune_misses; },
          [](EstimatorSetup& s, int n) { s.association.prune_misses = n; },
          "SLAM: remove a landmark missed this many times in view (0: never).")
      .def_property(
          "particle_count", [](const EstimatorSetup& s) { return s.particles.count; },
          [](EstimatorSetup& s, int n) { s.particles.count = n; }, "Particle filters: particles.")
      .def_property(
          "resample_threshold",
          [](const EstimatorSetup& s) { return s.particles.resample_threshold; },
          [](EstimatorSetup& s, double t) { s.particles.resample_threshold = t; },
          "Particle filters: resample below this fraction of effective sample size.")
      .def_property(
          "confirm_sightings",
          [](const EstimatorSetup& s) { return s.provisional.confirm_sightings; },
          [](EstimatorSetup& s, int n) { s.provisional.confirm_sightings = n; },
          "SLAM: sightings a tentative landmark needs to enter the state (1: off).")
      .def_property(
          "confirm_window_s",
          [](const EstimatorSetup& s) { return s.provisional.confirm_window_s; },
          [](EstimatorSetup& s, double w) { s.provisional.confirm_window_s = w; },
          "SLAM: window for those sightings [s].")
      .def(
          "copy", [](const EstimatorSetup& s) { return EstimatorSetup(s); }, "A copy.");

  py::class_<PyEstimator>(m, "Estimator",
                          "One registered estimator, driven step by step: predict(u, dt), "
                          "update(sightings), then read mean and covariance.")
      .def(py::init([](const std::string& name, const EstimatorSetup& setup) {
             std::string why;
             std::unique_ptr<Estimator> e = make_estimator(name, setup, &why);
             if (!e) throw py::value_error(name + ": " + why);
             return PyEstimator{std::move(e)};
           }),
           py::arg("name"), py::arg("setup"),
           "Makes the named estimator (slamlab.estimator_names()); ValueError with the reason "
           "for an unknown name, a problem it does not solve or an invalid setting.")
      .def_property_readonly(
          "name", [](const PyEstimator& e) { return e.e->name(); }, "Its name.")
      .def(
          "predict",
          [](PyEstimator& e, const std::vector<double>& u, double dt_s) {
            if (u.size() != 2) throw py::value_error("u: expected (v_mps, omega_radps)");
            if (!std::isfinite(u[0]) || !std::isfinite(u[1])) {
              throw py::value_error("u: expected finite numbers");
            }
            if (!std::isfinite(dt_s) || dt_s <= 0.0) {
              throw py::value_error("dt: expected a finite number > 0, found " +
                                    format_double(dt_s));
            }
            Status st = Status::ok();
            {
              py::gil_scoped_release release;
              st = e.e->predict(Control{u[0], u[1]}, dt_s);
            }
            check(st, "predict");
          },
          py::arg("u"), py::arg("dt"),
          "Predicts over dt [s] with the command u = (v_mps, omega_radps) held constant. "
          "Raises EstimatorError on numerical failure.")
      .def(
          "update",
          [](PyEstimator& e, const py::object& sightings) {
            const Scan scan = scan_from(sightings);
            Status st = Status::ok();
            {
              py::gil_scoped_release release;
              st = e.e->update(scan);
            }
            check(st, "update");
          },
          py::arg("sightings"),
          "Corrects with one scan: a (K, 3) or (K, 4) array-like of (id, range_m, "
          "bearing_rad[, signature]) in the robot frame (Result.scan(k) gives one). Raises "
          "EstimatorError on numerical failure.")
      .def_property_readonly(
          "mean", [](const PyEstimator& e) { return Eigen::Vector3d(e.e->pose_mean()); },
          "Pose mean (x_m, y_m, theta_rad), (3,).")
      .def_property_readonly(
          "covariance",
          [](const PyEstimator& e) { return Eigen::Matrix3d(e.e->pose_covariance()); },
          "Pose covariance, (3, 3).")
      .def_property_readonly(
          "landmark_count", [](const PyEstimator& e) { return e.e->landmark_count(); },
          "SLAM: landmarks mapped so far.")
      .def_property_readonly(
          "landmarks",
          [](const PyEstimator& e) {
            const std::vector<LandmarkEstimate> map = e.e->landmarks();
            const auto n = static_cast<py::ssize_t>(map.size());
            py::array_t<int> id(n), observations(n);
            py::array_t<double> mean({n, py::ssize_t{2}}), cov({n, py::ssize_t{2}, py::ssize_t{2}});
            auto mm = mean.mutable_unchecked<2>();
            auto c = cov.mutable_unchecked<3>();
            for (py::ssize_t i = 0; i < n; ++i) {
              const LandmarkEstimate& l = map[static_cast<std::size_t>(i)];
              id.mutable_at(i) = l.id;
              observations.mutable_at(i) = l.observations;
              for (int r = 0; r < 2; ++r) {
                mm(i, r) = l.mean_m(r);
                for (int k = 0; k < 2; ++k) c(i, r, k) = l.cov_m2(r, k);
              }
            }
            py::dict d;
            d["id"] = id;
            d["mean"] = mean;
            d["covariance"] = cov;
            d["observations"] = observations;
            return d;
          },
          "SLAM: the map so far, a dict of arrays id (M,), mean (M, 2) [m], covariance "
          "(M, 2, 2) [m^2], observations (M,).")
      .def_property_readonly(
          "samples",
          [](const PyEstimator& e) {
            const std::vector<PoseSample> s = e.e->pose_samples();
            py::array_t<double> a({static_cast<py::ssize_t>(s.size()), py::ssize_t{4}});
            auto w = a.mutable_unchecked<2>();
            for (std::size_t i = 0; i < s.size(); ++i) {
              const auto k = static_cast<py::ssize_t>(i);
              for (int j = 0; j < 3; ++j) w(k, j) = s[i].pose(j);
              w(k, 3) = s[i].weight;
            }
            return a;
          },
          "Particle filters: particles, (P, 4) of (x_m, y_m, theta_rad, weight); else (0, 4).")
      .def_property_readonly(
          "last_nis",
          [](const PyEstimator& e) -> std::optional<double> {
            return e.e->last_innovation().nis();
          },
          "NIS of the last update's correction; None when nothing corrected the state or the "
          "estimator has no Gaussian innovation.")
      .def_property_readonly(
          "last_innovation",
          [](const PyEstimator& e) {
            const Innovation in = e.e->last_innovation();
            return py::make_tuple(Eigen::VectorXd(in.nu), Eigen::MatrixXd(in.S));
          },
          "(nu, S) of the last update: stacked (range, bearing) innovations and their "
          "covariance.")
      .def("__repr__", [](const PyEstimator& e) {
        return "<slamlab.Estimator " + e.e->name() + ", " + std::to_string(e.e->landmark_count()) +
               " landmarks>";
      });
}
