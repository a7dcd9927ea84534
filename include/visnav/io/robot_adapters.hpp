#pragma once
// Robot adapters: robot::Robot implementations that forward each control period's command to a
// bridge process (a ROS node, a serial driver, ...) as one JSON object:
//
//   {"t":1.25,"v":0.3,"omega":-0.1,"wheel_left":3.48,"wheel_right":3.19,
//    "phase":"epipole-alignment","status":"running"}
//
// t is the loop time (s) given to annotate(), v (m/s) and omega (rad/s) the commanded body
// twist, wheel_left / wheel_right the wheel angular speeds (rad/s) of that twist for the
// configured robot::DiffDriveParams, phase and status the controller's (from annotate()).
// A non-finite twist is sent as zero (stop), as the simulated robot treats it.
//
// The channel is one way: a bridge has no way to report encoder readings back, so odometry() is
// dead reckoning of the commanded twists over the annotated times (each command held until the
// next annotate()), not a measurement.
#include <sys/socket.h>

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "visnav/geometry/pose2.hpp"
#include "visnav/robot/diff_drive.hpp"
#include "visnav/robot/robot.hpp"

namespace visnav::io {

/// The JSON text of one command (no trailing newline); see the top of this file.
std::string command_json(double t, const geometry::Twist2& twist, const robot::WheelSpeeds& wheels,
                         std::string_view phase, std::string_view status);

/// The part every adapter shares: wheel speeds, the JSON object, dead reckoning. Subclasses only
/// deliver the text (send()).
class CommandStreamRobot : public robot::Robot {
 public:
  /// visnav::Error if `params` is invalid (DiffDriveParams::validate()).
  CommandStreamRobot(const robot::DiffDriveParams& params, const geometry::Pose2& start);

  /// Remembers t, phase and status for the next message(s), and advances the dead-reckoning
  /// pose by the previous command held from the previous annotated time to t.
  void annotate(double t, std::string_view phase, std::string_view status) override;
  /// Sends one message with the twist and its wheel speeds.
  void command(const geometry::Twist2& twist) override;
  /// Sends one zero-velocity message (same t, phase and status as the last annotate()).
  void stop() override;
  /// Dead reckoning of the commanded twists up to the last annotated time (not a measurement).
  geometry::Pose2 odometry() const override { return pose_; }

  /// The last message sent (without newline); empty before the first.
  const std::string& last_message() const { return last_; }
  std::size_t messages_sent() const { return sent_; }

 protected:
  /// Delivers one JSON object; throws visnav::Error if it cannot.
  virtual void send(const std::string& json) = 0;
  /// The twist of the message being sent (a non-finite one already made zero).
  const geometry::Twist2& current() const { return current_; }

 private:
  robot::DiffDriveParams params_;
  geometry::Pose2 pose_;
  geometry::Twist2 current_;  // held since t_
  double t_ = 0.0;
  bool annotated_ = false;
  std::string phase_, status_, last_;
  std::size_t sent_ = 0;
};

/// One JSON object per line, written with one write(2) and so flushed at once, to stdout (path
/// empty or "-"), a regular file (created or truncated) or a named pipe (FIFO).
///
/// Opening a FIFO blocks until a reader opens the other end (POSIX open(2) semantics): start
/// the bridge first, or in parallel. SIGPIPE is ignored process-wide once a JsonlRobot exists,
/// so a reader that goes away gives EPIPE instead of killing the program: command() then throws
/// visnav::Error ("... reader gone?"), and later stop() calls are silent no-ops, so a loop that
/// stops the robot while unwinding does not throw twice.
class JsonlRobot : public CommandStreamRobot {
 public:
  /// visnav::Error naming the path if it cannot be opened for writing.
  explicit JsonlRobot(const std::string& path, const robot::DiffDriveParams& params = {},
                      const geometry::Pose2& start = {});
  ~JsonlRobot() override;
  JsonlRobot(const JsonlRobot&) = delete;
  JsonlRobot& operator=(const JsonlRobot&) = delete;

  void stop() override;
  /// Empty while writing works; the reason once a write has failed.
  const std::string& error() const { return error_; }

 protected:
  void send(const std::string& json) override;

 private:
  std::string name_;
  int fd_ = -1;
  bool owns_fd_ = false;
  std::string error_;
};

/// One UDP datagram per message (the JSON object plus a newline, so `nc -ul PORT` shows lines)
/// to host:port. Datagrams are fire-and-forget: no listener is not an error (the bridge may
/// start later), a failing sendto() is.
class UdpRobot : public CommandStreamRobot {
 public:
  /// `host` a numeric IPv4/IPv6 address or a name; visnav::Error naming host and port if the
  /// host does not resolve or the port is not in 1..65535.
  UdpRobot(const std::string& host, int port, const robot::DiffDriveParams& params = {},
           const geometry::Pose2& start = {});
  ~UdpRobot() override;
  UdpRobot(const UdpRobot&) = delete;
  UdpRobot& operator=(const UdpRobot&) = delete;

 protected:
  void send(const std::string& json) override;

 private:
  std::string name_;
  int fd_ = -1;
  sockaddr_storage address_{};
  socklen_t address_length_ = 0;
};

/// Builds an adapter from its command-line spec:
///   jsonl              JSON lines on stdout
///   jsonl:PATH         JSON lines to a file or FIFO
///   udp:PORT           UDP datagrams to 127.0.0.1:PORT
///   udp:HOST:PORT      UDP datagrams to HOST:PORT (an IPv6 HOST in brackets: udp:[::1]:9000)
/// Anything else is a visnav::Error listing these forms.
std::unique_ptr<robot::Robot> open_robot_adapter(const std::string& spec,
                                                 const robot::DiffDriveParams& params);

/// Another robot's commands, with odometry from elsewhere: a recording's (a bag's /odom at the
/// current image), so a replay sees the odometry the recorded run saw. Falls back to the inner
/// robot's odometry where `recorded` has none.
class RecordedOdometryRobot : public robot::Robot {
 public:
  RecordedOdometryRobot(robot::Robot& inner,
                        std::function<std::optional<geometry::Pose2>()> recorded)
      : inner_(inner), recorded_(std::move(recorded)) {}
  void command(const geometry::Twist2& twist) override { inner_.command(twist); }
  void stop() override { inner_.stop(); }
  void annotate(double t, std::string_view phase, std::string_view status) override {
    inner_.annotate(t, phase, status);
  }
  geometry::Pose2 odometry() const override { return recorded_().value_or(inner_.odometry()); }

 private:
  robot::Robot& inner_;
  std::function<std::optional<geometry::Pose2>()> recorded_;
};

}  // namespace visnav::io
