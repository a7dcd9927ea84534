"""visnav: vision-based navigation of differential-drive robots (type stub of the pybind11 module).

The docstrings are the module's own (help(visnav)); docs/python.md has runnable examples.
"""
from typing import Any, Callable, Mapping, Optional, Protocol, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

Pose = Tuple[float, float, float]
"""(x m, y m, theta rad) in the world frame."""
Image = Union[str, npt.NDArray[np.uint8]]
"""A path, or a uint8 HxW (grey) / HxWx3 (BGR) array."""
Overrides = Mapping[str, Any]
"""{'robot.start.x': -1, 'faults.profile': 'standard', ...}: as the CLI's --set."""


class Camera(TypedDict):
    K: npt.NDArray[np.float64]
    distortion: npt.NDArray[np.float64]
    width: int
    height: int


class Estimate(TypedDict):
    pose: Pose
    valid: bool
    covariance: npt.NDArray[np.float64]


class Observation(TypedDict):
    """What the robot knows at one step."""
    t: float
    step: int
    frame: bool
    image: Optional[npt.NDArray[np.uint8]]
    right: Optional[npt.NDArray[np.uint8]]
    valid: bool
    status: str
    points: npt.NDArray[np.float64]
    depths: npt.NDArray[np.float64]
    diagnostics: dict[str, float]
    odometry: Pose
    estimate: Estimate
    camera: Camera
    desired_points: npt.NDArray[np.float64]


class Truth(TypedDict):
    pose: Pose
    image_points: npt.NDArray[np.float64]


class Info(TypedDict, total=False):
    """What only the simulator knows (truth), and what the loop did."""
    truth: Truth
    commanded: Tuple[float, float]
    watchdog: bool
    status: str
    reason: str
    result: "RunResult"


class Command(TypedDict, total=False):
    v: float
    omega: float
    status: str
    phase: str
    diagnostics: dict[str, float]


class RunResult(TypedDict):
    metrics: dict[str, Any]
    success: bool
    run_folder: Optional[str]
    report: Optional[str]


ControllerOutput = Union[Tuple[float, float], Tuple[float, float, str], Command]


class Controller(Protocol):
    def __call__(self, obs: Observation) -> ControllerOutput: ...


class Simulation:
    """A scenario's simulated run, stepped from Python (see help(visnav.Simulation))."""

    def __init__(self, scenario: str = "", overrides: Overrides = ..., out: Optional[str] = None,
                 write_outputs: bool = False, runs_base: str = "runs") -> None: ...
    def reset(self, start: Optional[Pose] = None, seed: Optional[int] = None) -> Observation: ...
    def step(self, v: float, omega: float, status: str = "running", phase: str = "python",
             diagnostics: Optional[Mapping[str, float]] = None
             ) -> Tuple[Observation, bool, Info]: ...
    def system_command(self) -> Command: ...
    def finish(self) -> RunResult: ...
    @property
    def obs(self) -> Observation: ...
    @property
    def info(self) -> Info: ...
    @property
    def done(self) -> bool: ...
    @property
    def dt(self) -> float: ...
    @property
    def max_time(self) -> float: ...
    @property
    def system(self) -> str: ...
    @property
    def desired_points(self) -> npt.NDArray[np.float64]: ...
    @property
    def goal_image(self) -> Optional[npt.NDArray[np.uint8]]: ...
    @property
    def goal_pose(self) -> Pose: ...


def run(scenario: str = "", overrides: Overrides = ..., out: Optional[str] = None,
        write_outputs: bool = True, runs_base: str = "runs",
        controller: Optional[Controller] = None) -> RunResult: ...
def sweep(scenario: str = "", starts: int = 0, overrides: Overrides = ..., faults: str = "",
          seed: int = 1, controller: Optional[Controller] = None, jobs: int = 0,
          out: Optional[str] = None, domain: Optional[str] = None) -> dict[str, Any]: ...
def dataset(scenario: str, n: int, overrides: Overrides = ..., seed: int = 1,
            teacher: Optional[Controller] = None, images: bool = True,
            domain: Optional[str] = None) -> dict[str, Any]: ...
def servo_features(points: npt.ArrayLike) -> npt.NDArray[np.float64]: ...
def imread(path: str, grey: bool = False) -> npt.NDArray[np.uint8]: ...
def two_view(img1: Image, img2: Image, features: str = "sift", estimator: str = "mapsac",
             max_features: int = 2000) -> dict[str, Any]: ...
def calibrate(images: Sequence[Image], board: Union[Tuple[int, int], str] = (9, 6),
              square: float = 0.025, fix_aspect_ratio: bool = False,
              names: Optional[Sequence[str]] = None) -> dict[str, Any]: ...
def disparity(left: Image, right: Image, max_disparity: int = 64, wls: bool = False,
              block_size: int = 5, plain: bool = False) -> dict[str, Any]: ...
def systems() -> list[dict[str, Any]]: ...
def scenarios() -> list[dict[str, Any]]: ...
def fov_path(start: Sequence[float], goal: Sequence[float], half_fov_deg: float,
             landmark: Sequence[float] = (0.0, 0.0)) -> dict[str, Any]: ...
def plan(map_yaml: str, start: Sequence[float], goal: Sequence[float], clearance: float = 0.3,
         clearance_weight: float = 1.0, cost_decay: float = 3.0, unknown: str = "allow",
         unknown_cost: float = 0.0) -> dict[str, Any]: ...
