#include "visnav/runtime/run_outputs.hpp"

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <set>

#include "visnav/io/csv.hpp"
#include "visnav/io/json_io.hpp"
#include "visnav/io/plots.hpp"
#include "visnav/io/report.hpp"

namespace visnav::runtime {

namespace {
const cv::Scalar kCurrent(60, 220, 60), kDesired(40, 40, 255);
}

RunOutputs::RunOutputs(std::string folder, const Scenario& scenario, const Pipeline& pipeline)
    : folder_(std::move(folder)),
      scenario_(scenario),
      pipeline_(pipeline),
      camera_(pipeline.camera_model()),
      desired_(pipeline.desired_pixels()) {
  if (scenario_.run.video) {
    io::VideoRecorder::Options vo;
    vo.fps = 1.0 / scenario_.run.dt;
    video_ = std::make_unique<io::VideoRecorder>(folder_ + "/camera",
                                                 cv::Size(camera_.width(), camera_.height()), vo);
  }
}

cv::Mat annotate_view(const cv::Mat& image, const vision::Observation* obs,
                      const std::vector<Eigen::Vector2d>& desired) {
  cv::Mat out = image.channels() == 3 ? image.clone() : cv::Mat();
  if (out.empty()) cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  const int shift = 4;  // sub-pixel drawing
  auto pt = [&](const Eigen::Vector2d& p) {
    return cv::Point(cvRound(p.x() * (1 << shift)), cvRound(p.y() * (1 << shift)));
  };
  for (const auto& d : desired)
    cv::drawMarker(out, cv::Point(cvRound(d.x()), cvRound(d.y())), kDesired, cv::MARKER_CROSS, 9,
                   1);
  if (obs && obs->valid) {
    for (std::size_t i = 0; i < obs->points.size(); ++i) {
      cv::circle(out, pt(obs->points[i]), 3 << shift, kCurrent, 1, cv::LINE_AA, shift);
      if (i < desired.size())
        cv::line(out, pt(obs->points[i]), pt(desired[i]), kCurrent, 1, cv::LINE_AA, shift);
    }
  } else if (obs) {
    cv::putText(out, obs->status, {6, 16}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 255}, 1,
                cv::LINE_AA);
  }
  return out;
}

void RunOutputs::on_step(const StepRecord& rec) {
  if (!rec.frame) return;
  const cv::Mat view = annotate_view(rec.frame->image, rec.observation, desired_);
  if (first_.empty()) first_ = view;
  last_ = view;
  if (video_) video_->write(view);
}

namespace {

/// trajectory.csv: time, true and odometry poses, commanded and filtered (v, omega), wheels, phase.
void write_trajectory_csv(const RunLog& log, const std::string& path) {
  io::CsvWriter csv(path, {"t", "x", "y", "theta", "odom_x", "odom_y", "odom_theta", "v_desired",
                           "omega_desired", "v", "omega", "wheel_left", "wheel_right", "phase"});
  for (std::size_t i = 0; i < log.size(); ++i) {
    const auto& p = log.truth[i];
    const auto& o = log.odometry[i];
    csv.row(std::vector<io::CsvCell>{log.t[i], p.x, p.y, p.theta, o.x, o.y, o.theta,
                                     log.desired[i].v, log.desired[i].omega, log.commanded[i].v,
                                     log.commanded[i].omega, log.wheels[i].left,
                                     log.wheels[i].right, log.phase[i]});
  }
}

/// diagnostics.csv: what the perception and the controller measured at each step (epipoles,
/// scale, tracks, timings...): one column per diagnostic name any step logged, empty where a step
/// did not.
void write_diagnostics_csv(const RunLog& log, const std::string& path) {
  std::set<std::string> names;
  for (const auto& d : log.diagnostics)
    for (const auto& [name, value] : d) names.insert(name);
  std::vector<std::string> header{"t"};
  header.insert(header.end(), names.begin(), names.end());
  io::CsvWriter csv(path, header);
  for (std::size_t i = 0; i < log.size(); ++i) {
    std::vector<io::CsvCell> row{log.t[i]};
    for (const auto& name : names) {
      const auto it = log.diagnostics[i].find(name);
      row.emplace_back(it == log.diagnostics[i].end() ? io::CsvCell(std::string())
                                                      : io::CsvCell(it->second));
    }
    csv.row(row);
  }
}

/// features.csv: the image points, the desired ones and the feature error at each step.
void write_features_csv(const RunLog& log, const std::vector<Eigen::Vector2d>& desired,
                        const std::string& path) {
  const std::size_t n_points = desired.size();
  std::vector<std::string> header{"t", "valid"};
  for (std::size_t k = 0; k < n_points; ++k) {
    header.push_back(fmt::format("u{}", k));
    header.push_back(fmt::format("v{}", k));
  }
  for (std::size_t k = 0; k < n_points; ++k) {
    header.push_back(fmt::format("u{}_desired", k));
    header.push_back(fmt::format("v{}_desired", k));
  }
  header.push_back("feature_error_px");
  io::CsvWriter csv(path, header);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < log.size(); ++i) {
    std::vector<double> row{log.t[i], log.valid[i] ? 1.0 : 0.0};
    for (std::size_t k = 0; k < n_points; ++k) {
      const bool have = k < log.points[i].size();
      row.push_back(have ? log.points[i][k].x() : nan);
      row.push_back(have ? log.points[i][k].y() : nan);
    }
    for (const auto& d : desired) {
      row.push_back(d.x());
      row.push_back(d.y());
    }
    row.push_back(log.feature_error_px[i]);
    csv.row(row);
  }
}

/// The top view: true and odometry paths, start, goal, the world's targets and the end.
std::string path_plot(const RunLog& log, const geometry::Pose2& start, const geometry::Pose2& goal,
                      const sim::World& world) {
  std::vector<double> xs, ys, ox, oy;
  for (std::size_t i = 0; i < log.size(); ++i) {
    xs.push_back(log.truth[i].x);
    ys.push_back(log.truth[i].y);
    ox.push_back(log.odometry[i].x);
    oy.push_back(log.odometry[i].y);
  }
  std::vector<io::PlotMarker> markers{
      {"start", start.x, start.y, io::MarkerShape::kCircle, "#2a9d8f", ""},
      {"goal", goal.x, goal.y, io::MarkerShape::kStar, "#e63946", ""}};
  for (const auto& p : world.posters())
    markers.push_back(
        {"target", p.centre.x(), p.centre.y(), io::MarkerShape::kSquare, "#d62828", ""});
  if (!xs.empty())
    markers.push_back({"end", xs.back(), ys.back(), io::MarkerShape::kDiamond, "#264653", ""});
  return io::top_view_plot(
             {{"true path", xs, ys, "#264653", false}, {"odometry", ox, oy, "#8d99ae", true}},
             markers)
      .to_svg();
}

/// The image trajectories of the points against the desired ones (paper Fig. 4.4).
std::string image_plot(const RunLog& log, const std::vector<Eigen::Vector2d>& desired_points,
                       const camera::PinholeCamera& camera) {
  const std::size_t n_points = desired_points.size();
  std::vector<io::FeatureTrack> tracks(n_points);
  for (std::size_t i = 0; i < log.size(); ++i)
    for (std::size_t k = 0; k < n_points; ++k) {
      const bool have = k < log.points[i].size();
      tracks[k].us.push_back(have ? log.points[i][k].x() : std::nan(""));
      tracks[k].vs.push_back(have ? log.points[i][k].y() : std::nan(""));
    }
  std::vector<std::array<double, 2>> desired;
  for (const auto& d : desired_points) desired.push_back({d.x(), d.y()});
  return io::image_trajectories_plot(camera.width(), camera.height(), tracks, desired).to_svg();
}

/// The commanded (v, omega) after the safety filter and the controller's (paper Fig. 4.5).
std::string velocity_plot(const RunLog& log, const std::vector<io::PhaseBand>& phases) {
  std::vector<double> v, w, vd, wd;
  for (std::size_t i = 0; i < log.size(); ++i) {
    v.push_back(log.commanded[i].v);
    w.push_back(log.commanded[i].omega);
    vd.push_back(log.desired[i].v);
    wd.push_back(log.desired[i].omega);
  }
  io::TimeSeriesOptions vel_opt;
  vel_opt.title = "Commanded velocities (after the safety filter)";
  vel_opt.y_label = "v [m/s], omega [rad/s]";
  return io::time_series_plot(log.t,
                              {{"v", v, "#1d3557", false},
                               {"omega", w, "#e76f51", false},
                               {"v (controller)", vd, "#457b9d", true},
                               {"omega (controller)", wd, "#f4a261", true}},
                              phases, vel_opt)
      .to_svg();
}

}  // namespace

void RunOutputs::finish(const RunLog& log, const nlohmann::json& metrics) {
  namespace fs = std::filesystem;
  if (video_) video_->close();
  pipeline_.write_files(folder_);
  write_trajectory_csv(log, folder_ + "/trajectory.csv");
  write_diagnostics_csv(log, folder_ + "/diagnostics.csv");
  write_features_csv(log, desired_, folder_ + "/features.csv");

  // Plots: the top view (start, goal, target), the image trajectories (paper Fig. 4.4), the
  // feature error (Fig. 4.3), v and omega (Fig. 4.5).
  const std::string path_svg =
      path_plot(log, scenario_.start, pipeline_.goal_pose(), pipeline_.world());
  const std::string image_svg = image_plot(log, desired_, camera_);
  const auto phases = io::phase_bands(log.t, log.phase);
  io::TimeSeriesOptions fe_opt;
  fe_opt.title = "Feature error (RMS over the points)";
  fe_opt.y_label = "error [px]";
  const std::string error_svg =
      io::time_series_plot(log.t, {{"feature error", log.feature_error_px, "#e63946", false}},
                           phases, fe_opt)
          .to_svg();
  const std::string vel_svg = velocity_plot(log, phases);
  io::write_text_file_atomic(folder_ + "/path.svg", path_svg);
  io::write_text_file_atomic(folder_ + "/velocities.svg", vel_svg);

  std::vector<io::ReportSection> sections;
  sections.push_back({"Path", {path_svg}, {}, ""});
  sections.push_back({"Camera", {}, {{"first frame", first_}, {"last frame", last_}}, ""});
  if (!pipeline_.goal_image().empty())
    sections.back().images.push_back(
        {"goal image (desired view)", annotate_view(pipeline_.goal_image(), nullptr, desired_)});
  if (!desired_.empty()) {  // systems without tracked target points (epipolar homing) skip these
    sections.push_back({"Image features", {image_svg, error_svg}, {}, ""});
    io::write_text_file_atomic(folder_ + "/image_trajectories.svg", image_svg);
    io::write_text_file_atomic(folder_ + "/feature_error.svg", error_svg);
  }
  sections.push_back({"Velocities", {vel_svg}, {}, ""});
  const auto extra = pipeline_.extra_plots(log);
  if (!extra.empty()) {
    sections.push_back({scenario_.system, {}, {}, ""});
    for (const auto& [name, svg] : extra) {
      io::write_text_file_atomic(folder_ + "/" + name + ".svg", svg);
      sections.back().svgs.push_back(svg);
    }
  }
  const std::string video_name =
      video_ && video_->frames_written() > 0 ? fs::path(video_->path()).filename().string() : "";
  io::write_html_report(report_path(), "visnav run: " + scenario_.name, metrics, sections,
                        video_name);
  io::write_json_file(folder_ + "/metrics.json", metrics);
}

}  // namespace visnav::runtime
