#include "visnav/sim/faults.hpp"

#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"

namespace visnav::sim {

namespace {
void check_probability(double p, const char* name) {
  require(std::isfinite(p) && p >= 0.0 && p < 1.0, "faults.{} must be in [0, 1), got {}", name, p);
}
}  // namespace

bool CameraFaults::any() const {
  return drop_probability > 0 || latency_spike_probability > 0 || blur_probability > 0 ||
         noise_burst_probability > 0;
}

void CameraFaults::validate() const {
  check_probability(drop_probability, "drop_probability");
  check_probability(latency_spike_probability, "latency_spike_probability");
  check_probability(blur_probability, "blur_probability");
  check_probability(noise_burst_probability, "noise_burst_probability");
  require(drop_burst_frames >= 1 && drop_burst_frames <= 10000,
          "faults.drop_burst_frames must be 1..10000, got {}", drop_burst_frames);
  require(drop_burst_max_frames == 0 ||
              (drop_burst_max_frames >= drop_burst_frames && drop_burst_max_frames <= 10000),
          "faults.drop_burst_max_frames must be 0 (fixed length) or drop_burst_frames ({})..10000, "
          "got {}",
          drop_burst_frames, drop_burst_max_frames);
  require(latency_spike_frames >= 1 && latency_spike_frames <= 1000,
          "faults.latency_spike_frames must be 1..1000, got {}", latency_spike_frames);
  require(std::isfinite(blur_px) && blur_px >= 1 && blur_px <= 200,
          "faults.blur_px must be 1..200, got {}", blur_px);
  require(std::isfinite(noise_burst_sigma) && noise_burst_sigma >= 0 && noise_burst_sigma <= 255,
          "faults.noise_burst_sigma must be 0..255, got {}", noise_burst_sigma);
}

void RobotFaults::validate() const {
  check_probability(command_loss_probability, "command_loss_probability");
}

Faults standard_fault_profile() {
  Faults f;
  // 10 % of the frames dropped, in bursts of 1-5 frames (uniform, mean 3). After each delivered
  // frame a burst starts with probability p (and a burst is followed by a delivered frame), so
  // per delivered frame 3p frames are dropped: the dropped fraction is 3p / (1 + 3p) = 0.1,
  // p = 1/27 = 0.037 (checked over 100000 frames by the sim tests).
  f.camera.drop_probability = 1.0 / 27.0;
  f.camera.drop_burst_frames = 1;
  f.camera.drop_burst_max_frames = 5;
  // 2 % of the frames start a latency spike (3 frames delivered 3 frames old: ~6 % stale), 2 %
  // are motion blurred (7 px) and 2 % get a noise burst (sigma 25): rare events, as the issue
  // states them, each of which a system meets several times in a run of a few hundred frames.
  f.camera.latency_spike_probability = 0.02;
  f.camera.latency_spike_frames = 3;
  f.camera.blur_probability = 0.02;
  f.camera.blur_px = 7.0;
  f.camera.noise_burst_probability = 0.02;
  f.camera.noise_burst_sigma = 25.0;
  f.robot.command_loss_probability = 0.02;
  f.outlier_match_fraction = 0.3;
  return f;
}

const std::vector<std::pair<std::string, Faults>>& fault_profiles() {
  static const std::vector<std::pair<std::string, Faults>> profiles = {
      {"none", Faults{}}, {"standard", standard_fault_profile()}};
  return profiles;
}

FaultyCamera::FaultyCamera(camera::CameraSource& inner, const CameraFaults& faults, Rng rng)
    : inner_(inner), faults_(faults), rng_(rng) {
  faults_.validate();
}

std::optional<camera::Frame> FaultyCamera::grab() {
  std::optional<camera::Frame> f = inner_.grab();
  if (!f) return f;
  history_.push_back(*f);
  while (static_cast<int>(history_.size()) > faults_.latency_spike_frames + 1) history_.pop_front();
  // Each fault draws every frame, so one fault's settings do not shift another's random stream.
  const bool drop = rng_.uniform() < faults_.drop_probability;
  const bool spike = rng_.uniform() < faults_.latency_spike_probability;
  const bool blur = rng_.uniform() < faults_.blur_probability;
  const bool noise = rng_.uniform() < faults_.noise_burst_probability;
  // A burst starts only after a delivered frame, so bursts never merge into a longer gap. Its
  // length is drawn only when it varies (fixed-length runs keep their random stream).
  if (drop_left_ == 0 && drop && !after_burst_) {
    const int extra = faults_.longest_burst() - faults_.drop_burst_frames;
    drop_left_ = faults_.drop_burst_frames +
                 (extra > 0 ? static_cast<int>(rng_.index(static_cast<std::uint64_t>(extra) + 1)) : 0);
  }
  after_burst_ = drop_left_ > 0;
  if (drop_left_ > 0) {
    --drop_left_;
    ++dropped_;
    return std::nullopt;
  }
  if (spike_left_ == 0 && spike) spike_left_ = faults_.latency_spike_frames;
  if (spike_left_ > 0) {
    --spike_left_;
    ++stale_;
    f = history_.front();  // an old frame, with its old stamp
  }
  // Blur and noise hit every image of the frame: both of a stereo pair (the same motion blurs
  // both, each sensor has its own noise).
  for (cv::Mat* image : {&f->image, &f->right}) {
    if (image->empty() || !(blur || noise)) continue;
    *image = image->clone();  // the history keeps the clean frame
    if (blur) {
      const int k = std::max(1, static_cast<int>(std::lround(faults_.blur_px)));
      cv::blur(*image, *image, cv::Size(k, 1));
    }
    if (noise) add_noise(*image);
  }
  return f;
}

void FaultyCamera::add_noise(cv::Mat& image) {
  cv::Mat n(image.size(), CV_MAKETYPE(CV_32F, image.channels()));
  for (int y = 0; y < n.rows; ++y) {
    float* p = n.ptr<float>(y);
    for (int x = 0; x < n.cols * n.channels(); ++x)
      p[x] = static_cast<float>(rng_.normal(0.0, faults_.noise_burst_sigma));
  }
  cv::Mat img;
  image.convertTo(img, n.type());
  img += n;
  img.convertTo(image, image.type());
}

FaultyRobot::FaultyRobot(robot::Robot& inner, const RobotFaults& faults, Rng rng)
    : inner_(inner), faults_(faults), rng_(rng) {
  faults_.validate();
}

void FaultyRobot::command(const geometry::Twist2& twist) {
  if (lose()) {
    ++lost_;
    return;
  }
  inner_.command(twist);
}

void FaultyRobot::stop() {
  if (lose()) {
    ++lost_;
    return;
  }
  inner_.stop();
}

}  // namespace visnav::sim
