// The ROS 1 layer without a roscore: message conversions (CameraInfo both ways and its errors,
// image encodings) and bags (what BagRecorder writes, BagCamera reads back exactly). C++17, as
// the files that include ROS message headers (include/visnav/ros/step_view.hpp).
#include <gtest/gtest.h>
#include <rosbag/bag.h>

#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>

#include "visnav/core/error.hpp"
#include "visnav/ros/bag.hpp"
#include "visnav/ros/messages.hpp"

using namespace visnav;
namespace fs = std::filesystem;

namespace {

camera::CameraCalibration calibration() {
  camera::CameraCalibration c;
  c.intrinsics = camera::Intrinsics{300.5, 301.25, 159.5, 119.75, 320, 240};
  c.distortion.k = {-0.1, 0.01, 0.001, -0.002, 0.0005};
  return c;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / ("visnav_ros_test_" + std::to_string(::getpid()) + name);
}

cv::Mat noise_image(int seed, int w = 320, int h = 240) {
  cv::Mat m(h, w, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  return m;
}

}  // namespace

TEST(RosMessages, CameraInfoRoundTrip) {
  const camera::CameraCalibration c = calibration();
  const sensor_msgs::CameraInfo info = ros1::camera_info_msg(c, 0.25);
  EXPECT_EQ(info.width, 320u);
  EXPECT_EQ(info.distortion_model, "plumb_bob");
  EXPECT_EQ(info.header.frame_id, ros1::kCameraFrame);
  EXPECT_DOUBLE_EQ((info.header.stamp - ros1::stamp_of(0.0)).toSec(), 0.25);
  const camera::CameraCalibration back = ros1::calibration_of(info);
  EXPECT_EQ(back.intrinsics.fx, c.intrinsics.fx);
  EXPECT_EQ(back.intrinsics.fy, c.intrinsics.fy);
  EXPECT_EQ(back.intrinsics.cx, c.intrinsics.cx);
  EXPECT_EQ(back.intrinsics.cy, c.intrinsics.cy);
  EXPECT_EQ(back.distortion.k, c.distortion.k);
}

TEST(RosMessages, MalformedCameraInfoNamesTheProblem) {
  const sensor_msgs::CameraInfo good = ros1::camera_info_msg(calibration(), 0);
  auto with = [&](const std::function<void(sensor_msgs::CameraInfo&)>& edit) {
    sensor_msgs::CameraInfo i = good;
    edit(i);
    return message_of([&] { ros1::calibration_of(i); });
  };
  EXPECT_NE(with([](auto& i) { i.K.fill(0); }).find("K is zero"), std::string::npos);
  EXPECT_NE(with([](auto& i) { i.width = 0; }).find("camera_info"), std::string::npos);
  EXPECT_NE(with([](auto& i) { i.distortion_model = "equidistant"; }).find("equidistant"),
            std::string::npos);
  EXPECT_NE(with([](auto& i) { i.D.resize(3); }).find("3 entries"), std::string::npos);
  EXPECT_NE(with([](auto& i) { i.K[0] = std::nan(""); }).find("not finite"), std::string::npos);
  // No D at all (an uncalibrated or rectified driver): no distortion.
  sensor_msgs::CameraInfo bare = good;
  bare.D.clear();
  bare.distortion_model.clear();
  EXPECT_TRUE(ros1::calibration_of(bare).distortion.is_zero());

  EXPECT_EQ(message_of([&] { ros1::check_image_matches(good, 640, 480, "/camera_info"); }),
            "/camera_info: camera_info says 320x240, the image is 640x480");
  EXPECT_EQ(message_of([&] { ros1::check_image_matches(good, 320, 240, "/camera_info"); }),
            "(no error)");
}

TEST(RosMessages, ImagesOfEveryEightBitEncodingComeBackBgr) {
  const cv::Mat bgr = noise_image(3, 8, 6);
  sensor_msgs::Image m = ros1::image_msg(bgr, 0, "cam");
  EXPECT_EQ(m.encoding, "bgr8");
  EXPECT_EQ(cv::norm(ros1::bgr_image(m), bgr, cv::NORM_INF), 0);
  // rgb8: the channels are swapped back.
  m.encoding = "rgb8";
  const cv::Mat swapped = ros1::bgr_image(m);
  EXPECT_EQ(swapped.at<cv::Vec3b>(2, 3)[0], bgr.at<cv::Vec3b>(2, 3)[2]);
  m.encoding = "mono16";
  EXPECT_NE(message_of([&] { ros1::bgr_image(m); }).find("'mono16' is not supported"),
            std::string::npos);
  m = ros1::image_msg(bgr, 0, "cam");
  m.data.resize(10);  // truncated
  EXPECT_NE(message_of([&] { ros1::bgr_image(m); }).find("do not hold it"), std::string::npos);
}

TEST(RosBag, WhatTheRecorderWritesTheCameraReadsBack) {
  const fs::path path = temp("round.bag");
  ros1::BagRecorder::Options o;
  o.system = "test";
  o.camera = calibration();
  o.goal_image = noise_image(99);
  std::vector<cv::Mat> images;
  std::vector<geometry::Pose2> odometry;
  {
    ros1::BagRecorder rec(path.string(), o);
    for (int k = 0; k < 6; ++k) {
      camera::Frame f;
      f.image = noise_image(k);
      f.stamp = k * 0.05;
      images.push_back(f.image);
      ros1::StepView v;
      v.t = k * 0.05;
      v.frame = k == 3 ? nullptr : &f;  // a step without a frame
      v.odometry = {0.1 * k, -0.02 * k, 0.3 - 0.07 * k};
      v.commanded = {0.2, -0.1};
      v.points = {{10.0, 20.0}, {30.0, 40.0}};
      odometry.push_back(v.odometry);
      rec.record(v);
    }
  }
  ros1::BagCamera cam(path.string());
  EXPECT_EQ(cam.topic(), "/camera/image_raw");
  EXPECT_EQ(cam.size(), 5u);
  ASSERT_TRUE(cam.calibration());
  EXPECT_EQ(cam.calibration()->intrinsics.fx, o.camera.intrinsics.fx);
  EXPECT_EQ(cv::norm(cam.goal_image(), o.goal_image, cv::NORM_INF), 0);
  EXPECT_FALSE(cam.odometry());  // before the first image
  for (int k : {0, 1, 2, 4, 5}) {
    SCOPED_TRACE(k);
    const auto f = cam.grab();
    ASSERT_TRUE(f);
    EXPECT_EQ(f->stamp, k * 0.05);  // exact: integer nanoseconds from the same epoch
    EXPECT_EQ(cv::norm(f->image, images[k], cv::NORM_INF), 0);
    EXPECT_TRUE(f->right.empty());
    const auto pose = cam.odometry();
    ASSERT_TRUE(pose);
    EXPECT_EQ(pose->x, odometry[k].x);
    EXPECT_NEAR(pose->theta, odometry[k].theta, 1e-15);
  }
  EXPECT_FALSE(cam.grab());
  fs::remove(path);
}

TEST(RosBag, StereoPairsArePaired) {
  const fs::path path = temp("stereo.bag");
  {
    ros1::BagRecorder::Options o;
    o.camera = calibration();
    ros1::BagRecorder rec(path.string(), o);
    for (int k = 0; k < 3; ++k) {
      camera::Frame f;
      f.image = noise_image(k);
      f.right = noise_image(100 + k);
      f.stamp = k * 0.1;
      ros1::StepView v;
      v.t = f.stamp;
      v.frame = &f;
      rec.record(v);
    }
  }
  ros1::BagCamera cam(path.string());
  EXPECT_EQ(cam.topic(), "/stereo/left/image_raw");
  for (int k = 0; k < 3; ++k) {
    const auto f = cam.grab();
    ASSERT_TRUE(f);
    EXPECT_EQ(cv::norm(f->right, noise_image(100 + k), cv::NORM_INF), 0);
  }
  EXPECT_FALSE(cam.grab());
  fs::remove(path);
}

TEST(RosBag, BadBagsAreOneClearError) {
  EXPECT_NE(message_of([] { ros1::BagCamera("/no/such.bag"); }).find("no such file"),
            std::string::npos);
  const fs::path text = temp("text.bag");
  std::ofstream(text) << "not a bag\n";
  EXPECT_NE(message_of([&] { ros1::BagCamera(text.string()); }).find("cannot be read as a ROS bag"),
            std::string::npos);
  const fs::path empty = temp("empty.bag");
  {
    rosbag::Bag b(empty.string(), rosbag::bagmode::Write);
    b.write("/cmd_vel", ros1::stamp_of(0), ros1::twist_msg({0.1, 0}));
  }
  EXPECT_NE(message_of([&] { ros1::BagCamera(empty.string()); }).find("image topics: none"),
            std::string::npos);
  ros1::BagCamera::Options o;
  o.topic = "/nope";
  EXPECT_NE(message_of([&] { ros1::BagCamera(empty.string(), o); }).find("no image topic '/nope'"),
            std::string::npos);
  EXPECT_NE(
      message_of([] { ros1::BagRecorder("/no/such/dir/x.bag", {}); }).find("cannot be written"),
      std::string::npos);
  fs::remove(text);
  fs::remove(empty);
}
