// The searched object (vision/object_search) on rendered outdoor pairs: learned from one sample
// image, found in both images, located in 3-D; not found where it is not.
#include "visnav/vision/object_search.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "visnav/core/error.hpp"
#include "visnav/core/rng.hpp"
#include "visnav/sim/outdoor_scene.hpp"
#include "visnav/sim/renderer.hpp"

namespace visnav::sim {
namespace {

constexpr double kBaseline = 0.12, kF = 400.0;
constexpr int kW = 640, kH = 480;

OutdoorSceneOptions scene_options(bool ball) {
  OutdoorSceneOptions o;
  o.random_obstacles = 12;
  o.corridor_half_width_m = 1.5;
  o.ball = ball;
  o.ball_xy = {5.0, 0.6};
  return o;
}

struct Pair {
  cv::Mat left, right;
  Eigen::Isometry3d world_T_left;
};

Pair render(const OutdoorScene& scene, double x, double y, double yaw) {
  RenderOptions ro;
  ro.noise_sigma = 1.0;
  Renderer renderer(camera::PinholeCamera(camera::Intrinsics{kF, kF, 319.5, 239.5, kW, kH}), ro);
  Rng rng(3);
  Pair p;
  p.world_T_left = camera_pose_on_ground(scene, x, y, yaw, 0.6, 0.12);
  render_stereo_pair(renderer, scene.world, p.world_T_left, kBaseline, p.left, p.right, nullptr,
                     &rng);
  return p;
}

// The "one sample image": the ball seen from 1.5 m, its bounding box cut out.
cv::Mat sample_image(const OutdoorScene& scene) {
  const Pair close = render(scene, 3.5, 0.6, 0.0);
  const vision::ObjectBlob where = vision::find_object(
      close.left, vision::learn_object(close.left(cv::Rect(300, 220, 40, 40)).clone()));
  EXPECT_TRUE(where.found);
  return close.left(where.box).clone();
}

vision::ObjectModel sample_model(const OutdoorScene& scene) {
  return vision::learn_object(sample_image(scene));
}

TEST(ObjectSearch, FoundInBothImagesAndLocatedInThreeD) {
  const OutdoorScene scene = make_outdoor_scene(scene_options(true));
  const vision::ObjectModel model = sample_model(scene);
  const vision::StereoGeometry geometry{kF, kBaseline, 319.5, 239.5};
  const Eigen::Vector3d truth(5.0, 0.6, scene.ground_height(5.0, 0.6) + 0.25);
  for (const auto& [x, y, yaw] : {std::tuple{0.0, 0.0, 0.0}, std::tuple{1.0, -1.0, 0.3},
                                  std::tuple{2.0, 1.5, -0.3}}) {
    const Pair p = render(scene, x, y, yaw);
    const vision::StereoObject o = vision::locate_object(p.left, p.right, model, geometry);
    ASSERT_TRUE(o.found) << o.reason << " from " << x << "," << y;
    const Eigen::Vector3d world = p.world_T_left * o.position_camera;
    const double distance = (truth - p.world_T_left.translation()).norm();
    std::printf("ball from (%.1f, %.1f, %.1f rad), %.2f m: disparity %.2f px, error %.3f m\n", x, y,
                yaw, distance, o.disparity_px, (world - truth).norm());
    EXPECT_LT((world - truth).norm(), 0.05 * distance);  // 5 % of the range
    // The rough position from the left blob's size alone (for a ball seen by one camera).
    const Eigen::Vector3d rough = p.world_T_left * o.left_position_camera;
    std::printf("  from its apparent size alone: error %.3f m\n", (rough - truth).norm());
    EXPECT_LT((rough - truth).norm(), 0.2 * distance);
  }
}

TEST(ObjectSearch, AbsentObjectAndOneEyedRedPatchAreRejected) {
  const OutdoorScene with = make_outdoor_scene(scene_options(true));
  const cv::Mat sample = sample_image(with);
  const vision::ObjectModel model = vision::learn_object(sample);
  const vision::StereoGeometry geometry{kF, kBaseline, 319.5, 239.5};
  cv::Mat patch;
  cv::resize(sample, patch, {30, 30});
  const OutdoorScene without = make_outdoor_scene(scene_options(false));
  Pair p = render(without, 0.0, 0.0, 0.0);
  vision::StereoObject o = vision::locate_object(p.left, p.right, model, geometry);
  EXPECT_FALSE(o.found);
  EXPECT_STREQ(o.reason, "not in left");
  // A red patch in the left image only (a reflection, a glitch): no stereo confirmation.
  patch.copyTo(p.left(cv::Rect(305, 285, 30, 30)));
  o = vision::locate_object(p.left, p.right, model, geometry);
  EXPECT_TRUE(o.left.found);
  EXPECT_FALSE(o.found);
  EXPECT_STREQ(o.reason, "not in right");
  // Control: the same patch in both, shifted by 10 px, is confirmed at Z = f b / 10.
  patch.copyTo(p.right(cv::Rect(295, 285, 30, 30)));
  o = vision::locate_object(p.left, p.right, model, geometry);
  EXPECT_TRUE(o.found) << o.reason;
  EXPECT_NEAR(o.disparity_px, 10.0, 0.5);
  EXPECT_GT(o.size_ratio, 0.5);
  // The same patch 40 px apart is 1.2 m away, where the ball would be four times its size: a
  // red spot on a nearer obstacle's texture (seed 37 of the exploration), not the ball.
  Pair near = render(without, 0.0, 0.0, 0.0);
  patch.copyTo(near.left(cv::Rect(305, 285, 30, 30)));
  patch.copyTo(near.right(cv::Rect(265, 285, 30, 30)));
  o = vision::locate_object(near.left, near.right, model, geometry);
  EXPECT_FALSE(o.found);
  EXPECT_STREQ(o.reason, "size disagrees with its range");
  EXPECT_LT(o.size_ratio, 0.3);
  vision::ObjectDetectionOptions no_size_check;
  no_size_check.min_size_ratio = 0.0;
  EXPECT_TRUE(vision::locate_object(near.left, near.right, model, geometry, no_size_check).found);
  // Half of it hidden in the right image (a nearer obstacle's edge): its centroids would give a
  // disparity 7 px off, so no position is given.
  Pair q = render(without, 0.0, 0.0, 0.0);
  patch.copyTo(q.left(cv::Rect(305, 285, 30, 30)));
  patch(cv::Rect(0, 0, 15, 30)).copyTo(q.right(cv::Rect(295, 285, 15, 30)));
  o = vision::locate_object(q.left, q.right, model, geometry);
  EXPECT_TRUE(o.left.found && o.right.found);
  EXPECT_FALSE(o.found);
  EXPECT_STREQ(o.reason, "partly hidden in one view");
}

// The paper's hue histogram (section 4.3) against ours (hue and saturation): a paler red patch
// of the ball's hue is the object for the hue model only, and so are red bricks; the blob's
// probability (Fig. 12-B) is the mean back-projection over it.
TEST(ObjectSearch, HueHistogramIgnoresSaturation) {
  const OutdoorScene scene = make_outdoor_scene(scene_options(true));
  const cv::Mat sample = sample_image(scene);
  vision::ObjectModelOptions hue_only;
  hue_only.histogram = vision::ObjectHistogram::kHue;
  const vision::ObjectModel hue = vision::learn_object(sample, hue_only);
  const vision::ObjectModel hue_sat = vision::learn_object(sample);
  EXPECT_EQ(hue.histogram.dims, 2);  // OpenCV keeps a 1-D histogram as N x 1
  EXPECT_EQ(hue.histogram.cols, 1);
  EXPECT_EQ(hue.histogram.rows, 30);
  EXPECT_EQ(hue_sat.histogram.cols, 32);
  // The sample's median hue at saturation 80 (the ball's is about 200) and full value.
  cv::Mat hsv;
  cv::cvtColor(sample, hsv, cv::COLOR_BGR2HSV);
  std::vector<int> hues;
  for (int y = 0; y < hsv.rows; ++y)
    for (int x = 0; x < hsv.cols; ++x)
      if (hsv.at<cv::Vec3b>(y, x)[1] > 150) hues.push_back(hsv.at<cv::Vec3b>(y, x)[0]);
  ASSERT_FALSE(hues.empty());
  std::nth_element(hues.begin(), hues.begin() + hues.size() / 2, hues.end());
  cv::Mat pale_hsv(30, 30, CV_8UC3, cv::Scalar(hues[hues.size() / 2], 80, 230)), pale;
  cv::cvtColor(pale_hsv, pale, cv::COLOR_HSV2BGR);
  const Pair without = render(make_outdoor_scene(scene_options(false)), 0.0, 0.0, 0.0);
  cv::Mat image = without.left.clone();
  pale.copyTo(image(cv::Rect(305, 285, 30, 30)));
  const vision::ObjectBlob by_hue = vision::find_object(image, hue);
  EXPECT_TRUE(by_hue.found);
  EXPECT_GT(by_hue.probability, 0.25);
  EXPECT_LE(by_hue.probability, 1.0);
  EXPECT_FALSE(vision::find_object(image, hue_sat).found);  // the control: saturation differs
  // The ball itself, 5 m ahead: ours finds it in both images; the hue histogram also takes the
  // red brick boxes (their hue is the ball's), and one of them, larger, is its blob instead.
  const vision::StereoGeometry geometry{kF, kBaseline, 319.5, 239.5};
  const Pair p = render(scene, 0.0, 0.0, 0.0);
  const vision::StereoObject ours = vision::locate_object(p.left, p.right, hue_sat, geometry);
  ASSERT_TRUE(ours.found) << ours.reason;
  EXPECT_GT(ours.left.probability, 0.25);
  const vision::StereoObject paper = vision::locate_object(p.left, p.right, hue, geometry);
  ASSERT_TRUE(paper.left.found);
  EXPECT_GT(paper.left.area_px, 2 * ours.left.area_px);
  EXPECT_FALSE(paper.left.box.contains(cv::Point(static_cast<int>(ours.left.centroid.x()),
                                                 static_cast<int>(ours.left.centroid.y()))));
  EXPECT_FALSE(paper.found);
}

TEST(ObjectSearch, BadInputIsAnError) {
  EXPECT_THROW(vision::learn_object(cv::Mat(50, 50, CV_8UC3, cv::Scalar(128, 128, 128))), Error);
  EXPECT_THROW(vision::learn_object(cv::Mat(50, 50, CV_8U, cv::Scalar(0))), Error);
  EXPECT_THROW(vision::learn_object(cv::Mat()), Error);
  const vision::ObjectModel m =
      vision::learn_object(cv::Mat(20, 20, CV_8UC3, cv::Scalar(0, 0, 255)));
  EXPECT_THROW(vision::locate_object(cv::Mat(10, 10, CV_8UC3), cv::Mat(10, 12, CV_8UC3), m,
                                     {kF, kBaseline, 5, 5}),
               Error);
  EXPECT_THROW(vision::find_object(cv::Mat(10, 10, CV_8UC3), vision::ObjectModel{}), Error);
}

}  // namespace
}  // namespace visnav::sim
