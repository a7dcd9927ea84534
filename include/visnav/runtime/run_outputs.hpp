#pragma once
// The run folder: trajectory.csv, features.csv, SVG plots, camera video, report.html and
// metrics.json (written last, atomically, so a folder with metrics.json is complete).
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "visnav/io/video.hpp"
#include "visnav/runtime/pipeline.hpp"

namespace visnav::runtime {

/// The camera view as the report's video shows it: the desired points (crosses), the observed
/// ones (circles, joined to their desired point) or, without a valid observation, its status.
cv::Mat annotate_view(const cv::Mat& image, const vision::Observation* obs,
                      const std::vector<Eigen::Vector2d>& desired);

class RunOutputs {
 public:
  RunOutputs(std::string folder, const Scenario& scenario, const Pipeline& pipeline);
  /// Records the camera view (video, first and last frames) of one step.
  void on_step(const StepRecord& rec);
  /// Writes everything else once the run is over.
  void finish(const RunLog& log, const nlohmann::json& metrics);
  std::string report_path() const { return folder_ + "/report.html"; }

 private:

  std::string folder_;
  Scenario scenario_;
  const Pipeline& pipeline_;
  camera::PinholeCamera camera_;
  std::vector<Eigen::Vector2d> desired_;
  std::unique_ptr<io::VideoRecorder> video_;
  cv::Mat first_, last_;
};

}  // namespace visnav::runtime
