#include "visnav/mapping/visual_map.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <queue>

#include "visnav/camera/file_storage.hpp"
#include "visnav/core/error.hpp"
#include "visnav/geometry/se3.hpp"

namespace visnav::mapping {

namespace {

using geometry::Pose2;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr int kFormatVersion = 1;
constexpr int kMaxFeatures = 200000;  // per node: more is not a map this code wrote
constexpr int kMaxNodes = 100000;

bool finite(const Eigen::Vector3d& p) { return p.allFinite(); }

/// map_T_robot -> camera_T_map as a 3x4 projection K [R | t].
Eigen::Matrix<double, 3, 4> projection(const Eigen::Matrix3d& K, const Pose2& pose,
                                       const Eigen::Isometry3d& robot_T_camera) {
  const Eigen::Isometry3d camera_T_map = (geometry::to_isometry(pose) * robot_T_camera).inverse();
  return K * camera_T_map.matrix().topRows<3>();
}

std::string image_path(const std::string& map_path, std::size_t i) {
  std::filesystem::path p(map_path);
  p.replace_extension();
  return fmt::format("{}-node-{:02d}.png", p.string(), i);
}

// ---- reading ------------------------------------------------------------------------------

double read_number(const cv::FileNode& n, const std::string& path, const std::string& key) {
  if (n.empty() || n.isNone() || !(n.isReal() || n.isInt()))
    fail("{}: field '{}' must be a number", path, key);
  const double v = static_cast<double>(n);
  if (!std::isfinite(v)) fail("{}: field '{}' is not finite", path, key);
  return v;
}

int read_int(const cv::FileNode& n, const std::string& path, const std::string& key, int lo,
             int hi) {
  if (n.empty() || !n.isInt()) fail("{}: field '{}' must be an integer", path, key);
  const int v = static_cast<int>(n);
  if (v < lo || v > hi) fail("{}: field '{}' is {}, expected {}..{}", path, key, v, lo, hi);
  return v;
}

// Scalars, not vectors: FileStorage's base64 mode would encode a vector, and poses should stay
// readable in the file.
void write_pose(cv::FileStorage& fs, const char* key, const Pose2& p) {
  fs << key << "{"
     << "x" << p.x << "y" << p.y << "theta" << p.theta << "}";
}

Pose2 read_pose(const cv::FileNode& n, const std::string& path, const std::string& key) {
  if (!n.isMap()) fail("{}: field '{}' must be a map {{x, y, theta}}", path, key);
  return {read_number(n["x"], path, key + ".x"), read_number(n["y"], path, key + ".y"),
          read_number(n["theta"], path, key + ".theta")};
}

/// An opencv-matrix of `cols` columns and `type`, header checked before OpenCV allocates.
cv::Mat read_matrix(const cv::FileNode& n, const std::string& path, const std::string& key,
                    int cols, int type) {
  if (!n.isMap()) fail("{}: field '{}' must be an opencv-matrix", path, key);
  const int rows = read_int(n["rows"], path, key + ".rows", 0, kMaxFeatures);
  read_int(n["cols"], path, key + ".cols", cols, cols);
  cv::Mat m;
  try {
    n >> m;
  } catch (const cv::Exception& e) {
    fail("{}: field '{}' is not a valid opencv-matrix: {}", path, key, camera::opencv_reason(e));
  } catch (const std::exception& e) {
    fail("{}: field '{}' is not a valid opencv-matrix: {}", path, key, e.what());
  }
  if (rows == 0) return cv::Mat(0, cols, type);
  if (m.rows != rows || m.cols != cols || (m.type() != type && type != -1))
    fail("{}: field '{}' holds {}x{} (type {}), expected {}x{} (type {})", path, key, m.rows,
         m.cols, m.type(), rows, cols, type);
  return m;
}

/// SIFT descriptors are integers 0..255 held as floats (OpenCV): stored as bytes, a quarter of
/// the size; other float descriptors are stored as they are.
cv::Mat compact_descriptors(const cv::Mat& d) {
  if (d.empty()) return cv::Mat(0, 128, CV_8U);
  if (!cv::checkRange(d)) return d;  // kept as it is (the reader refuses it)
  cv::Mat bytes, back;
  d.convertTo(bytes, CV_8U);
  bytes.convertTo(back, CV_32F);
  return cv::norm(back, d, cv::NORM_INF) == 0.0 ? bytes : d;
}

}  // namespace

int MapNode::triangulated() const {
  return static_cast<int>(std::count_if(points.begin(), points.end(), finite));
}

std::vector<int> VisualMap::neighbours(int i) const {
  std::vector<int> out;
  for (const auto& e : edges) {
    if (e.a == i) out.push_back(e.b);
    if (e.b == i) out.push_back(e.a);
  }
  return out;
}

// ---- file ---------------------------------------------------------------------------------

void save_visual_map(const VisualMap& map, const std::string& path) {
  cv::FileStorage fs;
  try {
    fs.open(path,
            cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML | cv::FileStorage::WRITE_BASE64);
  } catch (const cv::Exception& e) {
    fail("{}: cannot write the visual map: {}", path, camera::opencv_reason(e));
  }
  require(fs.isOpened(), "{}: cannot write the visual map", path);
  const auto& k = map.intrinsics;
  fs << "visnav_visual_map" << kFormatVersion;
  fs << "image_width" << k.width << "image_height" << k.height;
  fs << "camera"
     << "{"
     << "fx" << k.fx << "fy" << k.fy << "cx" << k.cx << "cy" << k.cy << "}";
  cv::Mat mount;
  cv::eigen2cv(Eigen::Matrix4d(map.robot_T_camera.matrix()), mount);
  fs << "robot_T_camera" << mount;
  fs << "nodes"
     << "[";
  for (std::size_t i = 0; i < map.nodes.size(); ++i) {
    const MapNode& n = map.nodes[i];
    require(n.descriptors.rows == static_cast<int>(n.pixels.size()) &&
                n.points.size() == n.pixels.size() &&
                (n.descriptors.empty() || n.descriptors.type() == CV_32F),
            "{}: node {} is inconsistent (pixels, descriptors, points)", path, i);
    cv::Mat px(static_cast<int>(n.pixels.size()), 2, CV_64F);
    cv::Mat pt(static_cast<int>(n.points.size()), 3, CV_32F);  // (mm at 10 km: enough)
    for (int r = 0; r < px.rows; ++r) {
      px.at<double>(r, 0) = n.pixels[r].x();
      px.at<double>(r, 1) = n.pixels[r].y();
      for (int c = 0; c < 3; ++c) pt.at<float>(r, c) = static_cast<float>(n.points[r][c]);
    }
    fs << "{";
    write_pose(fs, "pose", n.pose);
    if (n.true_pose) write_pose(fs, "true_pose", *n.true_pose);
    fs << "pixels" << px << "points" << pt << "descriptors" << compact_descriptors(n.descriptors);
    fs << "}";
    if (!n.image.empty()) cv::imwrite(image_path(path, i), n.image);
  }
  fs << "]";
  fs << "edges"
     << "[";
  for (const auto& e : map.edges)
    fs << "{"
       << "a" << e.a << "b" << e.b << "inliers" << e.inliers << "}";
  fs << "]";
  fs.release();
}

VisualMap load_visual_map(const std::string& path) {
  const cv::FileStorage fs = camera::open_file_storage(path, "a visual map");
  if (fs["visnav_visual_map"].empty())
    fail("{}: not a visual map (no 'visnav_visual_map' version field)", path);
  read_int(fs["visnav_visual_map"], path, "visnav_visual_map", kFormatVersion, kFormatVersion);
  VisualMap map;
  try {
    map.intrinsics.width = read_int(fs["image_width"], path, "image_width", 1, 1 << 16);
    map.intrinsics.height = read_int(fs["image_height"], path, "image_height", 1, 1 << 16);
    const cv::FileNode k = fs["camera"];
    if (!k.isMap()) fail("{}: field 'camera' must be a map {{fx, fy, cx, cy}}", path);
    map.intrinsics.fx = read_number(k["fx"], path, "camera.fx");
    map.intrinsics.fy = read_number(k["fy"], path, "camera.fy");
    map.intrinsics.cx = read_number(k["cx"], path, "camera.cx");
    map.intrinsics.cy = read_number(k["cy"], path, "camera.cy");
    map.intrinsics.validate();
    const cv::Mat mount = read_matrix(fs["robot_T_camera"], path, "robot_T_camera", 4, CV_64F);
    require(mount.rows == 4, "{}: field 'robot_T_camera' must be 4x4", path);
    Eigen::Matrix4d m;
    cv::cv2eigen(mount, m);
    map.robot_T_camera.matrix() = m;
    const cv::FileNode nodes = fs["nodes"];
    if (!nodes.isSeq() || nodes.size() == 0 || nodes.size() > kMaxNodes)
      fail("{}: field 'nodes' must be a non-empty list", path);
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const cv::FileNode n = nodes[static_cast<int>(i)];
      const std::string key = fmt::format("nodes[{}]", i);
      if (!n.isMap()) fail("{}: field '{}' must be a map", path, key);
      MapNode node;
      node.pose = read_pose(n["pose"], path, key + ".pose");
      if (!n["true_pose"].empty())
        node.true_pose = read_pose(n["true_pose"], path, key + ".true_pose");
      const cv::Mat px = read_matrix(n["pixels"], path, key + ".pixels", 2, CV_64F);
      const cv::Mat pt = read_matrix(n["points"], path, key + ".points", 3, CV_32F);
      read_matrix(n["descriptors"], path, key + ".descriptors", 128, -1)
          .convertTo(node.descriptors, CV_32F);
      if (!cv::checkRange(node.descriptors))
        fail("{}: '{}.descriptors' holds values that are not finite", path, key);
      if (px.rows != pt.rows || px.rows != node.descriptors.rows)
        fail("{}: '{}' has {} pixels, {} points and {} descriptors", path, key, px.rows, pt.rows,
             node.descriptors.rows);
      for (int r = 0; r < px.rows; ++r) {
        node.pixels.emplace_back(px.at<double>(r, 0), px.at<double>(r, 1));
        node.points.emplace_back(pt.at<float>(r, 0), pt.at<float>(r, 1), pt.at<float>(r, 2));
        if (!node.pixels.back().allFinite())
          fail("{}: '{}.pixels' row {} is not finite", path, key, r);
      }
      const std::string img = image_path(path, i);
      if (std::filesystem::exists(img)) node.image = cv::imread(img, cv::IMREAD_COLOR);
      map.nodes.push_back(std::move(node));
    }
    const cv::FileNode edges = fs["edges"];
    if (!edges.isSeq()) fail("{}: field 'edges' must be a list", path);
    const int count = static_cast<int>(map.nodes.size());
    for (std::size_t i = 0; i < edges.size(); ++i) {
      const std::string key = fmt::format("edges[{}]", i);
      const cv::FileNode e = edges[static_cast<int>(i)];
      if (!e.isMap()) fail("{}: '{}' must be a map {{a, b, inliers}}", path, key);
      MapEdge edge{read_int(e["a"], path, key + ".a", 0, count - 1),
                   read_int(e["b"], path, key + ".b", 0, count - 1),
                   read_int(e["inliers"], path, key + ".inliers", 0, kMaxFeatures)};
      if (edge.a == edge.b) fail("{}: '{}' joins node {} to itself", path, key, edge.a);
      map.edges.push_back(edge);
    }
  } catch (const cv::Exception& e) {
    fail("{}: malformed visual map: {}", path, camera::opencv_reason(e));
  } catch (const Error& e) {
    throw;
  } catch (const std::exception& e) {
    fail("{}: malformed visual map: {}", path, e.what());
  }
  return map;
}

void check_map_camera(const VisualMap& map, const camera::Intrinsics& k, const std::string& where) {
  const auto& m = map.intrinsics;
  const bool same = m.width == k.width && m.height == k.height && std::abs(m.fx - k.fx) < 1e-6 &&
                    std::abs(m.fy - k.fy) < 1e-6 && std::abs(m.cx - k.cx) < 1e-6 &&
                    std::abs(m.cy - k.cy) < 1e-6;
  require(same,
          "{}: the visual map was made with another camera ({}x{}, fx {} fy {} cx {} cy {}); this "
          "camera is {}x{}, fx {} fy {} cx {} cy {}",
          where, m.width, m.height, m.fx, m.fy, m.cx, m.cy, k.width, k.height, k.fx, k.fy, k.cx,
          k.cy);
}

// ---- matching, retrieval, graph search, localisation --------------------------------------

MapMatches match_geometric(const std::vector<Eigen::Vector2d>& pixels1, const cv::Mat& desc1,
                           const std::vector<Eigen::Vector2d>& pixels2, const cv::Mat& desc2,
                           const MapMatchOptions& options) {
  MapMatches out;
  if (desc1.empty() || desc2.empty()) return out;
  const auto matches = vision::match_descriptors(desc1, desc2, options.matching);
  out.putative = static_cast<int>(matches.size());
  if (out.putative < std::max(options.min_matches, 8)) return out;
  std::vector<Eigen::Vector2d> x1, x2;
  std::vector<float> scores;
  for (const auto& m : matches) {
    x1.push_back(pixels1[m.index1]);
    x2.push_back(pixels2[m.index2]);
    scores.push_back(-m.distance);
  }
  options.outliers.apply(x2);
  const vision::RobustResult r = vision::estimate_fundamental(x1, x2, options.robust, scores);
  if (!r.ok) return out;
  for (std::size_t i = 0; i < matches.size(); ++i)
    if (r.inlier_mask[i]) out.inliers.push_back(matches[i]);
  return out;
}

namespace {
std::vector<Eigen::Vector2d> pixels_of(const vision::Features& f) {
  std::vector<Eigen::Vector2d> px;
  px.reserve(f.keypoints.size());
  for (const auto& k : f.keypoints) px.emplace_back(k.pt.x, k.pt.y);
  return px;
}
}  // namespace

RetrievalResult retrieve_node(const VisualMap& map, const vision::Features& current,
                              const MapMatchOptions& options, int min_inliers) {
  RetrievalResult r;
  const auto px = pixels_of(current);
  int best = 0;
  for (std::size_t i = 0; i < map.nodes.size(); ++i) {
    const MapNode& n = map.nodes[i];
    const int k = static_cast<int>(
        match_geometric(px, current.descriptors, n.pixels, n.descriptors, options).inliers.size());
    r.inliers.push_back(k);
    if (k >= min_inliers && k > best) {
      best = k;
      r.node = static_cast<int>(i);
    }
  }
  return r;
}

std::vector<int> shortest_node_path(const VisualMap& map, int from, int to, double hop_cost_m) {
  const int n = static_cast<int>(map.nodes.size());
  require(from >= 0 && from < n && to >= 0 && to < n,
          "visual map: node {} or {} is not one of "
          "its {} nodes",
          from, to, n);
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<int> prev(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[from] = 0.0;
  open.push({0.0, from});
  while (!open.empty()) {
    const auto [d, i] = open.top();
    open.pop();
    if (d > dist[i]) continue;
    if (i == to) break;
    for (const int j : map.neighbours(i)) {
      const double c =
          d + geometry::position_distance(map.nodes[i].pose, map.nodes[j].pose) + hop_cost_m;
      if (c < dist[j]) {
        dist[j] = c;
        prev[j] = i;
        open.push({c, j});
      }
    }
  }
  if (!std::isfinite(dist[to])) return {};
  std::vector<int> path;
  for (int i = to; i != -1; i = prev[i]) path.push_back(i);
  std::reverse(path.begin(), path.end());
  return path;
}

namespace {

/// The 3-D (map frame) to 2-D (current image) pairs of `current`'s matches to node `node`'s
/// triangulated features, appended to `object` / `image`.
void gather_pairs(const VisualMap& map, int node, const vision::Features& current,
                  const LocaliseOptions& options, std::vector<cv::Point3d>& object,
                  std::vector<cv::Point2d>& image) {
  const MapNode& n = map.nodes.at(static_cast<std::size_t>(node));
  if (current.descriptors.empty() || n.descriptors.empty()) return;
  std::vector<int> rows;  // node feature of each matched row (all, or the triangulated)
  cv::Mat descriptors = n.descriptors;
  if (options.triangulated_only) {
    for (int i = 0; i < static_cast<int>(n.points.size()); ++i)
      if (finite(n.points[i])) rows.push_back(i);
    descriptors = cv::Mat(static_cast<int>(rows.size()), n.descriptors.cols, n.descriptors.type());
    for (int i = 0; i < descriptors.rows; ++i) n.descriptors.row(rows[i]).copyTo(descriptors.row(i));
    if (descriptors.empty()) return;
  }
  const auto matches =
      vision::match_descriptors(current.descriptors, descriptors, options.matching);
  for (const auto& m : matches) {
    const Eigen::Vector3d& p = n.points[rows.empty() ? m.index2 : rows[m.index2]];
    if (!finite(p)) continue;
    object.emplace_back(p.x(), p.y(), p.z());
    const auto& kp = current.keypoints[m.index1].pt;
    image.emplace_back(kp.x, kp.y);
  }
}

}  // namespace

LocaliseResult localise_in_node(const VisualMap& map, int node, const vision::Features& current,
                                const LocaliseOptions& options) {
  const int nodes[] = {node};
  return localise_in_nodes(map, nodes, current, options);
}

LocaliseResult localise_in_nodes(const VisualMap& map, std::span<const int> nodes,
                                 const vision::Features& current, const LocaliseOptions& options) {
  LocaliseResult r;
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (const int node : nodes) gather_pairs(map, node, current, options, object, image);
  r.matches = static_cast<int>(object.size());
  if (r.matches < std::max(options.min_inliers, 6)) return r;
  options.outliers.apply(image);
  cv::Mat K;
  cv::eigen2cv(map.intrinsics.matrix(), K);
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  const bool ok = cv::solvePnPRansac(object, image, K, cv::noArray(), rvec, tvec, false, 200,
                                     static_cast<float>(options.reprojection_px), 0.999, inliers,
                                     cv::SOLVEPNP_EPNP);
  if (!ok || static_cast<int>(inliers.size()) < options.min_inliers) return r;
  // Refine on the inliers (RANSAC's EPnP is minimal-sample accurate only).
  std::vector<cv::Point3d> obj_in;
  std::vector<cv::Point2d> img_in;
  for (const int i : inliers) {
    obj_in.push_back(object[i]);
    img_in.push_back(image[i]);
    r.inlier_pixels.emplace_back(image[i].x, image[i].y);
  }
  cv::solvePnPRefineLM(obj_in, img_in, K, cv::noArray(), rvec, tvec);
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  Eigen::Vector3d te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(tvec, te);
  const Eigen::Isometry3d camera_T_map = geometry::make_isometry(Re, te);
  const Eigen::Isometry3d map_T_robot = camera_T_map.inverse() * map.robot_T_camera.inverse();
  const Eigen::Vector3d x = map_T_robot.linear().col(0);
  r.pose = {map_T_robot.translation().x(), map_T_robot.translation().y(), std::atan2(x.y(), x.x())};
  r.inliers = static_cast<int>(inliers.size());
  r.ok = std::isfinite(r.pose.x) && std::isfinite(r.pose.y) && std::isfinite(r.pose.theta);
  return r;
}

// ---- building -------------------------------------------------------------------------------

VisualMapBuilder::VisualMapBuilder(const camera::Intrinsics& intrinsics,
                                   const Eigen::Isometry3d& robot_T_camera,
                                   const MapBuildOptions& options)
    : options_(options), extractor_(options.features) {
  require(options.features.type != vision::FeatureType::kOrb,
          "visual map: SIFT-like (float) descriptors are needed, not ORB");
  intrinsics.validate();
  map_.intrinsics = intrinsics;
  map_.robot_T_camera = robot_T_camera;
}

MapNode VisualMapBuilder::make_node(const cv::Mat& image, const vision::Features& f,
                                    const Pose2& pose, std::optional<Pose2> true_pose) const {
  MapNode n;
  n.pose = pose;
  n.true_pose = true_pose;
  n.pixels = pixels_of(f);
  n.descriptors = f.descriptors.clone();
  n.points.assign(n.pixels.size(), Eigen::Vector3d::Constant(kNan));
  n.image = image.clone();
  return n;
}

bool VisualMapBuilder::add_frame(const cv::Mat& image, const Pose2& odometry,
                                 std::optional<Pose2> true_pose) {
  if (map_.nodes.empty() && !previous_) origin_ = odometry;
  const Pose2 pose = origin_.inverse() * odometry;
  const vision::Features& f = extractor_.extract(image);
  MapNode frame = make_node(image, f, pose, true_pose);
  bool added = false;
  if (map_.nodes.empty()) {
    // Step 1: the first image is node A at the origin.
    map_.nodes.push_back(std::move(frame));
    return true;
  }
  const MapNode& last = map_.nodes.back();
  const auto m = match_geometric(frame.pixels, frame.descriptors, last.pixels, last.descriptors,
                                 options_.match);
  update_landmarks(map_.nodes.size() - 1, frame, m.inliers);
  const double overlap =
      static_cast<double>(m.inliers.size()) / std::max<std::size_t>(1, last.pixels.size());
  if (overlap < options_.overlap_threshold && previous_) {
    // Steps 2-5: the last frame that still overlapped becomes the next node.
    map_.nodes.push_back(std::move(*previous_));
    previous_.reset();
    added = true;
  }
  previous_ = std::move(frame);
  return added;
}

void VisualMapBuilder::triangulate_edge(const MapEdge& e, const std::vector<vision::Match>& in) {
  const MapNode& a = map_.nodes[e.a];
  const MapNode& b = map_.nodes[e.b];
  const Eigen::Matrix3d K = map_.intrinsics.matrix();
  const auto Pa = projection(K, a.pose, map_.robot_T_camera);
  const auto Pb = projection(K, b.pose, map_.robot_T_camera);
  const Eigen::Vector3d ca = (geometry::to_isometry(a.pose) * map_.robot_T_camera).translation();
  const Eigen::Vector3d cb = (geometry::to_isometry(b.pose) * map_.robot_T_camera).translation();
  const double min_cos = std::cos(options_.min_parallax_deg * M_PI / 180.0);
  for (const auto& m : in) {
    const Eigen::Vector2d& xa = a.pixels[m.index1];
    const Eigen::Vector2d& xb = b.pixels[m.index2];
    // Linear triangulation (DLT) of the two rays.
    Eigen::Matrix4d A;
    A.row(0) = xa.x() * Pa.row(2) - Pa.row(0);
    A.row(1) = xa.y() * Pa.row(2) - Pa.row(1);
    A.row(2) = xb.x() * Pb.row(2) - Pb.row(0);
    A.row(3) = xb.y() * Pb.row(2) - Pb.row(1);
    const Eigen::Vector4d h =
        Eigen::JacobiSVD<Eigen::Matrix4d>(A, Eigen::ComputeFullV).matrixV().col(3);
    if (std::abs(h[3]) < 1e-12) continue;
    const Eigen::Vector3d X = h.head<3>() / h[3];
    bool good = true;
    for (const auto* P : {&Pa, &Pb}) {
      const Eigen::Vector3d x = *P * X.homogeneous();
      if (x.z() <= 0) good = false;  // behind a camera
    }
    if (!good) continue;
    const Eigen::Vector3d pa = Pa * X.homogeneous(), pb = Pb * X.homogeneous();
    const double ea = (pa.hnormalized() - xa).norm(), eb = (pb.hnormalized() - xb).norm();
    if (ea > options_.max_reprojection_px || eb > options_.max_reprojection_px) continue;
    const double depth_a = (X - ca).norm(), depth_b = (X - cb).norm();
    if (depth_a > options_.max_depth_m || depth_b > options_.max_depth_m) continue;
    const double cos_par = (X - ca).normalized().dot((X - cb).normalized());
    if (cos_par > min_cos) continue;
    const double parallax = std::acos(std::clamp(cos_par, -1.0, 1.0));
    // Keep, for each feature, the estimate with the largest parallax (the best conditioned).
    if (parallax > parallax_[e.a][m.index1]) {
      parallax_[e.a][m.index1] = parallax;
      map_.nodes[e.a].points[m.index1] = X;
    }
    if (parallax > parallax_[e.b][m.index2]) {
      parallax_[e.b][m.index2] = parallax;
      map_.nodes[e.b].points[m.index2] = X;
    }
  }
}

void VisualMapBuilder::update_landmarks(std::size_t node, const MapNode& frame,
                                        const std::vector<vision::Match>& inliers) {
  if (landmarks_.size() <= node) landmarks_.resize(node + 1);
  const MapNode& n = map_.nodes[node];
  landmarks_[node].resize(n.pixels.size());
  const Eigen::Matrix3d K = map_.intrinsics.matrix();
  const auto Pn = projection(K, n.pose, map_.robot_T_camera);
  const auto Pf = projection(K, frame.pose, map_.robot_T_camera);
  const Eigen::Isometry3d camera_T_map =
      (geometry::to_isometry(frame.pose) * map_.robot_T_camera).inverse();
  const Eigen::Vector3d cn = (geometry::to_isometry(n.pose) * map_.robot_T_camera).translation();
  const Eigen::Vector3d cf = camera_T_map.inverse().translation();
  const double sigma_px = 1.0;  // SIFT keypoints at 1 grey level of noise
  for (const vision::Match& mt : inliers) {
    LandmarkEkf& l = landmarks_[node][static_cast<std::size_t>(mt.index2)];
    const Eigen::Vector2d& x = frame.pixels[static_cast<std::size_t>(mt.index1)];
    if (!l.started) {
      // The DLT of the node's ray and this frame's, once they are far enough apart.
      const Eigen::Vector2d& xn = n.pixels[static_cast<std::size_t>(mt.index2)];
      Eigen::Matrix4d A;
      A.row(0) = xn.x() * Pn.row(2) - Pn.row(0);
      A.row(1) = xn.y() * Pn.row(2) - Pn.row(1);
      A.row(2) = x.x() * Pf.row(2) - Pf.row(0);
      A.row(3) = x.y() * Pf.row(2) - Pf.row(1);
      const Eigen::Vector4d h =
          Eigen::JacobiSVD<Eigen::Matrix4d>(A, Eigen::ComputeFullV).matrixV().col(3);
      if (std::abs(h[3]) < 1e-12) continue;
      const Eigen::Vector3d X = h.head<3>() / h[3];
      const double cos_par = (X - cn).normalized().dot((X - cf).normalized());
      if ((Pn * X.homogeneous()).z() <= 0 || (Pf * X.homogeneous()).z() <= 0 ||
          cos_par > std::cos(options_.min_parallax_deg * M_PI / 180.0) ||
          (X - cn).norm() > options_.max_depth_m)
        continue;
      l.started = true;
      l.point = X;
      // Wide: a quarter of the depth (the DLT at small parallax is poor along the ray).
      l.covariance = std::pow(0.25 * (X - cn).norm(), 2) * Eigen::Matrix3d::Identity();
      continue;
    }
    // Update from the pixel: h(X) = K (R X + t), its Jacobian through the camera coordinates.
    const Eigen::Vector3d c = camera_T_map * l.point;
    if (c.z() <= 0.05) continue;
    Eigen::Matrix<double, 2, 3> J;
    J << K(0, 0) / c.z(), 0, -K(0, 0) * c.x() / (c.z() * c.z()), 0, K(1, 1) / c.z(),
        -K(1, 1) * c.y() / (c.z() * c.z());
    const Eigen::Matrix<double, 2, 3> H = J * camera_T_map.linear();
    const Eigen::Vector2d predicted(K(0, 0) * c.x() / c.z() + K(0, 2),
                                    K(1, 1) * c.y() / c.z() + K(1, 2));
    const Eigen::Vector2d innovation = x - predicted;
    const Eigen::Matrix2d S =
        H * l.covariance * H.transpose() + sigma_px * sigma_px * Eigen::Matrix2d::Identity();
    if (innovation.dot(S.ldlt().solve(innovation)) > 13.8) continue;  // chi-square 99.9 %, 2 dof
    const Eigen::Matrix<double, 3, 2> G = l.covariance * H.transpose() * S.inverse();
    l.point += G * innovation;
    l.covariance = (Eigen::Matrix3d::Identity() - G * H) * l.covariance;
  }
}

std::vector<std::vector<std::optional<Eigen::Vector3d>>> VisualMapBuilder::ekf_points() const {
  std::vector<std::vector<std::optional<Eigen::Vector3d>>> out(map_.nodes.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i].resize(map_.nodes[i].pixels.size());
    for (std::size_t j = 0; i < landmarks_.size() && j < landmarks_[i].size(); ++j)
      if (landmarks_[i][j].started) out[i][j] = landmarks_[i][j].point;
  }
  return out;
}

VisualMap VisualMapBuilder::finish() {
  if (previous_) map_.nodes.push_back(std::move(*previous_));
  previous_.reset();
  const int n = static_cast<int>(map_.nodes.size());
  parallax_.assign(n, {});
  for (int i = 0; i < n; ++i) parallax_[i].assign(map_.nodes[i].pixels.size(), 0.0);
  map_.edges.clear();
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const MapNode& a = map_.nodes[i];
      const MapNode& b = map_.nodes[j];
      const auto m =
          match_geometric(a.pixels, a.descriptors, b.pixels, b.descriptors, options_.match);
      const int k = static_cast<int>(m.inliers.size());
      if (k < options_.edge_min_inliers) continue;
      const MapEdge e{i, j, k};
      map_.edges.push_back(e);
      if (geometry::position_distance(a.pose, b.pose) >= options_.min_baseline_m)
        triangulate_edge(e, m.inliers);
    }
  }
  return map_;
}

}  // namespace visnav::mapping
