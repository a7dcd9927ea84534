"""visnav_ros against a real roscore (issue 27): a bag recorded from the simulator (`visnav run
--bag`) played into the node gives the cmd_vel stream `visnav drive --camera bag:` computes on the
same frames; stopping the images zeroes cmd_vel; a mismatched or malformed camera_info is one clear
error and a stopped robot.

Each test class starts its own roscore on a free port (ROS_MASTER_URI), so the suite needs no
running ROS and runs beside others. Needs Debian's ROS 1 Python (rosbag) in /usr/bin/python3.
"""
import csv
import json
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import unittest

import rosbag

CLI = os.environ.get("VISNAV_CLI", "visnav")
NODE = os.environ.get("VISNAV_ROS_NODE", "visnav_ros")
# IBVS alone on the colour target, straight ahead: it converges in about 11 s of simulated time
# without losing the target, so every frame's command is the controller's (replay_test.cpp).
SCENARIO = ["ibvs-colour-ahead", "--set", "controller.type=ibvs", "--set",
            "controller.depth=apparent_size"]
NODE_PARAMS = ["_scenario:=ibvs-colour-ahead", "_controller/type:=ibvs",
               "_controller/depth:=apparent_size", "image:=/camera/image_raw",
               "camera_info:=/camera/camera_info", "goal_image:=/visnav/goal_image"]
INPUTS = ["/camera/image_raw", "/camera/camera_info", "/visnav/goal_image"]


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class RosTestCase(unittest.TestCase):
    """A roscore of its own, a temporary folder and the simulated run's bag."""

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="visnav_ros_")
        port = free_port()
        cls.env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}",
                       ROS_HOME=os.path.join(cls.dir, "ros_home"), ROS_LOG_DIR=os.path.join(cls.dir, "log"))
        cls.core = subprocess.Popen(["roscore", "-p", str(port)], env=cls.env,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                    start_new_session=True)
        deadline = time.time() + 30
        while subprocess.run(["rostopic", "list"], env=cls.env, capture_output=True).returncode:
            if time.time() > deadline or cls.core.poll() is not None:
                raise RuntimeError("roscore did not start")
            time.sleep(0.3)
        cls.bag = os.path.join(cls.dir, "run.bag")
        run = subprocess.run([CLI, "run", *SCENARIO, "--set", "run.video=false", "--quiet",
                              "--out", os.path.join(cls.dir, "run"), "--bag", cls.bag],
                             capture_output=True, text=True)
        assert run.returncode == 0, run.stderr

    @classmethod
    def tearDownClass(cls):
        os.killpg(cls.core.pid, signal.SIGINT)
        try:
            cls.core.wait(15)
        except subprocess.TimeoutExpired:
            os.killpg(cls.core.pid, signal.SIGKILL)
        shutil.rmtree(cls.dir, ignore_errors=True)

    def start(self, args, **kw):
        return subprocess.Popen(args, env=self.env, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, **kw)

    def drive_node(self, bag, node_params, play_args=(), record=("/cmd_vel",)):
        """Records `record` while `bag`'s inputs play into the node; (node exit code, stderr,
        recorded bag path)."""
        out = os.path.join(self.dir, f"rec-{time.time_ns()}.bag")
        # Its own process group: `rosbag record` runs the recorder as a child, which must get the
        # SIGINT too to close the bag.
        rec = self.start(["rosbag", "record", "-O", out, *record], start_new_session=True)
        node = self.start([NODE, *NODE_PARAMS, *node_params])
        # The recorder hears the node's first command: wait until it is connected to cmd_vel.
        deadline = time.time() + 30
        while time.time() < deadline:
            info = subprocess.run(["rostopic", "info", "/cmd_vel"], env=self.env,
                                  capture_output=True, text=True).stdout
            pubs, _, subs = info.partition("Subscribers:")
            if "/visnav" in pubs and "record" in subs:
                break
            time.sleep(0.2)
        # The master lists the subscription before the connection is up; a loaded machine takes
        # longer (a command published before it is lost to the recorder).
        time.sleep(2.0)
        # The recorder and the node are subscribed before the first image: rosbag play waits
        # for a subscriber on each topic it plays.
        play = subprocess.run(["rosbag", "play", "--wait-for-subscribers", bag, "--topics",
                               *INPUTS, *play_args], env=self.env, capture_output=True,
                              text=True, timeout=180)
        self.assertEqual(play.returncode, 0, play.stderr)
        try:
            _, err = node.communicate(timeout=120)
        finally:
            if node.poll() is None:
                node.kill()
        time.sleep(3.0)  # the last messages reach the recorder (slower on a loaded machine)
        os.killpg(rec.pid, signal.SIGINT)
        rec.wait(30)
        deadline = time.time() + 30
        while not os.path.exists(out) and time.time() < deadline:  # renamed from .active
            time.sleep(0.2)
        return node.returncode, err, out


def twists(path):
    with rosbag.Bag(path) as b:
        return [(t.to_sec(), m.linear.x, m.angular.z)
                for _, m, t in b.read_messages(topics=["/cmd_vel"])]


class NodeReplayTest(RosTestCase):

    def test_bag_lists_the_topics(self):
        with rosbag.Bag(self.bag) as b:
            topics = b.get_type_and_topic_info().topics
        for topic, kind in [("/camera/image_raw", "sensor_msgs/Image"),
                            ("/camera/camera_info", "sensor_msgs/CameraInfo"),
                            ("/cmd_vel", "geometry_msgs/Twist"), ("/odom", "nav_msgs/Odometry"),
                            ("/tf", "tf2_msgs/TFMessage"), ("/tf_static", "tf2_msgs/TFMessage"),
                            ("/visnav/true_pose", "geometry_msgs/PoseStamped"),
                            ("/visnav/markers", "visualization_msgs/MarkerArray"),
                            ("/visnav/view", "sensor_msgs/Image"),
                            ("/visnav/goal_image", "sensor_msgs/Image"),
                            ("/visnav/world", "visualization_msgs/MarkerArray"),
                            ("/diagnostics", "diagnostic_msgs/DiagnosticArray")]:
            self.assertIn(topic, topics)
            self.assertEqual(topics[topic].msg_type, kind)
        self.assertGreater(topics["/camera/image_raw"].message_count, 100)

    def test_launch_files_name_the_node(self):
        env = dict(self.env, ROS_PACKAGE_PATH=os.environ["VISNAV_ROS_PACKAGE_PATH"])
        for launch, extra in [("epipolar-homing.launch", []), ("ibvs-colour.launch", []),
                              ("fov-path-ibvs.launch", []), ("learned-servo.launch", []),
                              ("replay.launch", ["bag:=" + self.bag])]:
            r = subprocess.run(["roslaunch", "--args", "/visnav", "visnav", launch, *extra],
                               env=env, capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, launch + ": " + r.stderr)
            self.assertIn("visnav_ros", r.stdout, launch)
            self.assertIn("image:=/camera/image_raw", r.stdout, launch)

    def test_cmd_vel_equals_visnav_drive_on_the_same_frames(self):
        jsonl = os.path.join(self.dir, "drive.jsonl")
        drive = subprocess.run([CLI, "drive", *SCENARIO, "--camera", "bag:" + self.bag,
                                "--robot", "jsonl:" + jsonl], capture_output=True, text=True)
        self.assertEqual(drive.returncode, 0, drive.stderr)
        with open(jsonl) as f:
            expected = [json.loads(line) for line in f if line.strip()]
        # Every image is processed (a deep queue) and none is given up on (a long timeout), as
        # visnav drive processes every image of the bag.
        code, err, out = self.drive_node(self.bag, ["_queue_size:=200", "_frame_timeout:=5"])
        self.assertEqual(code, 0, err)
        self.assertIn("converged", err)
        got = twists(out)
        self.assertEqual(len(got), len(expected), err)
        for i, ((_, v, w), e) in enumerate(zip(got, expected)):
            self.assertAlmostEqual(v, e["v"], places=9, msg=f"step {i}")
            self.assertAlmostEqual(w, e["omega"], places=9, msg=f"step {i}")
        self.assertGreater(max(abs(e["v"]) for e in expected), 0.1)  # it did drive

    def test_images_stopping_zero_cmd_vel(self):
        # 4 s of the 11 s drive: the robot is moving fast when the images stop.
        # The target counts as lost for 6 s (run.lost_timeout_s; the scenario's is shorter): a
        # loaded machine that stalls the node for seconds still leaves it periods to command (at
        # 3 s, a run beside a sweep and a build, load 12 on 2 cores, saw one command after the
        # images stopped).
        code, err, out = self.drive_node(self.bag, ["_queue_size:=200", "_run/lost_timeout_s:=6"],
                                         ["--duration", "4"],
                                         record=("/cmd_vel", "/camera/image_raw"))
        self.assertEqual(code, 1, err)  # not converged: the target was lost for good
        with rosbag.Bag(out) as b:
            last_image = max(t.to_sec() for _, _, t in b.read_messages(topics=["/camera/image_raw"]))
        commands = twists(out)
        moving = [c for c in commands if c[0] <= last_image]
        after = [c for c in commands if c[0] > last_image + 0.01]
        self.assertGreater(max(abs(v) for _, v, _ in moving), 0.1)
        # It keeps commanding, one twist per period, until the target has been lost for
        # run.lost_timeout_s (fewer periods when a loaded machine stalls the node).
        self.assertGreaterEqual(len(after), 2, err)
        # The first command after the images stop is the frame's own (in flight); the next, one
        # period later, is zero, and so is every later one.
        self.assertTrue(all(v == 0 and w == 0 for _, v, w in after[1:]), after[:5])
        self.assertIn("watchdog", err)


class EpipolarBagReplayTest(unittest.TestCase):
    """Issue 27's done-when: `visnav run epipolar-homing --bag` then `visnav drive
    epipolar-homing --camera bag:` gives the run's commands (its odometry from the bag's /odom:
    the last metre steers by odometry, and the simulated odometry is noisy)."""

    def test_drive_on_the_bag_gives_the_runs_commands(self):
        d = tempfile.mkdtemp(prefix="visnav_eh_")
        try:
            bag = os.path.join(d, "run.bag")
            run = subprocess.run([CLI, "run", "epipolar-homing", "--set", "run.video=false",
                                  "--quiet", "--out", os.path.join(d, "run"), "--bag", bag],
                                 capture_output=True, text=True)
            self.assertEqual(run.returncode, 0, run.stderr)
            jsonl = os.path.join(d, "drive.jsonl")
            drive = subprocess.run([CLI, "drive", "epipolar-homing", "--camera", "bag:" + bag,
                                    "--robot", "jsonl:" + jsonl], capture_output=True, text=True)
            self.assertEqual(drive.returncode, 0, drive.stderr)
            with open(os.path.join(d, "run", "trajectory.csv")) as f:
                rows = list(csv.DictReader(f))
            with open(jsonl) as f:
                replayed = [json.loads(line) for line in f if line.strip()]
            # The run's last controller step ("done"); the simulation then settles, stopped.
            converged = next(i for i, r in enumerate(rows) if r["phase"] == "done")
            self.assertGreater(converged, 100)
            self.assertGreaterEqual(len(replayed), converged + 1)
            for i in range(converged + 1):
                self.assertAlmostEqual(replayed[i]["t"], float(rows[i]["t"]), places=9)
                self.assertAlmostEqual(replayed[i]["v"], float(rows[i]["v"]), places=9, msg=i)
                self.assertAlmostEqual(replayed[i]["omega"], float(rows[i]["omega"]), places=9,
                                       msg=i)
                self.assertEqual(replayed[i]["phase"], rows[i]["phase"], i)
        finally:
            shutil.rmtree(d, ignore_errors=True)


class BadCameraInfoTest(RosTestCase):

    def bad_bag(self, edit):
        """The first 20 images of the run with their camera_info changed by `edit`."""
        path = os.path.join(self.dir, f"bad-{time.time_ns()}.bag")
        with rosbag.Bag(self.bag) as src, rosbag.Bag(path, "w") as dst:
            n = 0
            for topic, msg, t in src.read_messages(topics=INPUTS):
                if topic == "/camera/camera_info":
                    edit(msg)
                dst.write(topic, msg, t)
                n += topic == "/camera/image_raw"
                if n >= 20:
                    break
        return path

    def check_stopped_with(self, bag, words):
        code, err, out = self.drive_node(bag, ["_wait:=20"])
        self.assertEqual(code, 2, err)
        lines = [l for l in err.splitlines() if l.startswith("visnav_ros:") and "waiting" not in l]
        self.assertEqual(len(lines), 1, err)
        for w in words:
            self.assertIn(w, lines[0])
        got = twists(out)
        self.assertTrue(got, "no stop command on cmd_vel")
        self.assertTrue(all(v == 0 and w == 0 for _, v, w in got), got)

    def test_bad_parameters_and_no_master(self):
        for params, words in [(["_scenario:=no-such-scenario"], ["no-such-scenario"]),
                              (["_scenario:=stereo-mapping"], ["runs in simulation only"]),
                              (["_scenario:=ibvs-colour-ahead", "_run/max_tme:=3"],
                               ["max_tme"])]:
            # Its own name: `_x:=` parameters stay on the master under the node's name, and the
            # other tests' node (/visnav) must not inherit a bad one.
            r = subprocess.run([NODE, "__name:=visnav_bad", *params], env=self.env,
                               capture_output=True, text=True, timeout=60)
            self.assertEqual(r.returncode, 2, r.stderr)
            lines = [l for l in r.stderr.splitlines() if l.startswith("visnav_ros:")]
            self.assertEqual(len(lines), 1, r.stderr)
            for w in words:
                self.assertIn(w, lines[0])
        env = dict(self.env, ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}")
        r = subprocess.run([NODE], env=env, capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("no ROS master at", r.stderr)

    def test_camera_info_of_another_size(self):
        def bigger(info):
            info.width, info.height = 640, 480
        self.check_stopped_with(self.bad_bag(bigger), ["camera_info says 640x480",
                                                       "the image is 320x240"])

    def test_uncalibrated_camera_info(self):
        def zero_k(info):
            info.K = [0.0] * 9
        self.check_stopped_with(self.bad_bag(zero_k), ["K is zero"])

    def test_unknown_distortion_model(self):
        def fisheye(info):
            info.distortion_model = "equidistant"
            info.D = [0.1, 0.0, 0.0, 0.0]
        self.check_stopped_with(self.bad_bag(fisheye), ["distortion_model", "equidistant"])


if __name__ == "__main__":
    unittest.main()
