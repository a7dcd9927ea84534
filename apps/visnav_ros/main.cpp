// visnav_ros: a drivable visnav system as a ROS 1 node (docs/ros.md).
//
//   visnav_ros _scenario:=epipolar-homing [_goal_image:=goal.png] [_use_camera_info:=true]
//              [_queue_size:=1] [_frame_timeout:=0] [_wait:=30] [_stereo:=false]
//              [_controller/gain:=0.5 ...] [image:=/camera/image_raw camera_info:=...]
//
// Every other private parameter is a scenario override: `_run/max_time:=30` is `--set
// run.max_time=30`. Exit codes as the CLI's: 0 converged, 1 ended otherwise, 2 bad input.
#include <fmt/format.h>
#include <ros/ros.h>

#include <csignal>
#include <iostream>
#include <set>

#include "visnav/core/error.hpp"
#include "visnav/ros/node.hpp"

namespace {

void on_signal(int) { visnav::ros1::request_stop(); }

/// An XmlRpc parameter as the text of a YAML scalar or list.
std::string yaml_text(XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return static_cast<bool>(v) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt:
      return std::to_string(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble:
      return fmt::format("{:.17g}", static_cast<double>(v));
    case XmlRpc::XmlRpcValue::TypeString:
      return static_cast<std::string>(v);
    case XmlRpc::XmlRpcValue::TypeArray: {
      std::string s = "[";
      for (int i = 0; i < v.size(); ++i) s += (i ? ", " : "") + yaml_text(v[i]);
      return s + "]";
    }
    default:
      throw visnav::Error("unsupported parameter type (use a number, string, bool or list)");
  }
}

visnav::ros1::NodeOptions read_parameters(ros::NodeHandle& pnh) {
  visnav::ros1::NodeOptions o;
  pnh.param<std::string>("scenario", o.scenario, o.scenario);
  pnh.param<std::string>("goal_image", o.goal_image, "");
  pnh.param("use_camera_info", o.use_camera_info, true);
  pnh.param("wait", o.wait_s, o.wait_s);
  pnh.param("frame_timeout", o.frame_timeout_s, 0.0);
  pnh.param("queue_size", o.queue_size, 1);
  pnh.param("stereo", o.stereo, false);
  const std::set<std::string> own{"scenario",      "goal_image", "use_camera_info", "wait",
                                  "frame_timeout", "queue_size", "stereo"};
  std::vector<std::string> names;
  ros::param::getParamNames(names);
  const std::string prefix = pnh.getNamespace() + "/";
  for (const std::string& name : names) {
    if (name.rfind(prefix, 0) != 0) continue;
    std::string key = name.substr(prefix.size());
    if (own.count(key)) continue;
    XmlRpc::XmlRpcValue value;
    if (!pnh.getParam(key, value)) continue;
    for (char& c : key)
      if (c == '/') c = '.';
    try {
      o.sets.push_back(key + "=" + yaml_text(value));
    } catch (const visnav::Error& e) {
      throw visnav::Error(fmt::format("parameter ~{}: {}", name.substr(prefix.size()), e.what()));
    }
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "visnav", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  int code = 2;
  try {
    ros::NodeHandle pnh("~");
    const visnav::ros1::NodeOptions o = read_parameters(pnh);
    const visnav::ros1::NodeResult r = visnav::ros1::run_node(
        o, [](const std::string& line) { std::cerr << "visnav_ros: " << line << "\n"; });
    std::cerr << "visnav_ros: " << r.summary << "\n";
    code = r.converged ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "visnav_ros: " << e.what() << "\n";
  }
  // Let the last (zero) twist leave before the connections close.
  ros::WallDuration(0.3).sleep();
  ros::shutdown();
  return code;
}
