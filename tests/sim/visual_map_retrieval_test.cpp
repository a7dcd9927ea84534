// Image retrieval in a hybrid visual map on rendered images: nodes are key images taken around
// a room of textured panels (each its own texture), kidnapped images are taken near each node
// but offset and turned; retrieval (SIFT against every node, fundamental-matrix inliers) must
// name the node the kidnapped image was taken near, ahead of the nodes that face the same wall and
// well ahead of those facing other walls (seen only at the corners).
#include <gtest/gtest.h>

#include "visnav/geometry/se3.hpp"
#include "visnav/mapping/visual_map.hpp"
#include "visnav/sim/renderer.hpp"
#include "visnav/sim/texture.hpp"
#include "visnav/sim/world.hpp"

namespace visnav {
namespace {

using geometry::Pose2;

sim::World room() {
  sim::World w;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  std::uint64_t seed = 11;
  // Four walls of a 10 m room, four 2.5 m panels each, facing inwards.
  for (int wall = 0; wall < 4; ++wall) {
    const double a = wall * M_PI / 2;  // the wall's outward direction
    const Eigen::Vector3d out(std::cos(a), std::sin(a), 0.0);
    const Eigen::Vector3d along(-std::sin(a), std::cos(a), 0.0);
    for (const double s : {-3.75, -1.25, 1.25, 3.75}) {
      const int t = w.add_texture(sim::make_feature_texture(seed++, 512));
      w.add_plane(5.0 * out + s * along + 1.25 * up, -out, up, 2.5, 2.5, t);
    }
  }
  return w;
}

Eigen::Isometry3d robot_T_camera() {
  return geometry::make_isometry(geometry::body_R_optical(), {0.0, 0.0, 0.5});
}

TEST(VisualMapRetrieval, AKidnappedImageFindsItsNode) {
  const sim::World world = room();
  const camera::Intrinsics K{250.0, 250.0, 159.5, 119.5, 320, 240};
  sim::RenderOptions ro;
  ro.supersample = 2;
  ro.noise_sigma = 1.0;
  sim::Renderer renderer(camera::PinholeCamera(K), ro);
  Rng rng(3);
  vision::FeatureOptions fo;
  fo.max_features = 800;
  fo.sift_contrast_threshold = 0.02;
  vision::FeatureExtractor extractor(fo);
  // Eight nodes: at two places facing each wall.
  const std::vector<Pose2> poses{
      {-2.0, -2.0, 0.0}, {2.0, 2.0, 0.0},   {-2.0, -2.0, M_PI / 2}, {2.0, -1.0, M_PI / 2},
      {2.0, 2.0, M_PI},  {-1.0, 1.0, M_PI}, {1.0, 1.0, -M_PI / 2},  {-2.5, 2.0, -M_PI / 2}};
  mapping::VisualMap map;
  map.intrinsics = K;
  map.robot_T_camera = robot_T_camera();
  cv::Mat image;
  for (const Pose2& p : poses) {
    renderer.render(world, geometry::to_isometry(p) * robot_T_camera(), image, &rng);
    const vision::Features& f = extractor.extract(image);
    mapping::MapNode n;
    n.pose = p;
    for (const auto& k : f.keypoints) n.pixels.emplace_back(k.pt.x, k.pt.y);
    n.descriptors = f.descriptors.clone();
    n.points.assign(n.pixels.size(), Eigen::Vector3d::Constant(std::nan("")));
    map.nodes.push_back(n);
  }
  const mapping::MapMatchOptions mo;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    // 0.4 m aside and back, turned by 12 degrees: a place near the node, not its image.
    const Pose2 kidnapped = poses[i] * Pose2{-0.4, 0.3, 0.21};
    renderer.render(world, geometry::to_isometry(kidnapped) * robot_T_camera(), image, &rng);
    const vision::Features f = extractor.extract(image);
    const mapping::RetrievalResult r = mapping::retrieve_node(map, f, mo, 25);
    ASSERT_EQ(r.inliers.size(), poses.size());
    EXPECT_EQ(r.node, static_cast<int>(i)) << "kidnapped near node " << i;
    // Nodes facing the same wall share panels (and count inliers); those facing another wall
    // only through the corners in view.
    int other_walls = 0, same_wall = 0;
    for (std::size_t j = 0; j < poses.size(); ++j) {
      if (j == i) continue;
      const bool same = geometry::heading_distance(poses[i], poses[j]) < 0.1;
      (same ? same_wall : other_walls) = std::max(same ? same_wall : other_walls, r.inliers[j]);
    }
    EXPECT_GT(r.inliers[i], same_wall + 20) << "node " << i;
    EXPECT_LT(other_walls, r.inliers[i] / 2)
        << "node " << i << ": " << r.inliers[i] << " vs " << other_walls;
  }
  // Control: a view of the bare floor and sky (no panel) recognises no node.
  const Pose2 nowhere{0.0, 0.0, 0.0};
  Eigen::Isometry3d down = geometry::to_isometry(nowhere) * robot_T_camera();
  down.linear() = down.linear() * Eigen::AngleAxisd(-1.2, Eigen::Vector3d::UnitX()).matrix();
  renderer.render(world, down, image, &rng);
  const vision::Features f = extractor.extract(image);
  EXPECT_EQ(mapping::retrieve_node(map, f, mo, 25).node, -1);
}

}  // namespace
}  // namespace visnav
