#include "visnav/io/robot_adapters.hpp"

#include <fcntl.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstring>
#include <nlohmann/json.hpp>

#include "visnav/core/error.hpp"

namespace visnav::io {

std::string command_json(double t, const geometry::Twist2& twist, const robot::WheelSpeeds& wheels,
                         std::string_view phase, std::string_view status) {
  // Keys in the documented order (ordered_json), so the lines read well in a terminal.
  nlohmann::ordered_json j;
  j["t"] = t;
  j["v"] = twist.v;
  j["omega"] = twist.omega;
  j["wheel_left"] = wheels.left;
  j["wheel_right"] = wheels.right;
  j["phase"] = std::string(phase);
  j["status"] = std::string(status);
  // Invalid UTF-8 in a phase name must not throw mid-run: replace it.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

// ---- CommandStreamRobot -------------------------------------------------------------------

CommandStreamRobot::CommandStreamRobot(const robot::DiffDriveParams& params,
                                       const geometry::Pose2& start)
    : params_(params), pose_(start) {
  params_.validate();
}

void CommandStreamRobot::annotate(double t, std::string_view phase, std::string_view status) {
  if (annotated_ && std::isfinite(t) && t > t_) {
    pose_ = geometry::integrate_arc(pose_, current_, t - t_);
  }
  if (std::isfinite(t) && (!annotated_ || t > t_)) t_ = t;
  annotated_ = true;
  phase_ = phase;
  status_ = status;
}

void CommandStreamRobot::command(const geometry::Twist2& twist) {
  current_ = std::isfinite(twist.v) && std::isfinite(twist.omega) ? twist : geometry::Twist2{};
  last_ = command_json(t_, current_, robot::to_wheel_speeds(current_, params_), phase_, status_);
  send(last_);
  ++sent_;
}

void CommandStreamRobot::stop() { command({}); }

// ---- JsonlRobot ---------------------------------------------------------------------------

JsonlRobot::JsonlRobot(const std::string& path, const robot::DiffDriveParams& params,
                       const geometry::Pose2& start)
    : CommandStreamRobot(params, start) {
  // A reader that closes its end must give EPIPE (reported below), not kill the process.
  std::signal(SIGPIPE, SIG_IGN);
  if (path.empty() || path == "-") {
    name_ = "jsonl robot adapter (stdout)";
    fd_ = STDOUT_FILENO;
    return;
  }
  name_ = "jsonl robot adapter '" + path + "'";
  // For a FIFO this blocks until a reader opens it; O_TRUNC is ignored for FIFOs.
  do {
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  } while (fd_ < 0 && errno == EINTR);
  if (fd_ < 0) fail("{}: cannot open for writing: {}", name_, std::strerror(errno));
  owns_fd_ = true;
}

JsonlRobot::~JsonlRobot() {
  if (owns_fd_ && fd_ >= 0) ::close(fd_);
}

void JsonlRobot::send(const std::string& json) {
  if (!error_.empty()) fail("{}: {}", name_, error_);
  const std::string line = json + '\n';
  // One write() per line: a line below PIPE_BUF (4096 bytes) reaches a pipe reader whole.
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(fd_, line.data() + done, line.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = errno;
      error_ = fmt::format("write failed: {}{}", std::strerror(err),
                           err == EPIPE ? " (the reader of the stream went away)" : "");
      fail("{}: {}", name_, error_);
    }
    done += static_cast<std::size_t>(n);
  }
}

void JsonlRobot::stop() {
  if (!error_.empty()) return;  // already reported by the command() that failed
  CommandStreamRobot::stop();
}

// ---- UdpRobot -----------------------------------------------------------------------------

UdpRobot::UdpRobot(const std::string& host, int port, const robot::DiffDriveParams& params,
                   const geometry::Pose2& start)
    : CommandStreamRobot(params, start), name_(fmt::format("udp robot adapter {}:{}", host, port)) {
  require(port >= 1 && port <= 65535, "{}: port {} is not in 1..65535", name_, port);
  require(!host.empty(), "udp robot adapter: empty host (use 127.0.0.1 for this machine)");
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  const int rc = ::getaddrinfo(host.c_str(), service.c_str(), &hints, &found);
  if (rc != 0 || found == nullptr) {
    fail("{}: cannot resolve host '{}': {}", name_, host, ::gai_strerror(rc));
  }
  // "localhost" often resolves to ::1 first; a bridge listening on 0.0.0.0 / 127.0.0.1 expects
  // IPv4, so prefer an IPv4 address when the host has one.
  const addrinfo* use = found;
  for (const addrinfo* a = found; a != nullptr; a = a->ai_next) {
    if (a->ai_family == AF_INET) {
      use = a;
      break;
    }
  }
  std::memcpy(&address_, use->ai_addr, use->ai_addrlen);
  address_length_ = use->ai_addrlen;
  fd_ = ::socket(use->ai_family, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  const int err = errno;
  ::freeaddrinfo(found);
  if (fd_ < 0) fail("{}: cannot create a UDP socket: {}", name_, std::strerror(err));
}

UdpRobot::~UdpRobot() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpRobot::send(const std::string& json) {
  const std::string datagram = json + '\n';
  // sendto() on an unconnected socket: a missing listener (ICMP port unreachable) is not
  // reported, so the loop keeps running while the bridge starts.
  ssize_t n;
  do {
    n = ::sendto(fd_, datagram.data(), datagram.size(), MSG_NOSIGNAL,
                 reinterpret_cast<const sockaddr*>(&address_), address_length_);
  } while (n < 0 && errno == EINTR);
  if (n < 0) fail("{}: sendto failed: {}", name_, std::strerror(errno));
}

// ---- open_robot_adapter -------------------------------------------------------------------

namespace {

constexpr const char* kAdapterForms =
    "jsonl (stdout), jsonl:PATH (file or FIFO), udp:PORT (127.0.0.1), udp:HOST:PORT";

int parse_port(const std::string& text, const std::string& spec) {
  int port = 0;
  const auto res = std::from_chars(text.data(), text.data() + text.size(), port);
  require(!text.empty() && res.ec == std::errc() && res.ptr == text.data() + text.size() &&
              port >= 1 && port <= 65535,
          "robot adapter '{}': port '{}' is not a number in 1..65535", spec, text);
  return port;
}

}  // namespace

std::unique_ptr<robot::Robot> open_robot_adapter(const std::string& spec,
                                                 const robot::DiffDriveParams& params) {
  if (spec == "jsonl") return std::make_unique<JsonlRobot>("", params);
  if (spec.rfind("jsonl:", 0) == 0) {
    const std::string path = spec.substr(6);
    require(!path.empty(), "robot adapter '{}': empty path; accepted forms: {}", spec,
            kAdapterForms);
    return std::make_unique<JsonlRobot>(path, params);
  }
  if (spec.rfind("udp:", 0) == 0) {
    const std::string rest = spec.substr(4);
    const std::size_t colon = rest.rfind(':');
    if (colon == std::string::npos) {
      return std::make_unique<UdpRobot>("127.0.0.1", parse_port(rest, spec), params);
    }
    std::string host = rest.substr(0, colon);
    if (host.size() >= 2 && host.front() == '[' && host.back() == ']') {
      host = host.substr(1, host.size() - 2);  // [::1]
    }
    require(!host.empty(), "robot adapter '{}': empty host; accepted forms: {}", spec,
            kAdapterForms);
    return std::make_unique<UdpRobot>(host, parse_port(rest.substr(colon + 1), spec), params);
  }
  fail("unknown robot adapter '{}'; accepted forms: {}", spec, kAdapterForms);
}

}  // namespace visnav::io
