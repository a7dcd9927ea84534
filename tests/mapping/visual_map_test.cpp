// The hybrid visual map's file, graph search and metric localisation on synthetic data (no
// rendering; retrieval on rendered images is tests/sim/visual_map_retrieval_test.cpp).
#include "visnav/mapping/visual_map.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "../support/temp_dir_test.hpp"
#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::mapping {
namespace {

using geometry::Pose2;

camera::Intrinsics camera320() { return {250.0, 250.0, 159.5, 119.5, 320, 240}; }

Eigen::Isometry3d mount() {
  // Camera 0.5 m up, optical axis along the robot's x (REP-103 body -> optical).
  return geometry::make_isometry(geometry::body_R_optical(), {0.1, 0.0, 0.5});
}

/// A map of three nodes on a line, random descriptors, some points NaN.
VisualMap synthetic_map() {
  std::mt19937 gen(3);
  std::uniform_real_distribution<float> d(0.f, 255.f);
  VisualMap m;
  m.intrinsics = camera320();
  m.robot_T_camera = mount();
  for (int i = 0; i < 3; ++i) {
    MapNode n;
    n.pose = {1.0 * i, 0.1 * i, 0.2 * i};
    n.true_pose = Pose2{1.0 * i + 5, -2.0, 0.2 * i + 0.01};
    const int k = 20 + i;
    n.descriptors = cv::Mat(k, 128, CV_32F);
    for (int r = 0; r < k; ++r) {
      for (int c = 0; c < 128; ++c) n.descriptors.at<float>(r, c) = std::round(d(gen));
      n.pixels.emplace_back(d(gen), d(gen) * 0.9);
      n.points.push_back(r % 3 == 0 ? Eigen::Vector3d::Constant(std::nan(""))
                                    : Eigen::Vector3d(d(gen) * 0.01, d(gen) * 0.02, 1.5));
    }
    n.image = cv::Mat(24, 32, CV_8UC3, cv::Scalar(10 * i, 20, 30));
    m.nodes.push_back(n);
  }
  m.edges = {{0, 1, 40}, {1, 2, 35}};
  return m;
}

class VisualMapFile : public test::TempDirTest {
 protected:
  VisualMapFile() : TempDirTest("visnav_visual_map_") {}
  void write(const std::string& name, const std::string& text) {
    std::ofstream(file(name)) << text;
  }
  std::string text_of(const std::string& name) {
    std::ifstream in(file(name));
    return {std::istreambuf_iterator<char>(in), {}};
  }
  /// The error of loading `name` (one line naming the file), empty if it loaded.
  std::string load_error(const std::string& name) {
    try {
      load_visual_map(file(name));
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
      EXPECT_NE(msg.find(file(name)), std::string::npos) << msg;
      return msg;
    }
    return {};
  }
};

TEST_F(VisualMapFile, RoundTripKeepsNodesPointsDescriptorsEdgesAndImages) {
  const VisualMap m = synthetic_map();
  save_visual_map(m, file("map.yml"));
  EXPECT_TRUE(std::filesystem::exists(file("map-node-02.png")));
  const VisualMap b = load_visual_map(file("map.yml"));
  EXPECT_EQ(b.intrinsics.width, 320);
  EXPECT_DOUBLE_EQ(b.intrinsics.fx, 250.0);
  EXPECT_TRUE(b.robot_T_camera.isApprox(m.robot_T_camera, 1e-15));
  ASSERT_EQ(b.nodes.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const MapNode& x = m.nodes[i];
    const MapNode& y = b.nodes[i];
    EXPECT_DOUBLE_EQ(y.pose.theta, x.pose.theta);
    ASSERT_TRUE(y.true_pose.has_value());
    EXPECT_DOUBLE_EQ(y.true_pose->x, x.true_pose->x);
    ASSERT_EQ(y.pixels.size(), x.pixels.size());
    EXPECT_EQ(cv::norm(y.descriptors, x.descriptors, cv::NORM_INF), 0.0);
    EXPECT_EQ(y.triangulated(), x.triangulated());
    for (std::size_t r = 0; r < x.pixels.size(); ++r) {
      EXPECT_EQ(y.pixels[r], x.pixels[r]);
      EXPECT_EQ(y.points[r].allFinite(), x.points[r].allFinite());
      if (x.points[r].allFinite()) {
        EXPECT_TRUE(y.points[r].isApprox(x.points[r], 1e-6));
      }
    }
    ASSERT_FALSE(y.image.empty());
    EXPECT_EQ(cv::norm(y.image, x.image, cv::NORM_INF), 0.0);
  }
  ASSERT_EQ(b.edges.size(), 2u);
  EXPECT_EQ(b.edges[1].a, 1);
  EXPECT_EQ(b.edges[1].b, 2);
  EXPECT_EQ(b.edges[1].inliers, 35);
}

TEST_F(VisualMapFile, CorruptFilesAreOneLineErrors) {
  save_visual_map(synthetic_map(), file("good.yml"));
  EXPECT_EQ(load_error("good.yml"), "");  // the control case
  const std::string good = text_of("good.yml");
  EXPECT_NE(load_error("missing.yml").find("no such"), std::string::npos);
  write("garbage.yml", "\x01\x02{{{ not yaml ]]]\n");
  EXPECT_NE(load_error("garbage.yml"), "");
  write("empty.yml", "");
  EXPECT_NE(load_error("empty.yml"), "");
  write("other.yml", "%YAML:1.0\n---\nfoo: 1\n");
  EXPECT_NE(load_error("other.yml").find("not a visual map"), std::string::npos);
  write("truncated.yml", good.substr(0, good.size() / 2));
  EXPECT_NE(load_error("truncated.yml"), "");
  // A header asking for a huge matrix fails before OpenCV allocates it.
  std::string huge = good;
  const auto at = huge.find("rows: 20");
  ASSERT_NE(at, std::string::npos);
  huge.replace(at, 8, "rows: 2000000000");
  write("huge.yml", huge);
  EXPECT_NE(load_error("huge.yml"), "");
  VisualMap nan_map = synthetic_map();
  nan_map.nodes[1].descriptors.at<float>(3, 7) = std::nanf("");
  save_visual_map(nan_map, file("nan.yml"));
  EXPECT_NE(load_error("nan.yml").find("not finite"), std::string::npos);
  std::string edge = good;
  const auto e = edge.find("b: 2\n");
  ASSERT_NE(e, std::string::npos) << good.substr(good.size() - 200);
  edge.replace(e, 4, "b: 9");
  write("edge.yml", edge);
  EXPECT_NE(load_error("edge.yml").find("edges[1]"), std::string::npos);
}

TEST(VisualMapCamera, AnotherCameraIsAnError) {
  const VisualMap m = synthetic_map();
  EXPECT_NO_THROW(check_map_camera(m, camera320(), "x"));
  camera::Intrinsics other = camera320();
  other.fx = 300;
  EXPECT_THROW(check_map_camera(m, other, "x"), Error);
  other = camera320().scaled(640, 480);
  try {
    check_map_camera(m, other, "map.yml");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("another camera"), std::string::npos) << e.what();
  }
}

TEST(VisualMapGraph, DijkstraTakesTheShortcutAndReportsUnreachable) {
  VisualMap m;
  for (int i = 0; i < 6; ++i) {
    MapNode n;
    n.pose = {1.0 * i, 0.0, 0.0};
    m.nodes.push_back(n);
  }
  m.nodes[5].pose = {100, 100, 0};  // isolated
  m.edges = {{0, 1, 50}, {1, 2, 50}, {2, 3, 50}, {3, 4, 50}, {1, 3, 30}};
  EXPECT_EQ(shortest_node_path(m, 0, 4), (std::vector<int>{0, 1, 3, 4}));
  EXPECT_EQ(shortest_node_path(m, 4, 0), (std::vector<int>{4, 3, 1, 0}));
  EXPECT_EQ(shortest_node_path(m, 2, 2), (std::vector<int>{2}));
  EXPECT_TRUE(shortest_node_path(m, 0, 5).empty());
  EXPECT_THROW(shortest_node_path(m, 0, 6), Error);
}

TEST(VisualMapLocalise, PnpRecoversTheRobotPoseFromANodesPoints) {
  // A node whose features are 3-D points on walls, seen from a robot pose; the current image
  // projects the same points from another pose: localisation must give that pose.
  VisualMap m;
  m.intrinsics = camera320();
  m.robot_T_camera = mount();
  const camera::PinholeCamera cam(m.intrinsics);
  std::mt19937 gen(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MapNode node;
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 150; ++i) pts.emplace_back(4.0 + 0.5 * u(gen), 2.0 * u(gen), 1.0 + u(gen));
  const Pose2 truth{0.4, -0.3, 0.12};
  const Eigen::Isometry3d camera_T_map =
      (geometry::to_isometry(truth) * m.robot_T_camera).inverse();
  vision::Features current;
  current.descriptors = cv::Mat(0, 128, CV_32F);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d c = camera_T_map * pts[i];
    const Eigen::Vector2d px(m.intrinsics.fx * c.x() / c.z() + m.intrinsics.cx,
                             m.intrinsics.fy * c.y() / c.z() + m.intrinsics.cy);
    cv::Mat d(1, 128, CV_32F);
    for (int k = 0; k < 128; ++k) d.at<float>(0, k) = static_cast<float>(100 + 100 * u(gen));
    node.pixels.push_back(px);  // (node pixels are not used by the localisation)
    node.points.push_back(i % 10 == 0 ? Eigen::Vector3d(9, 9, 9) : pts[i]);  // 10 % outliers
    node.descriptors.push_back(d);
    current.keypoints.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()), 4.f);
    current.descriptors.push_back(d);
  }
  m.nodes.push_back(node);
  const LocaliseResult r = localise_in_node(m, 0, current, {});
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.pose.x, truth.x, 1e-3);
  EXPECT_NEAR(r.pose.y, truth.y, 1e-3);
  EXPECT_NEAR(r.pose.theta, truth.theta, 1e-4);
  EXPECT_GE(r.inliers, 120);
  EXPECT_LE(r.inliers, 135);  // the outliers are not inliers
  // Control: with too few triangulated features there is no fix.
  for (auto& p : m.nodes[0].points) p = Eigen::Vector3d::Constant(std::nan(""));
  EXPECT_FALSE(localise_in_node(m, 0, current, {}).ok);
}

}  // namespace
}  // namespace visnav::mapping
