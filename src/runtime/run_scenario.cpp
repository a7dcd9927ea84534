#include "visnav/runtime/run_scenario.hpp"

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/io/frame_writer.hpp"
#include "visnav/io/json_io.hpp"
#include "visnav/io/run_folder.hpp"
#include "visnav/runtime/build_world.hpp"
#include "visnav/runtime/pipeline.hpp"
#include "visnav/runtime/run_log.hpp"
#include "visnav/runtime/run_outputs.hpp"

namespace visnav::runtime {

RunScenarioResult run_scenario(const Scenario& scenario, const RunScenarioOptions& options) {
  const std::unique_ptr<Pipeline> pipeline_ptr = make_pipeline(scenario);
  Pipeline& pipeline = *pipeline_ptr;

  RunScenarioResult result;
  std::unique_ptr<RunOutputs> outputs;
  if (options.write_outputs) {
    result.run_folder = options.out_dir.empty()
                            ? io::make_run_folder(options.runs_base, scenario.name)
                            : options.out_dir;
    std::filesystem::create_directories(result.run_folder);
    outputs = std::make_unique<RunOutputs>(result.run_folder, scenario, pipeline);
  }
  // Raw frames for `visnav drive` replays: frames/ and the goal image beside it.
  std::unique_ptr<io::FrameWriter> frames;
  if (options.write_outputs && scenario.run.save_frames) {
    frames = std::make_unique<io::FrameWriter>(result.run_folder + "/frames");
    if (!pipeline.goal_image().empty())
      require(cv::imwrite(result.run_folder + "/goal.png", pipeline.goal_image()),
              "{}/goal.png: cannot be written", result.run_folder);
  }

  RunLog log;
  Loop loop = pipeline.loop();
  const double max_time = scenario.run.max_time;
  loop.on_step = [&](const StepRecord& rec) {
    log.add(rec, scenario.drive);
    if (outputs) outputs->on_step(rec);
    if (frames && rec.frame) frames->write(*rec.frame);
    if (options.progress && rec.step % 5 == 0)
      options.progress(std::min(1.0, rec.t / max_time),
                       fmt::format("t={:.1f}s {}", rec.t, rec.control ? rec.control->phase : ""));
  };
  RunOptions run_options;
  run_options.dt = scenario.run.dt;
  run_options.max_time = max_time;
  run_options.settle_steps = scenario.run.settle_steps;
  run_options.lost_timeout_s = scenario.run.lost_timeout_s;
  const RunResult run = run_loop(loop, run_options);

  result.metrics = pipeline.metrics(run, log);
  result.success = result.metrics["success"].get<bool>();
  if (outputs) {
    outputs->finish(log, result.metrics);
    result.report = outputs->report_path();
  }
  return result;
}

}  // namespace visnav::runtime
