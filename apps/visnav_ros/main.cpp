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

#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <regex>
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

/// roscpp waits for the master forever (ros::init already sets the _param:= parameters on it):
/// a TCP connect to ROS_MASTER_URI first, so a missing roscore is an error, not a hang.
void require_master() {
  const char* env = std::getenv("ROS_MASTER_URI");
  const std::string uri = env && *env ? env : "http://localhost:11311";
  const std::regex form(R"(^\w+://([^:/]+):(\d+)/?$)");
  std::smatch m;
  if (!std::regex_match(uri, m, form))
    throw visnav::Error(fmt::format("ROS_MASTER_URI '{}' is not http://HOST:PORT", uri));
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  bool up = false;
  if (getaddrinfo(m[1].str().c_str(), m[2].str().c_str(), &hints, &found) == 0) {
    for (addrinfo* a = found; a && !up; a = a->ai_next) {
      const int fd = socket(a->ai_family, a->ai_socktype, a->ai_protocol);
      if (fd < 0) continue;
      up = connect(fd, a->ai_addr, a->ai_addrlen) == 0;
      close(fd);
    }
    freeaddrinfo(found);
  }
  if (!up)
    throw visnav::Error(fmt::format("no ROS master at {} (start roscore, or set ROS_MASTER_URI)",
                                    uri));
}

}  // namespace

int main(int argc, char** argv) {
  try {
    require_master();
  } catch (const std::exception& e) {
    std::cerr << "visnav_ros: " << e.what() << "\n";
    return 2;
  }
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
