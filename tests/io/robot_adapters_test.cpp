#include "visnav/io/robot_adapters.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "visnav/core/error.hpp"

#include "../support/temp_dir_test.hpp"

namespace visnav::io {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class RobotAdaptersTest : public test::TempDirTest {
 protected:
  RobotAdaptersTest() : TempDirTest("visnav_io_robot_") {}
};

robot::DiffDriveParams params() {
  robot::DiffDriveParams p;
  p.wheel_radius = 0.1;
  p.axle_length = 0.4;
  return p;
}

std::vector<json> read_lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<json> out;
  std::string line;
  while (std::getline(in, line)) out.push_back(json::parse(line));
  return out;
}

// The sequence the tests drive: (t, v, omega, phase, status).
struct Step {
  double t, v, omega;
  const char* phase;
  const char* status;
};
const std::vector<Step> kSteps = {{0.0, 0.2, 0.0, "approach", "running"},
                                  {0.5, 0.2, 0.5, "turn", "running"},
                                  {1.5, -0.1, -1.0, "final", "converged"}};

void drive(robot::Robot& r) {
  for (const Step& s : kSteps) {
    r.annotate(s.t, s.phase, s.status);
    r.command({s.v, s.omega});
  }
}

void expect_step(const json& j, const Step& s) {
  EXPECT_DOUBLE_EQ(j.at("t").get<double>(), s.t);
  EXPECT_DOUBLE_EQ(j.at("v").get<double>(), s.v);
  EXPECT_DOUBLE_EQ(j.at("omega").get<double>(), s.omega);
  // wR = (v + omega l / 2) / r, wL = (v - omega l / 2) / r with r = 0.1, l = 0.4.
  EXPECT_NEAR(j.at("wheel_left").get<double>(), (s.v - s.omega * 0.2) / 0.1, 1e-12);
  EXPECT_NEAR(j.at("wheel_right").get<double>(), (s.v + s.omega * 0.2) / 0.1, 1e-12);
  // And back through the library's own forward kinematics.
  const geometry::Twist2 back = robot::to_twist(
      {j.at("wheel_left").get<double>(), j.at("wheel_right").get<double>()}, params());
  EXPECT_NEAR(back.v, s.v, 1e-12);
  EXPECT_NEAR(back.omega, s.omega, 1e-12);
  EXPECT_EQ(j.at("phase").get<std::string>(), s.phase);
  EXPECT_EQ(j.at("status").get<std::string>(), s.status);
}

TEST_F(RobotAdaptersTest, JsonlFileLinesParseBackWithWheelSpeeds) {
  const fs::path file = dir_ / "cmd.jsonl";
  {
    JsonlRobot r(file.string(), params());
    drive(r);
    r.stop();
    EXPECT_EQ(r.messages_sent(), 4u);
    // Flushed at once: the lines are in the file while the adapter is still open.
    EXPECT_EQ(read_lines(file).size(), 4u);
  }
  const std::vector<json> lines = read_lines(file);
  ASSERT_EQ(lines.size(), 4u);
  for (std::size_t i = 0; i < kSteps.size(); ++i) expect_step(lines[i], kSteps[i]);
  // stop(): a zero command with the last annotation.
  expect_step(lines[3], {1.5, 0.0, 0.0, "final", "converged"});
  // Keys in the documented order.
  std::ifstream in(file);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first.find("\"t\""), 1u);
  EXPECT_LT(first.find("\"wheel_right\""), first.find("\"phase\""));
}

TEST_F(RobotAdaptersTest, NonFiniteTwistIsSentAsZero) {
  const fs::path file = dir_ / "nan.jsonl";
  {
    JsonlRobot r(file.string(), params());
    r.annotate(0.0, "p", "running");
    r.command({std::nan(""), 1.0});
  }
  const auto lines = read_lines(file);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].at("v").get<double>(), 0.0);
  EXPECT_EQ(lines[0].at("omega").get<double>(), 0.0);
  EXPECT_EQ(lines[0].at("wheel_left").get<double>(), 0.0);
}

TEST_F(RobotAdaptersTest, DeadReckoningOfCommandedTwists) {
  JsonlRobot r((dir_ / "odo.jsonl").string(), params(), {1.0, 2.0, 0.0});
  drive(r);
  // Each twist is held until the next annotated time: 0.2 m/s straight for 0.5 s, then the arc
  // (0.2, 0.5) for 1 s; the last command has not been held yet.
  geometry::Pose2 expected = geometry::integrate_arc({1.0, 2.0, 0.0}, {0.2, 0.0}, 0.5);
  expected = geometry::integrate_arc(expected, {0.2, 0.5}, 1.0);
  EXPECT_NEAR(r.odometry().x, expected.x, 1e-12);
  EXPECT_NEAR(r.odometry().y, expected.y, 1e-12);
  EXPECT_NEAR(r.odometry().theta, expected.theta, 1e-12);
  EXPECT_NEAR(expected.x, 1.0 + 0.1 + 2.0 * 0.2 * std::sin(0.5), 1e-12);  // hand check
  EXPECT_NEAR(r.odometry().theta, 0.5, 1e-12);
  r.annotate(2.0, "final", "converged");  // the reverse arc for 0.5 s
  expected = geometry::integrate_arc(expected, {-0.1, -1.0}, 0.5);
  EXPECT_NEAR(r.odometry().x, expected.x, 1e-12);
  EXPECT_NEAR(r.odometry().theta, 0.0, 1e-12);
  // After stop() nothing moves.
  r.stop();
  r.annotate(5.0, "stopped", "converged");
  EXPECT_NEAR(r.odometry().x, expected.x, 1e-12);
  EXPECT_NEAR(r.odometry().y, expected.y, 1e-12);
  // Time going backwards is not integrated.
  r.command({1.0, 0.0});
  r.annotate(4.0, "x", "running");
  EXPECT_NEAR(r.odometry().x, expected.x, 1e-12);
}

TEST_F(RobotAdaptersTest, FifoReadByAThread) {
  const fs::path fifo = dir_ / "cmd.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::vector<std::string> received;
  std::thread reader([&] {
    std::ifstream in(fifo);  // opening the read end unblocks the writer's open()
    std::string line;
    while (std::getline(in, line)) received.push_back(line);
  });
  {
    JsonlRobot r(fifo.string(), params());
    drive(r);
  }  // closing the write end gives the reader EOF
  reader.join();
  ASSERT_EQ(received.size(), kSteps.size());
  for (std::size_t i = 0; i < kSteps.size(); ++i) expect_step(json::parse(received[i]), kSteps[i]);
}

TEST_F(RobotAdaptersTest, ReaderGoneIsAnErrorNotACrash) {
  const fs::path fifo = dir_ / "gone.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::thread reader([&] {
    const int fd = ::open(fifo.c_str(), O_RDONLY);
    ::close(fd);  // goes away without reading
  });
  JsonlRobot r(fifo.string(), params());
  reader.join();
  r.annotate(0.0, "p", "running");
  try {
    r.command({0.1, 0.0});
    FAIL() << "write to a closed pipe accepted";
  } catch (const visnav::Error& e) {
    EXPECT_NE(std::string(e.what()).find("reader"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("gone.fifo"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(r.error().empty());
  EXPECT_NO_THROW(r.stop());  // cleanup after the reported failure stays quiet
  EXPECT_THROW(r.command({0.1, 0.0}), visnav::Error);
}

TEST_F(RobotAdaptersTest, UnwritablePathIsAnError) {
  try {
    JsonlRobot r((dir_ / "no" / "such" / "dir.jsonl").string());
    FAIL();
  } catch (const visnav::Error& e) {
    EXPECT_NE(std::string(e.what()).find("dir.jsonl"), std::string::npos) << e.what();
  }
}

// A UDP socket bound to an ephemeral loopback port.
struct UdpListener {
  int fd = -1;
  int port = 0;
  UdpListener() {
    fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    EXPECT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)), 0);
    socklen_t len = sizeof(a);
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.sin_port);
  }
  ~UdpListener() { ::close(fd); }
  /// One datagram, or "" after a 2 s timeout (so a broken sender fails the test, not hangs it).
  std::string receive() const {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 2000) != 1) return "";
    char buf[2048];
    const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
  }
};

TEST_F(RobotAdaptersTest, UdpOnLoopbackOneDatagramPerCommand) {
  UdpListener listener;
  ASSERT_GT(listener.port, 0);
  for (const std::string& spec :
       {"udp:" + std::to_string(listener.port), "udp:127.0.0.1:" + std::to_string(listener.port),
        "udp:localhost:" + std::to_string(listener.port)}) {
    SCOPED_TRACE(spec);
    auto r = open_robot_adapter(spec, params());
    drive(*r);
    r->stop();
    for (const Step& s : kSteps) {
      const std::string d = listener.receive();
      ASSERT_FALSE(d.empty());
      EXPECT_EQ(d.back(), '\n');
      expect_step(json::parse(d), s);
    }
    const std::string last = listener.receive();
    ASSERT_FALSE(last.empty());
    expect_step(json::parse(last), {1.5, 0.0, 0.0, "final", "converged"});
  }
}

TEST_F(RobotAdaptersTest, UdpWithoutListenerKeepsRunning) {
  int port = 0;
  {
    UdpListener probe;  // find a free port, then close it
    port = probe.port;
  }
  UdpRobot r("127.0.0.1", port, params());
  for (int i = 0; i < 5; ++i) {
    r.annotate(0.1 * i, "p", "running");
    EXPECT_NO_THROW(r.command({0.1, 0.0}));
  }
  EXPECT_EQ(r.messages_sent(), 5u);
}

TEST_F(RobotAdaptersTest, SpecsAndErrors) {
  const fs::path file = dir_ / "spec.jsonl";
  {
    auto r = open_robot_adapter("jsonl:" + file.string(), params());
    drive(*r);
  }
  EXPECT_EQ(read_lines(file).size(), 3u);
  EXPECT_NE(dynamic_cast<JsonlRobot*>(open_robot_adapter("jsonl", params()).get()), nullptr);

  const auto message = [](const std::string& spec) {
    try {
      open_robot_adapter(spec, params());
    } catch (const visnav::Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  for (const std::string bad : {"", "serial:/dev/ttyUSB0", "json", "jsonl:", "udp"}) {
    EXPECT_NE(message(bad).find("udp:HOST:PORT"), std::string::npos) << bad << ": " << message(bad);
  }
  for (const std::string bad : {"udp:", "udp:0", "udp:65536", "udp:12ab", "udp:host:", "udp:-5"}) {
    EXPECT_NE(message(bad).find("1..65535"), std::string::npos) << bad << ": " << message(bad);
  }
  EXPECT_NE(message("udp::9000").find("empty host"), std::string::npos) << message("udp::9000");
  const std::string unresolved = message("udp:no-such-host.invalid:9000");
  EXPECT_NE(unresolved.find("no-such-host.invalid"), std::string::npos) << unresolved;
  robot::DiffDriveParams broken = params();
  broken.wheel_radius = -1;
  EXPECT_THROW(open_robot_adapter("jsonl:" + file.string(), broken), visnav::Error);
}

}  // namespace
}  // namespace visnav::io
