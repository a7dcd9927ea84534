#include "visnav/runtime/simulation.hpp"

#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>

#include "visnav/core/error.hpp"
#include "visnav/io/frame_writer.hpp"
#include "visnav/io/run_folder.hpp"
#include "visnav/runtime/run_log.hpp"
#include "visnav/runtime/run_outputs.hpp"

namespace visnav::runtime {

/// What every step leaves behind: the log, the run folder's video and frames, the progress.
struct Simulation::Recorder {
  RunLog log;
  std::unique_ptr<io::FrameWriter> frames;  ///< raw frames for `visnav drive` replays
};

RunOptions run_options(const Scenario& scenario) {
  RunOptions o;
  o.dt = scenario.run.dt;
  o.max_time = scenario.run.max_time;
  o.settle_steps = scenario.run.settle_steps;
  o.lost_timeout_s = scenario.run.lost_timeout_s;
  return o;
}

Simulation::Simulation(const Scenario& scenario, const RunScenarioOptions& options)
    : scenario_(scenario),
      options_(options),
      pipeline_(make_pipeline(scenario)),
      recorder_(std::make_unique<Recorder>()) {
  if (options_.write_outputs) {
    result_.run_folder = options_.out_dir.empty()
                             ? io::make_run_folder(options_.runs_base, scenario_.name)
                             : options_.out_dir;
    std::filesystem::create_directories(result_.run_folder);
    outputs_ = std::make_unique<RunOutputs>(result_.run_folder, scenario_, *pipeline_);
    if (scenario_.run.save_frames) {
      recorder_->frames = std::make_unique<io::FrameWriter>(result_.run_folder + "/frames");
      if (!pipeline_->goal_image().empty())
        require(cv::imwrite(result_.run_folder + "/goal.png", pipeline_->goal_image()),
                "{}/goal.png: cannot be written", result_.run_folder);
    }
  }
  loop_ = pipeline_->loop();
  system_controller_ = loop_.controller;
  if (options_.controller) {
    controller_ = options_.controller(scenario_, *pipeline_);
    require(controller_ != nullptr, "{}: the controller factory made no controller",
            scenario_.name);
    loop_.controller = controller_.get();
  }
  const double max_time = scenario_.run.max_time;
  loop_.on_step = [this, max_time](const StepRecord& rec) {
    recorder_->log.add(rec, scenario_.drive);
    if (outputs_) outputs_->on_step(rec);
    if (recorder_->frames && rec.frame) recorder_->frames->write(*rec.frame);
    if (options_.on_step) options_.on_step(*pipeline_, rec);
    if (options_.progress && rec.step % 5 == 0)
      options_.progress(std::min(1.0, rec.t / max_time),
                        fmt::format("t={:.1f}s {}", rec.t, rec.control ? rec.control->phase : ""));
  };
  stepper_ = std::make_unique<LoopStepper>(loop_, run_options(scenario_));
}

Simulation::~Simulation() = default;

bool Simulation::observe() {
  system_output_.reset();
  return !finished_ && stepper_->observe();
}

const control::ControlOutput& Simulation::system_output() {
  if (!system_output_) {
    const LoopStepper& s = *stepper_;
    if (s.settling()) {
      // The loop no longer asks its controller once it has finished: neither does this.
      control::ControlOutput out;
      out.phase = "stopped";
      out.status = s.result().status;
      system_output_ = out;
    } else {
      system_output_ = system_controller_->step(s.observation(), s.estimate(), s.time());
    }
  }
  return *system_output_;
}

void Simulation::act(const control::ControlOutput* given) {
  require(!finished_, "{}: the simulation has finished", scenario_.name);
  if (!given && !controller_ && system_output_) given = &*system_output_;
  stepper_->act(given);
}

RunScenarioResult Simulation::finish() {
  require(!finished_, "{}: the simulation has already finished", scenario_.name);
  finished_ = true;
  const RunResult run = stepper_->finish();
  result_.metrics = pipeline_->metrics(run, recorder_->log);
  result_.success = result_.metrics["success"].get<bool>();
  if (outputs_) {
    outputs_->finish(recorder_->log, result_.metrics);
    result_.report = outputs_->report_path();
  }
  return result_;
}

const RunLog& Simulation::log() const { return recorder_->log; }

geometry::Pose2 Simulation::true_pose() const {
  require(static_cast<bool>(loop_.ground_truth), "{}: this pipeline has no ground truth",
          scenario_.name);
  return loop_.ground_truth();
}

std::vector<Eigen::Vector2d> Simulation::true_image_points() const {
  std::vector<Eigen::Vector2d> points;
  const auto& posters = pipeline_->world().posters();
  if (posters.empty()) return points;
  const Eigen::Isometry3d camera_T_world = pipeline_->world_T_camera(true_pose()).inverse();
  const double t = stepper_->time();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const sim::Poster& poster : posters) {
    for (const Eigen::Vector3d& corner : poster.corners_at(t)) {
      const Eigen::Vector3d p = camera_T_world * corner;
      points.push_back(p.z() > 1e-9 ? pipeline_->camera_model().project(p)
                                    : Eigen::Vector2d(nan, nan));
    }
  }
  return points;
}

}  // namespace visnav::runtime
