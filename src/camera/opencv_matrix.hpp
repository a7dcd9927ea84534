#pragma once
// Internal to the camera module's readers: the checks an opencv-matrix node of a FileStorage
// must pass before OpenCV reads it (OpenCV allocates rows x cols from the header before it
// looks at the data, so a mangled header asks for gigabytes).
#include <opencv2/core/persistence.hpp>
#include <string>

namespace visnav::camera::detail {

/// visnav::Error naming `path` and `key` unless `node` is a map with integer rows and cols in
/// 1..64 and a data list.
void check_opencv_matrix_node(const cv::FileNode& node, const std::string& path, const char* key);

/// The opencv-matrix `key` of `fs` as one-channel CV_64F, after check_opencv_matrix_node;
/// visnav::Error naming `path` and `key` if it is missing or not a valid matrix.
cv::Mat read_opencv_matrix(const cv::FileStorage& fs, const std::string& path, const char* key);

}  // namespace visnav::camera::detail
