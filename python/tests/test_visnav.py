"""Tests of the visnav Python module: each binding on real data against the CLI's --json output.

Run by ctest (tests/CMakeLists.txt) with PYTHONPATH=<build>/python, VISNAV_CLI=<visnav
executable> and VISNAV_SOURCE_DIR=<repository>.
"""
import glob
import json
import os
import subprocess
import tempfile
import unittest

import numpy as np

import visnav

SOURCE = os.environ.get("VISNAV_SOURCE_DIR",
                        os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("VISNAV_CLI", "visnav")
DATA = os.path.join(SOURCE, "data")
BOX = os.path.join(DATA, "box.png")
SCENE = os.path.join(DATA, "box_in_scene.png")
ALOE_L = os.path.join(DATA, "aloeL.jpg")
ALOE_R = os.path.join(DATA, "aloeR.jpg")
CHESSBOARDS = sorted(glob.glob(os.path.join(DATA, "chessboard", "left*.jpg")))
TWO_ROOMS = os.path.join(DATA, "maps", "two-rooms.yaml")


def cli_json(*args):
    """Runs `visnav ARGS --json` and returns its parsed stdout."""
    p = subprocess.run([CLI, *args, "--json"], capture_output=True, text=True, check=False)
    if p.returncode not in (0, 1):
        raise AssertionError(f"visnav {' '.join(args)} exited {p.returncode}: {p.stderr}")
    return json.loads(p.stdout)


def cli_error(*args):
    """Runs a failing `visnav ARGS` and returns its one-line message without the prefix."""
    p = subprocess.run([CLI, *args], capture_output=True, text=True, check=False)
    assert p.returncode == 2, (p.returncode, p.stderr)
    return p.stderr.strip().removeprefix("visnav: error: ")


def plain(value):
    """The value with its numpy arrays as lists, to compare with the CLI's JSON."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [plain(v) for v in value]
    return value


class RunTest(unittest.TestCase):
    def test_short_run_metrics(self):
        r = visnav.run("epipolar-homing-points", {"run.max_time": 5}, write_outputs=False)
        m = r["metrics"]
        self.assertIsNone(r["run_folder"])
        self.assertEqual(m["scenario"] if "scenario" in m else "epipolar-homing-points",
                         "epipolar-homing-points")
        for key in ("success", "status", "steps", "sim_time_s", "final", "path_length_m"):
            self.assertIn(key, m)
        self.assertLessEqual(m["sim_time_s"], 5.0 + 1e-9)
        self.assertGreater(m["steps"], 10)
        self.assertIsInstance(m["final"]["position_error_m"], float)
        self.assertEqual(r["success"], m["success"])

    def test_same_metrics_as_cli(self):
        with tempfile.TemporaryDirectory() as tmp:
            cli = cli_json("run", "epipolar-homing-points", "--set", "run.max_time=3",
                           "--set", "run.video=false", "--out", os.path.join(tmp, "cli"))
            py = visnav.run("epipolar-homing-points", {"run.max_time": 3, "run.video": False},
                            out=os.path.join(tmp, "py"))
            self.assertEqual(py["run_folder"], os.path.join(tmp, "py"))
            self.assertTrue(os.path.isfile(os.path.join(tmp, "py", "metrics.json")))
        m = py["metrics"]
        self.assertEqual(m["steps"], cli["steps"])
        self.assertEqual(m["status"], cli["status"])
        self.assertAlmostEqual(m["path_length_m"], cli["path_length_m"], places=9)
        self.assertAlmostEqual(m["final"]["position_error_m"], cli["final"]["position_error_m"],
                               places=9)

    def test_override_changes_the_run(self):
        a = visnav.run("epipolar-homing-points", {"run.max_time": 2}, write_outputs=False)
        b = visnav.run("epipolar-homing-points", {"run.max_time": 2, "robot.start.x": -1.5},
                       write_outputs=False)
        self.assertNotAlmostEqual(a["metrics"]["final"]["position_error_m"],
                                  b["metrics"]["final"]["position_error_m"], places=3)


class TwoViewTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.cli = cli_json("epipolar", BOX, SCENE)

    def check_same_as_cli(self, r):
        self.assertEqual(r["model"], self.cli["model"])
        for key in ("matches", "inliers", "inliers_F", "inliers_H"):
            self.assertEqual(r[key], self.cli[key], key)
        np.testing.assert_allclose(r["F"], np.reshape(self.cli["F"], (3, 3)), rtol=1e-9,
                                   atol=1e-12)
        np.testing.assert_allclose(r["H"], np.reshape(self.cli["H"], (3, 3)), rtol=1e-9,
                                   atol=1e-12)

    def test_paths_match_cli(self):
        r = visnav.two_view(BOX, SCENE)
        self.check_same_as_cli(r)
        # Two faces of a box in a cluttered scene: not planar, GRIC picks F, with many inliers.
        self.assertEqual(r["model"], "F")
        self.assertGreater(r["inliers_F"], 60)

    def test_arrays_in_arrays_out(self):
        img1, img2 = visnav.imread(BOX), visnav.imread(SCENE)
        self.assertEqual(img1.dtype, np.uint8)
        self.assertEqual(img1.shape, (223, 324, 3))
        r = visnav.two_view(img1, img2, features="sift", estimator="mapsac")
        self.check_same_as_cli(r)
        self.assertEqual(r["F"].shape, (3, 3))
        n = r["matches"]
        self.assertEqual(r["match_indices"].shape, (n, 2))
        self.assertEqual(r["x1"].shape, (n, 2))
        self.assertEqual(r["inlier_mask"].dtype, np.bool_)
        self.assertEqual(int(r["inlier_mask"].sum()), r["inliers"])
        self.assertEqual(int(r["inlier_mask_F"].sum()), r["inliers_F"])
        # H (one face of the box) maps its inliers of image 1 onto their matches in image 2 (within a few pixels).
        x1 = r["x1"][r["inlier_mask_H"]]
        x2 = r["x2"][r["inlier_mask_H"]]
        p = (r["H"] @ np.c_[x1, np.ones(len(x1))].T).T
        err = np.linalg.norm(p[:, :2] / p[:, 2:] - x2, axis=1)
        self.assertLess(np.median(err), 2.0)

    def test_other_options_follow_cli(self):
        cli = cli_json("epipolar", BOX, SCENE, "--features", "orb", "--estimator", "msac")
        r = visnav.two_view(BOX, SCENE, features="orb", estimator="msac")
        self.assertEqual(r["matches"], cli["matches"])
        self.assertEqual(r["inliers_H"], cli["inliers_H"])
        self.assertNotEqual(r["matches"], self.cli["matches"])  # control: ORB is not SIFT


class CalibrateTest(unittest.TestCase):
    def test_chessboards_match_cli(self):
        cli = cli_json("calibrate", *CHESSBOARDS, "--board", "9x6", "--square", "0.025",
                       "--fix-aspect-ratio")
        r = visnav.calibrate(CHESSBOARDS, board=(9, 6), square=0.025, fix_aspect_ratio=True)
        self.assertEqual(len(CHESSBOARDS), 13)
        self.assertEqual(r["views_used"], cli["views_used"])
        for key in ("rms_px", "fx", "fy", "cx", "cy"):
            self.assertAlmostEqual(r[key], cli[key], places=9, msg=key)
        np.testing.assert_allclose(r["distortion"], cli["distortion"], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(r["per_view_errors"], [v["rms_px"] for v in cli["views"]],
                                   rtol=1e-9)
        K = r["K"]
        self.assertEqual(K.shape, (3, 3))
        self.assertAlmostEqual(K[0, 0], r["fx"])
        self.assertAlmostEqual(K[1, 2], r["cy"])
        # OpenCV's published calibration of these images (data/chessboard/left_intrinsics.yml).
        self.assertAlmostEqual(r["fx"], 535.916, delta=2.0)
        self.assertAlmostEqual(r["cx"], 342.283, delta=2.0)
        self.assertLess(r["rms_px"], 0.5)

    def test_arrays_and_board_string(self):
        images = [visnav.imread(p, grey=True) for p in CHESSBOARDS[:6]]
        self.assertEqual(images[0].ndim, 2)
        r = visnav.calibrate(images, board="9x6", square=0.025)
        cli = cli_json("calibrate", *CHESSBOARDS[:6], "--board", "9x6", "--square", "0.025")
        self.assertAlmostEqual(r["fx"], cli["fx"], places=9)
        self.assertEqual(r["views"][0]["image"], "images[0]")


class DisparityTest(unittest.TestCase):
    def test_aloe_matches_cli(self):
        # Dense by default in both; --plain / plain=True the SGBM + filters alone.
        for flags, kwargs in (((), {}), (("--plain",), {"plain": True})):
            cli = cli_json("stereo", ALOE_L, ALOE_R, "--max-disparity", "192", *flags)
            r = visnav.disparity(ALOE_L, ALOE_R, max_disparity=192, **kwargs)
            self.assertAlmostEqual(r["density"], cli["density"], places=12, msg=str(flags))
        self.assertEqual(r["confidence"].shape, r["disparity"].shape)
        cli = cli_json("stereo", ALOE_L, ALOE_R, "--max-disparity", "192", "--plain")
        r = visnav.disparity(ALOE_L, ALOE_R, max_disparity=192, plain=True)
        d = r["disparity"]
        self.assertEqual(d.dtype, np.float32)
        self.assertEqual(d.shape, (cli["height"], cli["width"]))
        self.assertAlmostEqual(r["density"], cli["density"], places=12)
        valid = np.isfinite(d)
        self.assertAlmostEqual(valid.mean(), r["density"], places=6)
        self.assertGreater(r["density"], 0.5)
        # Aloe at this size: the background near 45 px, the plant's nearest leaves near 150 px.
        lo, median, hi = np.percentile(d[valid], [1, 50, 99])
        self.assertGreater(lo, 30)
        self.assertTrue(50 < median < 80, median)
        self.assertTrue(120 < hi < 180, hi)

    def test_arrays_and_control(self):
        left, right = visnav.imread(ALOE_L), visnav.imread(ALOE_R)
        r = visnav.disparity(left, right, max_disparity=192, plain=True)
        self.assertAlmostEqual(r["density"],
                               visnav.disparity(ALOE_L, ALOE_R, max_disparity=192,
                                                plain=True)["density"],
                               places=12)
        # Control: swapped images have no consistent positive disparity (plain: the dense
        # post-processing would fill the holes it leaves).
        swapped = visnav.disparity(right, left, max_disparity=192, plain=True)
        self.assertLess(swapped["density"], 0.5 * r["density"])


class ListsTest(unittest.TestCase):
    def test_systems_match_cli(self):
        r = visnav.systems()
        self.assertEqual(r, cli_json("systems"))
        names = [s["name"] for s in r]
        self.assertIn("epipolar-homing", names)
        self.assertEqual(len(names), len(set(names)))
        self.assertTrue(all(s["builtin_scenarios"] >= 1 for s in r))

    def test_scenarios_match_cli(self):
        r = visnav.scenarios()
        self.assertEqual(r, cli_json("scenarios"))
        systems = {s["name"]: s["builtin_scenarios"] for s in visnav.systems()}
        # Each scenario runs a registered system, and the systems' counts add up to the list.
        self.assertTrue(all(s["system"] in systems for s in r))
        self.assertEqual(sum(systems.values()), len(r))
        self.assertIn("default", [s["name"] for s in r])


class FovPathTest(unittest.TestCase):
    def test_same_as_cli(self):
        cli = cli_json("fov-path", "--half-fov-deg", "30", "--goal", "1,0", "--start", "2.06,0.76")
        r = visnav.fov_path((2.06, 0.76), (1.0, 0.0), half_fov_deg=30)
        self.assertEqual(plain(r), cli)
        self.assertEqual(r["word"], "SL-T1_P")
        s = r["samples"]
        self.assertEqual(s.dtype, np.float64)
        self.assertEqual(s.shape, (len(cli["samples"]), 3))
        np.testing.assert_allclose(s[0, :2], [2.06, 0.76], atol=1e-9)
        np.testing.assert_allclose(s[-1, :2], [1.0, 0.0], atol=1e-8)
        self.assertLessEqual(np.linalg.norm(np.diff(s[:, :2], axis=0), axis=1).max(), 0.01)
        # The landmark (origin) stays within the half view seen from every sample.
        bearing = np.arctan2(-s[:, 1], -s[:, 0]) - s[:, 2]
        bearing = np.abs(np.remainder(bearing + np.pi, 2 * np.pi) - np.pi)
        self.assertLessEqual(np.degrees(bearing.max()), 30 + 1e-6)

    def test_landmark_follows_cli(self):
        cli = cli_json("fov-path", "--half-fov-deg", "30", "--landmark", "3,-2", "--goal", "3,-1",
                       "--start", "1.5,-2")
        r = visnav.fov_path(np.array([1.5, -2.0]), [3, -1], 30, landmark=(3, -2))
        self.assertEqual(plain(r), cli)
        # Control: the same start and goal about the default landmark (0, 0) is another path.
        self.assertNotEqual(visnav.fov_path((1.5, -2), (3, -1), 30)["length_m"], r["length_m"])

    def test_bad_input_same_message_as_cli(self):
        with self.assertRaises(ValueError) as e:
            visnav.fov_path((2, 1), (1, 0), half_fov_deg=90)
        self.assertEqual(str(e.exception),
                         cli_error("fov-path", "--half-fov-deg", "90", "--goal", "1,0",
                                   "--start", "2,1"))
        with self.assertRaises(ValueError) as e:
            visnav.fov_path((0, 0), (1, 0), half_fov_deg=30)
        self.assertEqual(str(e.exception),
                         cli_error("fov-path", "--half-fov-deg", "30", "--goal", "1,0",
                                   "--start", "0,0"))


class PlanTest(unittest.TestCase):
    def test_same_as_cli(self):
        cli = cli_json("plan", TWO_ROOMS, "--start", "1,1", "--goal", "11,1", "--clearance", "0.3")
        r = visnav.plan(TWO_ROOMS, (1, 1), (11, 1), clearance=0.3)
        self.assertEqual(plain(r), cli)
        self.assertEqual(r["status"], "found")
        path, samples = r["path"], r["smoothed"]["samples"]
        self.assertEqual(path.shape, (len(cli["path"]), 2))
        self.assertEqual(samples.shape, (len(cli["smoothed"]["samples"]), 3))
        # Through the door of the wall at x = 6 m (y in [6, 7] m): a 0.3 m clearance cannot
        # pass the gap near the bottom.
        self.assertGreater(path[:, 1].max(), 6.0)
        np.testing.assert_allclose(samples[0, :2], path[0], atol=0.05)
        np.testing.assert_allclose(samples[-1, :2], path[-1], atol=0.05)
        self.assertLess(r["smoothed"]["length_m"], r["length_m"])

    def test_options_and_statuses_follow_cli(self):
        cli = cli_json("plan", TWO_ROOMS, "--start", "1,7", "--goal", "11,7",
                       "--clearance-weight", "0", "--cost-decay", "2", "--unknown", "forbid",
                       "--unknown-cost", "1")
        r = visnav.plan(TWO_ROOMS, (1, 7), (11, 7), clearance_weight=0, cost_decay=2,
                        unknown="forbid", unknown_cost=1)
        self.assertEqual(plain(r), cli)
        self.assertAlmostEqual(r["cost"], r["length_m"], places=9)  # weight 0: cost = length
        careful = visnav.plan(TWO_ROOMS, (1, 7), (11, 7), clearance_weight=5)
        self.assertGreater(careful["cost"], careful["length_m"])  # control: the weight counts
        # Not found is a status, as the CLI's exit code 1, with no path.
        blocked = visnav.plan(TWO_ROOMS, (0.05, 0.05), (5, 5))
        self.assertEqual(blocked, cli_json("plan", TWO_ROOMS, "--start", "0.05,0.05",
                                           "--goal", "5,5"))
        self.assertEqual(blocked["status"], "start-blocked")
        self.assertNotIn("path", blocked)
        self.assertEqual(visnav.plan(TWO_ROOMS, (1, 1), (11, 1), clearance=0.7)["status"],
                         "no-path")

    def test_bad_input_same_message_as_cli(self):
        for kwargs, flags in (({"unknown": "maybe"}, ("--unknown", "maybe")),
                              ({"clearance": -1}, ("--clearance", "-1"))):
            with self.assertRaises(ValueError) as e:
                visnav.plan(TWO_ROOMS, (1, 1), (2, 2), **kwargs)
            self.assertEqual(str(e.exception),
                             cli_error("plan", TWO_ROOMS, "--start", "1,1", "--goal", "2,2",
                                       *flags))
        missing = os.path.join(DATA, "maps", "no-such-map.yaml")
        with self.assertRaises(ValueError) as e:
            visnav.plan(missing, (1, 1), (2, 2))
        self.assertEqual(str(e.exception),
                         cli_error("plan", missing, "--start", "1,1", "--goal", "2,2"))


class ErrorTest(unittest.TestCase):
    def test_missing_file_names_it(self):
        missing = os.path.join(DATA, "no_such_image.png")
        for call in (lambda: visnav.two_view(missing, SCENE),
                     lambda: visnav.disparity(ALOE_L, missing),
                     lambda: visnav.calibrate([missing] + CHESSBOARDS[:3]),
                     lambda: visnav.imread(missing)):
            with self.assertRaises(ValueError) as e:
                call()
            self.assertIn(missing, str(e.exception))
            self.assertNotIn("\n", str(e.exception))

    def test_same_message_as_cli(self):
        missing = os.path.join(DATA, "no_such_image.png")
        with self.assertRaises(ValueError) as e:
            visnav.two_view(missing, SCENE)
        self.assertEqual(str(e.exception), cli_error("epipolar", missing, SCENE))
        with self.assertRaises(ValueError) as e:
            visnav.run("no-such-scenario")
        self.assertEqual(str(e.exception), cli_error("run", "no-such-scenario"))

    def test_bad_arrays_and_options(self):
        img = visnav.imread(BOX)
        with self.assertRaisesRegex(ValueError, "uint8"):
            visnav.two_view(img.astype(np.float32), img)
        with self.assertRaisesRegex(ValueError, "channels"):
            visnav.two_view(np.zeros((10, 10, 4), np.uint8), img)
        with self.assertRaisesRegex(ValueError, "too few features"):
            visnav.two_view(np.full((100, 100), 128, np.uint8), img)
        with self.assertRaisesRegex(ValueError, "feature"):
            visnav.two_view(img, img, features="surf")
        with self.assertRaisesRegex(ValueError, "square"):
            visnav.calibrate(CHESSBOARDS[:3], square=0)
        with self.assertRaises(ValueError):
            visnav.run("epipolar-homing-points", {"run.no_such_key": 1}, write_outputs=False)


if __name__ == "__main__":
    unittest.main()
