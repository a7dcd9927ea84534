"""Tests of visnav.Simulation and the functions on it: stepped runs are `visnav run`, Python
controllers are run, judged on the truth and swept like ours, data sets sample the domain.

Run by ctest (tests/CMakeLists.txt) with PYTHONPATH=<build>/python and VISNAV_SOURCE_DIR.
"""
import json
import os
import tempfile
import unittest

import numpy as np

import visnav

SHORT = {"run.video": False, "run.max_time": 4}


def without_timing(value):
    """metrics.json without its wall-clock parts (`timing`, keys naming milliseconds or wall
    time: they differ between two runs of the same code), as scripts/scenario-ends keeps it."""
    def wall_clock(key):
        parts = key.split("_")
        return key == "timing" or "ms" in parts or "seconds" in parts or "wall" in parts
    if isinstance(value, dict):
        return {k: without_timing(v) for k, v in value.items() if not wall_clock(k)}
    if isinstance(value, list):
        return [without_timing(v) for v in value]
    return value


def follow_the_system(sim):
    """Steps the simulation with the system's own commands until it ends; its result."""
    while not sim.done:
        sim.step(**sim.system_command())
    return sim.finish()


class SteppedRunTest(unittest.TestCase):
    """Driving a Simulation with the system's commands is `visnav run`, to the last digit."""

    def check_same_run(self, scenario, overrides):
        ran = visnav.run(scenario, overrides, write_outputs=False)
        sim = visnav.Simulation(scenario, overrides)
        sim.reset()
        stepped = follow_the_system(sim)
        self.assertEqual(without_timing(stepped["metrics"]), without_timing(ran["metrics"]))
        return stepped

    def test_colour_target_whole_run(self):
        r = self.check_same_run("ibvs-colour-ahead", {"run.video": False})
        self.assertTrue(r["success"])  # converged at the goal: a whole run, not a prefix

    def test_each_kind_of_system(self):
        # features of known height + EKF, epipolar on SIFT matches, the learned network, stereo
        for scenario in ("pbvs-fov", "epipolar-homing-points", "learned-servo", "stereo-mapping"):
            with self.subTest(scenario=scenario):
                self.check_same_run(scenario, SHORT)

    def test_with_the_standard_faults(self):
        self.check_same_run("ibvs-colour-ahead", dict(SHORT, **{"faults.profile": "standard"}))

    def test_start_and_seed_are_the_overrides(self):
        sim = visnav.Simulation("ibvs-colour-ahead", SHORT)
        sim.reset(start=(0.4, -0.3, np.radians(-10.0)), seed=7)
        self.assertAlmostEqual(sim.info["truth"]["pose"][2], np.radians(-10.0))
        stepped = follow_the_system(sim)
        ran = visnav.run("ibvs-colour-ahead",
                         dict(SHORT, **{"robot.start.x": 0.4, "robot.start.y": -0.3,
                                        "robot.start.theta_deg": -10.0, "run.seed": 7}),
                         write_outputs=False)
        self.assertEqual(without_timing(stepped["metrics"]), without_timing(ran["metrics"]))

    def test_observation_and_truth(self):
        sim = visnav.Simulation("ibvs-colour-ahead", SHORT)
        obs = sim.reset()
        image = obs["image"]
        self.assertEqual(image.shape, (240, 320, 3))
        self.assertEqual(image.dtype, np.uint8)
        self.assertFalse(image.flags.writeable)
        self.assertTrue(obs["valid"])
        self.assertEqual(obs["points"].shape, (4, 2))
        self.assertEqual(obs["desired_points"].shape, (4, 2))
        self.assertEqual(obs["camera"]["K"].shape, (3, 3))
        self.assertNotIn("truth", obs)
        truth = sim.info["truth"]
        self.assertEqual(truth["pose"], (0.0, 0.0, 0.0))
        # The perception's corners (undistorted, noisy) lie on the true projections.
        err = np.abs(obs["points"] - truth["image_points"]).max()
        self.assertLess(err, 1.5)
        before = image.copy()
        for k in range(3):
            obs2, done, info = sim.step(0.2, 0.0)
            self.assertFalse(done)
            self.assertAlmostEqual(obs2["t"], (k + 1) * sim.dt)
        self.assertTrue(np.array_equal(image, before))  # the old view is not rendered over
        self.assertGreater(info["truth"]["pose"][0], 0.0)
        self.assertGreater(info["commanded"][0], 0.0)

    def test_safety_filter_saturates(self):
        sim = visnav.Simulation("ibvs-colour-ahead", SHORT)
        sim.reset()
        for _ in range(40):
            _, _, info = sim.step(10.0, 0.0)
        self.assertLessEqual(info["commanded"][0], 0.4 + 1e-9)  # safety.max_v
        self.assertGreater(info["commanded"][0], 0.3)

    def test_watchdog_stops_on_stale_frames(self):
        # Every frame after the first is dropped: the watchdog stops the robot after 0.3 s.
        sim = visnav.Simulation("ibvs-colour-ahead", dict(SHORT, **{
            "faults.drop_probability": 0.99, "faults.drop_burst_frames": 1000}))
        sim.reset()
        tripped = []
        for _ in range(20):
            _, _, info = sim.step(0.2, 0.0)
            tripped.append(info["watchdog"])
        self.assertTrue(tripped[-1])
        self.assertEqual(info["commanded"], (0.0, 0.0))

    def test_bad_use_is_a_clear_error(self):
        sim = visnav.Simulation("ibvs-colour-ahead", SHORT)
        with self.assertRaisesRegex(ValueError, "call reset"):
            sim.step(0.0, 0.0)
        sim.reset()
        with self.assertRaisesRegex(ValueError, "finite"):
            sim.step(float("nan"), 0.0)
        with self.assertRaisesRegex(ValueError, "not one of running"):
            sim.step(0.0, 0.0, status="arrived")
        sim.finish()
        with self.assertRaisesRegex(ValueError, "has ended"):
            sim.step(0.0, 0.0)
        with self.assertRaisesRegex(ValueError, "unknown key 'robot.strat'"):
            visnav.Simulation("ibvs-colour-ahead", {"robot.strat.x": 1})


def p_controller(obs):
    """Centre the square and drive until it has its size at the goal (no lateral correction)."""
    if not obs["valid"]:
        return 0.0, 0.0
    p, d = obs["points"], obs["desired_points"]
    size = np.linalg.norm(p - np.roll(p, 1, axis=0), axis=1).mean()
    goal = np.linalg.norm(d - np.roll(d, 1, axis=0), axis=1).mean()
    e = 1.0 - size / goal
    du = p[:, 0].mean() - d[:, 0].mean()
    if abs(e) < 0.004 and abs(du) < 0.5:
        return 0.0, 0.0, "converged"
    return 0.8 * e, -0.01 * du


class PythonControllerTest(unittest.TestCase):
    def test_run_writes_a_folder_judged_on_the_truth(self):
        with tempfile.TemporaryDirectory() as tmp:
            r = visnav.run("ibvs-colour-ahead", {"run.video": False}, out=tmp,
                           controller=p_controller)
            for name in ("metrics.json", "report.html", "trajectory.csv"):
                self.assertTrue(os.path.exists(os.path.join(tmp, name)), name)
            with open(os.path.join(tmp, "metrics.json")) as f:
                self.assertEqual(json.load(f)["success"], r["success"])
        m = r["metrics"]
        self.assertEqual(m["status"], "converged")
        self.assertTrue(r["success"], m["checks"])
        self.assertLess(m["final"]["position_error_m"], 0.05)

    def test_a_false_claim_of_convergence_fails_on_the_truth(self):
        r = visnav.run("ibvs-colour-ahead", {"run.video": False}, write_outputs=False,
                       controller=lambda obs: (0.0, 0.0, "converged"))
        self.assertEqual(r["metrics"]["status"], "converged")
        self.assertFalse(r["success"])
        failed = [c["name"] for c in r["metrics"]["checks"] if not c["passed"]]
        self.assertIn("position_error_m", failed)

    def test_controller_errors_are_raised(self):
        with self.assertRaisesRegex(ValueError, "return \\(v, omega\\)"):
            visnav.run("ibvs-colour-ahead", SHORT, write_outputs=False, controller=lambda o: 1.0)
        with self.assertRaisesRegex(ValueError, "unknown key 'w'"):
            visnav.run("ibvs-colour-ahead", SHORT, write_outputs=False,
                       controller=lambda o: {"v": 0, "w": 0})

        def broken(obs):
            raise RuntimeError("bug in my controller")
        with self.assertRaisesRegex(RuntimeError, "bug in my controller"):
            visnav.run("ibvs-colour-ahead", SHORT, write_outputs=False, controller=broken)
        with self.assertRaisesRegex(RuntimeError, "bug in my controller"):
            visnav.sweep("ibvs-colour-ahead", starts=2, overrides=SHORT, controller=broken)

    def test_sweep_of_a_python_controller_beside_ours(self):
        class Counting:
            def __init__(self):
                self.resets = 0

            def reset(self):
                self.resets += 1

            def __call__(self, obs):
                return p_controller(obs)
        c = Counting()
        o = {"run.video": False, "run.max_time": 20}
        ours = visnav.sweep("ibvs-colour-ahead", starts=3, overrides=o)
        theirs = visnav.sweep("ibvs-colour-ahead", starts=3, overrides=o, controller=c)
        self.assertEqual(c.resets, 3)
        self.assertEqual(theirs["summary"]["runs"], 3)
        self.assertEqual([r["start"] for r in theirs["runs"]], [r["start"] for r in ours["runs"]])
        for r in theirs["runs"]:
            self.assertIn("checks", r)


class DatasetTest(unittest.TestCase):
    def test_samples_of_the_domain(self):
        d = visnav.dataset("learned-servo", 4, seed=3)
        self.assertEqual(d["images"].shape[0], 4)
        self.assertEqual(d["poses"].shape, (4, 3))
        self.assertEqual(d["commands"].shape, (4, 2))
        starts = [r["start"] for r in visnav.sweep("learned-servo", starts=4, seed=3,
                                                   overrides={"run.max_time": 0.05})["runs"]]
        for pose, start in zip(d["poses"], starts):  # the sweep's starts
            self.assertAlmostEqual(pose[0], start["x"])
            self.assertAlmostEqual(pose[1], start["y"])
        for k in range(4):
            if d["valid"][k]:
                self.assertEqual(d["points"][k].shape, (8, 2))
                self.assertLess(np.abs(d["points"][k] - d["true_points"][k]).max(), 2.0)
                visnav.servo_features(d["points"][k])
        # The label is the goal in the robot frame: rotate the world difference by -theta.
        goal = visnav.Simulation("learned-servo")
        goal.reset()
        gx, gy, gth = goal.goal_pose
        x, y, th = d["poses"][0]
        c, s = np.cos(th), np.sin(th)
        expected = [c * (gx - x) + s * (gy - y), -s * (gx - x) + c * (gy - y)]
        np.testing.assert_allclose(d["goal_in_robot"][0][:2], expected, atol=1e-9)

    def test_teacher_and_no_images(self):
        d = visnav.dataset("ibvs-colour-ahead", 2, teacher=lambda obs: (0.1, -0.2),
                           images=False)
        self.assertNotIn("images", d)
        np.testing.assert_allclose(d["commands"], [[0.1, -0.2], [0.1, -0.2]])


class OnnxLoopTest(unittest.TestCase):
    """PyTorch -> ONNX -> the learned servo's loop, on a tiny network and data set."""

    def test_a_torch_network_drives_the_learned_servo(self):
        import torch  # python3-torch (scripts/install-deps)
        torch.manual_seed(0)
        d = visnav.dataset("learned-servo", 40, seed=2, images=False,
                           domain="1.0:1.7,-0.2:0.2,-10:10")
        X = np.stack([visnav.servo_features(p) for p, ok in zip(d["points"], d["valid"]) if ok])
        Y = d["goal_in_robot"][d["valid"]]
        self.assertGreater(len(X), 20)
        mean, std = torch.tensor(X.mean(0), dtype=torch.float32), torch.tensor(X.std(0) + 1e-6,
                                                                              dtype=torch.float32)
        net = torch.nn.Sequential(torch.nn.Linear(24, 8), torch.nn.Tanh(), torch.nn.Linear(8, 3))

        class Scaled(torch.nn.Module):
            def __init__(self):
                super().__init__()
                self.net = net

            def forward(self, x):
                return self.net((x - mean) / std)
        model = Scaled()
        x, y = torch.tensor(X, dtype=torch.float32), torch.tensor(Y, dtype=torch.float32)
        opt = torch.optim.Adam(net.parameters(), lr=1e-2)
        for _ in range(300):
            opt.zero_grad()
            loss = ((model(x) - y) ** 2).mean()
            loss.backward()
            opt.step()
        self.assertLess(loss.item(), 0.01)  # it learned something
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "tiny.onnx")
            torch.onnx.export(model, torch.zeros(1, 24), path, opset_version=13)
            o = {"run.video": False, "run.max_time": 6, "robot.start.x": 1.3,
                 "robot.start.y": 0.05, "robot.start.theta_deg": 0}
            ours = visnav.run("learned-servo", dict(o, **{"controller.model": path}), out=tmp)
            builtin = visnav.run("learned-servo", o, write_outputs=False)
            self.assertTrue(os.path.exists(os.path.join(tmp, "report.html")))
            # The network drove: the run differs from the built-in network's.
            self.assertNotEqual(ours["metrics"]["final"]["pose"], builtin["metrics"]["final"]["pose"])
            self.assertIn("checks", ours["metrics"])
            with open(path, "wb") as f:
                f.write(b"not a model")
            with self.assertRaisesRegex(ValueError, "tiny.onnx: not a readable ONNX model"):
                visnav.run("learned-servo", dict(o, **{"controller.model": path}),
                           write_outputs=False)


if __name__ == "__main__":
    unittest.main()
