// visnav.Simulation and the functions built on it: a scenario's simulated run stepped from
// Python (runtime::Simulation: the same pipeline, faults, safety filter, watchdog and truth-judged
// metrics as `visnav run`), controllers written in Python run and swept like ours, and data sets
// sampled over a system's start domain.
#include "simulation.hpp"

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>

#include "convert.hpp"
#include "visnav/core/error.hpp"
#include "visnav/geometry/pose2.hpp"
#include "visnav/learning/servo_data.hpp"
#include "visnav/runtime/simulation.hpp"
#include "visnav/runtime/sweep.hpp"

namespace visnav::python {
namespace {

using namespace pybind11::literals;

py::tuple pose_tuple(const geometry::Pose2& p) { return py::make_tuple(p.x, p.y, p.theta); }

/// A read-only view of an 8-bit image: the array keeps the Mat (refcounted) alive, and the
/// simulated cameras render the next frame into a new buffer while a view shares the old one.
py::array image_view(const cv::Mat& m) {
  require(m.depth() == CV_8U, "image_view: expected an 8-bit image");
  auto* keep = new cv::Mat(m);
  py::capsule owner(keep, [](void* p) { delete static_cast<cv::Mat*>(p); });
  std::vector<py::ssize_t> shape{m.rows, m.cols};
  std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(m.step[0]),
                                   static_cast<py::ssize_t>(m.elemSize())};
  if (m.channels() > 1) {
    shape.push_back(m.channels());
    strides.push_back(1);
  }
  py::array a(py::dtype::of<std::uint8_t>(), shape, strides, keep->data, owner);
  a.attr("setflags")("write"_a = false);
  return a;
}

py::dict camera_dict(const runtime::Scenario& s) {
  const camera::Intrinsics& k = s.camera.intrinsics;
  py::array_t<double> dist(5);
  for (int i = 0; i < 5; ++i) dist.mutable_at(i) = s.camera.distortion.k[i];
  return py::dict("K"_a = py::cast(Eigen::Matrix3d(k.matrix())), "distortion"_a = dist,
                  "width"_a = k.width, "height"_a = k.height);
}

/// What the robot knows at this step: the frame, the system's perception and estimate. (The
/// intrinsics are the scenario's, what the system believes, not the renderer's.)
py::dict observation_dict(const runtime::Simulation& sim) {
  const runtime::LoopStepper& s = sim.stepper();
  const vision::Observation& o = s.observation();
  const camera::Frame* f = s.frame();
  py::dict diagnostics;
  for (const auto& [k, v] : o.diagnostics) diagnostics[py::str(k)] = v;
  py::array_t<double> depths(static_cast<py::ssize_t>(o.depths.size()));
  for (std::size_t i = 0; i < o.depths.size(); ++i) depths.mutable_at(i) = o.depths[i];
  const estimation::Estimate& e = s.estimate();
  py::dict d("t"_a = s.time(), "step"_a = s.step(), "frame"_a = f != nullptr,
             "image"_a = f ? py::object(image_view(f->image)) : py::object(py::none()),
             "right"_a =
                 f && !f->right.empty() ? py::object(image_view(f->right)) : py::object(py::none()),
             "valid"_a = o.valid, "status"_a = o.status, "points"_a = points_array(o.points),
             "depths"_a = depths, "diagnostics"_a = diagnostics,
             "odometry"_a = pose_tuple(s.odometry()),
             "estimate"_a = py::dict("pose"_a = pose_tuple(e.pose), "valid"_a = e.valid,
                                     "covariance"_a = py::cast(Eigen::Matrix3d(e.covariance))));
  d["camera"] = camera_dict(sim.scenario());
  d["desired_points"] = points_array(sim.pipeline().desired_pixels());
  return d;
}

/// What only the simulator knows, kept apart from the observation.
py::dict truth_dict(const runtime::Simulation& sim) {
  return py::dict("pose"_a = pose_tuple(sim.true_pose()),
                  "image_points"_a = points_array(sim.true_image_points()));
}

control::Status parse_status(const std::string& s) {
  for (const control::Status st : {control::Status::kRunning, control::Status::kConverged,
                                   control::Status::kLost, control::Status::kFailed})
    if (s == control::to_string(st)) return st;
  fail("status: '{}' is not one of running, converged, lost, failed", s);
}

/// The keys are step()'s parameters: sim.step(**sim.system_command()) sends the system's output.
py::dict command_dict(const control::ControlOutput& out) {
  py::dict diagnostics;
  for (const auto& [k, v] : out.diagnostics) diagnostics[py::str(k)] = v;
  return py::dict("v"_a = out.twist.v, "omega"_a = out.twist.omega,
                  "status"_a = control::to_string(out.status), "phase"_a = std::string(out.phase),
                  "diagnostics"_a = diagnostics);
}

py::dict result_dict(const runtime::RunScenarioResult& r) {
  py::dict d;
  d["metrics"] = to_python(r.metrics);
  d["success"] = r.success;
  d["run_folder"] = r.run_folder.empty() ? py::object(py::none()) : py::str(r.run_folder);
  d["report"] = r.report.empty() ? py::object(py::none()) : py::str(r.report);
  return d;
}

/// A Python command: (v, omega), (v, omega, status) or {'v', 'omega', 'status', 'phase',
/// 'diagnostics'} (diagnostics: named values logged and plotted, e.g. feature_error_px).
struct Command {
  double v = 0.0, omega = 0.0;
  control::Status status = control::Status::kRunning;
  std::string phase = "python";
  std::vector<std::pair<std::string, double>> diagnostics;
};

std::vector<std::pair<std::string, double>> parse_diagnostics(const py::handle& d) {
  std::vector<std::pair<std::string, double>> out;
  if (d.is_none()) return out;
  require(py::isinstance<py::dict>(d), "controller: diagnostics must be a dict of numbers");
  for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(d))
    out.emplace_back(py::str(k).cast<std::string>(), v.cast<double>());
  return out;
}

Command parse_command(const py::handle& c) {
  Command cmd;
  if (py::isinstance<py::dict>(c)) {
    const py::dict d = py::reinterpret_borrow<py::dict>(c);
    for (const auto& [k, value] : d) {
      const std::string key = py::str(k);
      require(
          key == "v" || key == "omega" || key == "status" || key == "phase" || key == "diagnostics",
          "controller: unknown key '{}' in its command (v, omega, status, phase, "
          "diagnostics)",
          key);
    }
    require(d.contains("v") && d.contains("omega"), "controller: a command needs 'v' and 'omega'");
    cmd.v = d["v"].cast<double>();
    cmd.omega = d["omega"].cast<double>();
    if (d.contains("status")) cmd.status = parse_status(d["status"].cast<std::string>());
    if (d.contains("phase")) cmd.phase = d["phase"].cast<std::string>();
    if (d.contains("diagnostics")) cmd.diagnostics = parse_diagnostics(d["diagnostics"]);
  } else {
    const py::sequence s = py::reinterpret_borrow<py::sequence>(c);
    require(py::isinstance<py::sequence>(c) && (s.size() == 2 || s.size() == 3),
            "controller: return (v, omega), (v, omega, status) or a dict, not {}",
            py::str(py::type::of(c)).cast<std::string>());
    cmd.v = s[0].cast<double>();
    cmd.omega = s[1].cast<double>();
    if (s.size() == 3) cmd.status = parse_status(s[2].cast<std::string>());
  }
  require(std::isfinite(cmd.v) && std::isfinite(cmd.omega),
          "controller: the command must be finite, got v={} omega={}", cmd.v, cmd.omega);
  return cmd;
}

/// Acts with a Python command (the phase string lives in `cmd` through act()).
void act(runtime::Simulation& sim, const Command& cmd) {
  control::ControlOutput out;
  out.twist = {cmd.v, cmd.omega};
  out.phase = cmd.phase;
  out.status = cmd.status;
  out.diagnostics = cmd.diagnostics;
  sim.act(&out);
}

/// A whole run of `scenario` with a Python controller: controller(obs) -> command each step.
runtime::RunScenarioResult run_with(const runtime::Scenario& scenario,
                                    const runtime::RunScenarioOptions& options,
                                    const py::object& controller) {
  runtime::Simulation sim(scenario, options);
  while (sim.observe()) act(sim, parse_command(controller(observation_dict(sim))));
  return sim.finish();
}

std::vector<std::string> start_overrides(const py::object& start, const py::object& seed) {
  std::vector<std::string> o;
  if (!start.is_none()) {
    const auto p = start.cast<std::tuple<double, double, double>>();
    o.push_back(fmt::format("robot.start.x={:.17g}", std::get<0>(p)));
    o.push_back(fmt::format("robot.start.y={:.17g}", std::get<1>(p)));
    o.push_back(fmt::format("robot.start.theta_deg={:.17g}", geometry::rad2deg(std::get<2>(p))));
  }
  if (!seed.is_none()) o.push_back(fmt::format("run.seed={}", seed.cast<int>()));
  return o;
}

}  // namespace

/// The Python object: a scenario, and the run reset() builds from it.
class PySimulation {
 public:
  PySimulation(std::string scenario, const py::dict& overrides, const py::object& out,
               bool write_outputs, std::string runs_base)
      : path_(std::move(scenario)),
        overrides_(to_overrides(overrides)),
        write_outputs_(write_outputs),
        runs_base_(std::move(runs_base)) {
    if (!out.is_none()) out_ = out.cast<std::string>();
    runtime::load_scenario(path_, overrides_);  // bad input fails here, before any reset
  }

  py::dict reset(const py::object& start, const py::object& seed) {
    std::vector<std::string> o = overrides_;
    for (std::string& s : start_overrides(start, seed)) o.push_back(std::move(s));
    const runtime::Scenario scenario = runtime::load_scenario(path_, o);
    runtime::RunScenarioOptions ro;
    ro.write_outputs = write_outputs_;
    ro.out_dir = out_;
    ro.runs_base = runs_base_;
    sim_.reset();
    result_.reset();
    {
      py::gil_scoped_release release;
      sim_ = std::make_unique<runtime::Simulation>(scenario, ro);
    }
    observe();
    return obs_;
  }

  py::tuple step(double v, double omega, const std::string& status, const std::string& phase,
                 const py::object& diagnostics) {
    runtime::Simulation& sim = live("step");
    Command cmd;
    cmd.v = v;
    cmd.omega = omega;
    cmd.status = parse_status(status);
    cmd.phase = phase;
    cmd.diagnostics = parse_diagnostics(diagnostics);
    require(std::isfinite(v) && std::isfinite(omega),
            "step: the command must be finite, got v={} omega={}", v, omega);
    {
      py::gil_scoped_release release;
      act(sim, cmd);
    }
    observe();
    return py::make_tuple(obs_, result_.has_value(), info_);
  }

  py::dict system_command() {
    runtime::Simulation& sim = live("system_command");
    const control::ControlOutput* out = nullptr;
    {
      py::gil_scoped_release release;
      out = &sim.system_output();
    }
    return command_dict(*out);
  }

  py::dict finish() {
    if (!result_) {
      runtime::Simulation& sim = live("finish");
      py::gil_scoped_release release;
      result_ = sim.finish();
    }
    return result_dict(*result_);
  }

  const py::dict& obs() const { return obs_; }
  const py::dict& info() const { return info_; }
  bool done() const { return result_.has_value(); }
  const runtime::Simulation& sim(const char* what) const {
    require(sim_ != nullptr, "Simulation.{}: call reset() first", what);
    return *sim_;
  }

 private:
  runtime::Simulation& live(const char* what) {
    require(sim_ != nullptr, "Simulation.{}: call reset() first", what);
    require(!result_, "Simulation.{}: the run has ended ({}); call reset()", what,
            result_ ? result_->metrics.value("reason", "") : "");
    return *sim_;
  }

  /// Begins the next step, or ends the run (the last observation stays).
  void observe() {
    bool more = false;
    {
      py::gil_scoped_release release;
      more = sim_->observe();
      if (!more) result_ = sim_->finish();
    }
    const runtime::LoopStepper& s = sim_->stepper();
    if (more) obs_ = observation_dict(*sim_);
    const StepRecord& rec = s.last_record();
    info_ =
        py::dict("truth"_a = truth_dict(*sim_),
                 "commanded"_a = py::make_tuple(rec.commanded.v, rec.commanded.omega),
                 "watchdog"_a = rec.watchdog, "status"_a = control::to_string(s.result().status),
                 "reason"_a = s.result().reason);
    if (result_) info_["result"] = result_dict(*result_);
  }

  using StepRecord = runtime::StepRecord;
  std::string path_;
  std::vector<std::string> overrides_;
  std::string out_;
  bool write_outputs_;
  std::string runs_base_;
  std::unique_ptr<runtime::Simulation> sim_;
  std::optional<runtime::RunScenarioResult> result_;
  py::dict obs_, info_;
};

namespace {

py::dict run_python(const std::string& scenario, const py::dict& overrides, const py::object& out,
                    bool write_outputs, const std::string& runs_base,
                    const py::object& controller) {
  const runtime::Scenario s = runtime::load_scenario(scenario, to_overrides(overrides));
  runtime::RunScenarioOptions o;
  if (!out.is_none()) o.out_dir = out.cast<std::string>();
  o.runs_base = runs_base;
  o.write_outputs = write_outputs;
  if (controller.is_none()) {
    runtime::RunScenarioResult r;
    {
      py::gil_scoped_release release;
      r = runtime::run_scenario(s, o);
    }
    return result_dict(r);
  }
  if (py::hasattr(controller, "reset")) controller.attr("reset")();
  return result_dict(run_with(s, o, controller));
}

/// "x0:x1,y0:y1,th0:th1" (m, m, degrees) as the CLI's --domain; None: the scenario's.
std::optional<runtime::SweepDomain> domain_of(const py::object& domain) {
  if (domain.is_none()) return std::nullopt;
  return runtime::parse_sweep_domain(domain.cast<std::string>());
}

py::dict sweep(const std::string& scenario, int starts, const py::dict& overrides,
               const std::string& faults, std::uint64_t seed, const py::object& controller,
               int jobs, const py::object& out, const py::object& domain) {
  runtime::SweepOptions o;
  o.starts = starts;
  o.domain = domain_of(domain);
  o.overrides = to_overrides(overrides);
  o.faults = faults;
  o.seed = seed;
  o.jobs = jobs;
  std::optional<py::error_already_set> python_error;
  if (!controller.is_none()) {
    o.jobs = 1;  // one Python controller, stepped under the GIL
    o.run = [&](const runtime::Scenario& s) {
      py::gil_scoped_acquire gil;
      if (python_error) throw Error("skipped after a Python error");
      try {
        if (py::hasattr(controller, "reset")) controller.attr("reset")();
        runtime::RunScenarioOptions ro;
        ro.write_outputs = false;
        return run_with(s, ro, controller).metrics;
      } catch (py::error_already_set& e) {
        python_error = std::move(e);
        throw Error("Python error");
      }
    };
  }
  const std::string dir = out.is_none() ? "" : out.cast<std::string>();
  o.shared_dir = dir;
  runtime::SweepResult r;
  {
    py::gil_scoped_release release;
    r = runtime::run_sweep(scenario, o);
    if (!python_error && !dir.empty()) runtime::write_sweep(dir, r);
  }
  if (python_error) throw std::move(*python_error);  // the controller's bug, not a failed run
  py::list runs;
  for (const nlohmann::json& run : r.runs) runs.append(to_python(run));
  return py::dict("summary"_a = to_python(r.summary), "runs"_a = runs);
}

/// n samples over the scenario's start domain: the first frame from each start, what perception
/// made of it, the truth and the teacher's command.
py::dict dataset(const std::string& scenario, int n, const py::dict& overrides, std::uint64_t seed,
                 const py::object& teacher, bool images, const py::object& domain) {
  require(n > 0, "dataset: n must be positive, got {}", n);
  runtime::SweepOptions so;
  so.starts = n;
  so.domain = domain_of(domain);
  so.seed = seed;
  so.overrides = to_overrides(overrides);
  const std::vector<runtime::SweepStart> starts = runtime::sweep_starts(scenario, so);
  py::list image_list, points, true_points, depths;
  py::array_t<double> poses({n, 3}), goals({n, 3}), commands({n, 2}), odometry({n, 3});
  py::array_t<bool> valid(n);
  for (int i = 0; i < n; ++i) {
    const runtime::SweepStart& start = starts[static_cast<std::size_t>(i)];
    std::vector<std::string> o = start.overrides(so.overrides);
    o.push_back("run.video=false");
    const runtime::Scenario s = runtime::load_scenario(scenario, o);
    runtime::RunScenarioOptions ro;
    ro.write_outputs = false;
    std::unique_ptr<runtime::Simulation> sim;
    {
      py::gil_scoped_release release;
      sim = std::make_unique<runtime::Simulation>(s, ro);
      require(sim->observe(), "dataset: {} ended before its first frame", scenario);
    }
    const py::dict obs = observation_dict(*sim);
    Command cmd;
    if (teacher.is_none()) {
      control::ControlOutput out;
      {
        py::gil_scoped_release release;
        out = sim->system_output();
      }
      cmd.v = out.twist.v;
      cmd.omega = out.twist.omega;
    } else {
      cmd = parse_command(teacher(obs));
    }
    const geometry::Pose2 truth = sim->true_pose();
    const Eigen::Vector3d goal = learning::servo_label(truth, sim->pipeline().goal_pose());
    const geometry::Pose2& odo = sim->stepper().odometry();
    for (int k = 0; k < 3; ++k) {
      poses.mutable_at(i, k) = std::array{truth.x, truth.y, truth.theta}[k];
      goals.mutable_at(i, k) = goal[k];
      odometry.mutable_at(i, k) = std::array{odo.x, odo.y, odo.theta}[k];
    }
    commands.mutable_at(i, 0) = cmd.v;
    commands.mutable_at(i, 1) = cmd.omega;
    valid.mutable_at(i) = obs["valid"].cast<bool>();
    points.append(obs["points"]);
    depths.append(obs["depths"]);
    true_points.append(points_array(sim->true_image_points()));
    if (images) image_list.append(obs["image"]);
  }
  py::dict d("poses"_a = poses, "goal_in_robot"_a = goals, "commands"_a = commands,
             "odometry"_a = odometry, "valid"_a = valid, "points"_a = points,
             "true_points"_a = true_points, "depths"_a = depths);
  py::module_ np = py::module_::import("numpy");
  if (images) d["images"] = np.attr("stack")(image_list);
  return d;
}

py::array_t<double> servo_features(const py::object& points) {
  const auto p = points.cast<Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>();
  std::vector<Eigen::Vector2d> px;
  for (Eigen::Index i = 0; i < p.rows(); ++i) px.emplace_back(p(i, 0), p(i, 1));
  const Eigen::VectorXd f = learning::servo_features(px);
  py::array_t<double> a(f.size());
  for (Eigen::Index i = 0; i < f.size(); ++i) a.mutable_at(i) = f[i];
  return a;
}

}  // namespace

void bind_simulation(py::module_& m) {
  py::class_<PySimulation>(m, "Simulation", R"doc(
A scenario's simulated run, stepped from Python: the rendered camera, the system's perception,
the injected faults, the safety filter and the watchdog of `visnav run`, with the command of your
choice each step. Driving it with system_command() reproduces `visnav run` exactly.

    sim = visnav.Simulation("ibvs-colour-ahead")
    obs = sim.reset(start=(-2.0, 0.3, 0.1), seed=4)
    while True:
        obs, done, info = sim.step(0.1, 0.0)
        if done: break
    sim.finish()["success"]        # judged on the simulator's truth

obs: {'t', 'step', 'frame' (a frame arrived), 'image' (uint8 HxWx3 BGR, read-only, zero-copy),
'right' (stereo systems' right image, else None), 'valid', 'status', 'points' (Nx2 px, the
perception's), 'depths', 'diagnostics', 'odometry' (x, y, theta), 'estimate' ({'pose', 'valid',
'covariance'}: the system's estimator), 'camera' ({'K', 'distortion', 'width', 'height'}: the
scenario's calibration), 'desired_points' (the goal's image points, Nx2, may be empty)}.
info (the simulator's, kept apart): {'truth': {'pose', 'image_points' (each colour poster's
corners TL, TR, BR, BL in the true camera; NaN behind it)}, 'commanded' (after the safety
filter), 'watchdog', 'status', 'reason', and 'result' once done}.
)doc")
      .def(py::init<std::string, const py::dict&, const py::object&, bool, std::string>(),
           "scenario"_a = "", "overrides"_a = py::dict(), "out"_a = py::none(),
           "write_outputs"_a = false, "runs_base"_a = "runs",
           "scenario: a file or built-in name ('' = the default); overrides as visnav.run; "
           "write_outputs: write the run folder (out, or runs_base/<name>-<time>) at the end.")
      .def("reset", &PySimulation::reset, "start"_a = py::none(), "seed"_a = py::none(),
           "Builds a new run (start: (x, y, theta) in metres and radians, default the "
           "scenario's; seed: run.seed) and returns its first observation.")
      .def("step", &PySimulation::step, "v"_a, "omega"_a, "status"_a = "running",
           "phase"_a = "python", "diagnostics"_a = py::none(),
           "Sends (v m/s, omega rad/s) through the safety filter, advances dt and returns "
           "(obs, done, info). status 'converged' (or 'failed', 'lost') ends the run as a "
           "controller's final status does, after run.settle_steps; phase and diagnostics "
           "({name: value}, e.g. feature_error_px) are logged. sim.step(**sim.system_command()) "
           "sends the system's own command.")
      .def("system_command", &PySimulation::system_command,
           "The system's own controller's command for this step's observation: {'v', 'omega', "
           "'status', 'phase', 'diagnostics'}, step()'s arguments (asked once a step).")
      .def("finish", &PySimulation::finish,
           "Ends the run (one still going ends as 'timed out') and returns "
           "{'metrics', 'success', 'run_folder', 'report'}, judged on the truth.")
      .def_property_readonly("obs", &PySimulation::obs, "The current observation.")
      .def_property_readonly("info", &PySimulation::info, "The current info (truth, ...).")
      .def_property_readonly("done", &PySimulation::done, "True once the run has ended.")
      .def_property_readonly(
          "dt", [](const PySimulation& p) { return p.sim("dt").scenario().run.dt; },
          "Control period, seconds.")
      .def_property_readonly(
          "max_time",
          [](const PySimulation& p) { return p.sim("max_time").scenario().run.max_time; },
          "The run's time limit, seconds.")
      .def_property_readonly(
          "system", [](const PySimulation& p) { return p.sim("system").scenario().system; },
          "The scenario's system.")
      .def_property_readonly(
          "desired_points",
          [](const PySimulation& p) {
            return points_array(p.sim("desired_points").pipeline().desired_pixels());
          },
          "The goal's image points (Nx2 px; empty for systems without).")
      .def_property_readonly(
          "goal_image",
          [](const PySimulation& p) -> py::object {
            const cv::Mat& g = p.sim("goal_image").pipeline().goal_image();
            return g.empty() ? py::object(py::none()) : py::object(image_view(g));
          },
          "The image taken at the goal (teach by showing), or None.")
      .def_property_readonly(
          "goal_pose",
          [](const PySimulation& p) {
            return pose_tuple(p.sim("goal_pose").pipeline().goal_pose());
          },
          "The goal pose (x, y, theta) the run is judged against.");

  m.def("run", &run_python, "scenario"_a = "", "overrides"_a = py::dict(), "out"_a = py::none(),
        "write_outputs"_a = true, "runs_base"_a = "runs", "controller"_a = py::none(),
        "Runs a scenario (file or built-in name, '' = default) in simulation, as `visnav run`.\n"
        "overrides: {'robot.start.x': -1, ...} (as --set). controller: a callable obs -> (v, "
        "omega) | (v, omega, status) | {'v', 'omega', 'status', 'phase'} run in place of the "
        "system's (obs as Simulation's, dict keys as Simulation.step's arguments; its reset() is "
        "called first when it has one). Returns "
        "{'metrics': metrics.json as a dict, 'success' (judged on the truth), 'run_folder', "
        "'report'} (folder and report None without outputs).");
  m.def("sweep", &sweep, "scenario"_a = "", "starts"_a = 0, "overrides"_a = py::dict(),
        "faults"_a = "", "seed"_a = 1, "controller"_a = py::none(), "jobs"_a = 0,
        "out"_a = py::none(), "domain"_a = py::none(),
        "The scenario from `starts` random starts of its `sweep:` domain (0: its own count; "
        "domain 'x0:x1,y0:y1,th0:th1' in m and degrees instead, as --domain), as `visnav sweep`: "
        "{'summary' (rate, Wilson interval, error quantiles, checks), 'runs'}. "
        "faults: a fault profile ('standard'); controller: a Python controller as in run() "
        "(its reset() before each start; runs one at a time); out: write the sweep folder.");
  m.def("dataset", &dataset, "scenario"_a, "n"_a, "overrides"_a = py::dict(), "seed"_a = 1,
        "teacher"_a = py::none(), "images"_a = true, "domain"_a = py::none(),
        "n samples from random starts of the scenario's `sweep:` domain (or of domain "
        "'x0:x1,y0:y1,th0:th1', m and degrees), as visnav.sweep draws them from seed: the first "
        "frame at each start and what the system's perception made "
        "of it, with the truth and a teacher's command. Returns {'images' (n x H x W x 3 uint8, "
        "unless images=False), 'points', 'depths', 'true_points' (lists of N x 2 / N arrays), "
        "'valid' (n), 'poses' (true, n x 3), 'goal_in_robot' (the goal in the robot frame, "
        "dx dy dtheta: the learned servo's label), 'odometry', 'commands' (n x 2: the system's "
        "controller, or teacher(obs) -> command as in run())}.");
  m.def("servo_features", &servo_features, "points"_a,
        "The learned servo's 24-value network input from its 8 image points (8 x 2 px: square "
        "A TL TR BR BL, then square B): u, v and the apparent vertical edge length per point.");
}

}  // namespace visnav::python
