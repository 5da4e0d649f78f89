"""Type stubs of gridnav's compiled core (gridnav._gridnav)."""

from os import PathLike
from typing import Any, Literal, Optional, Union, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "Case",
    "DriveResult",
    "Grid",
    "OnlineResult",
    "PlanResult",
    "Planner",
    "World",
    "builtin_world",
    "drive",
    "eval",
    "load_landmarks",
    "load_map",
    "load_scenario",
    "localize",
    "plan",
    "plan_online",
]

_Path = Union[str, PathLike[str]]
_Cell = tuple[int, int]
_Point = tuple[float, float]
_Cost = Literal["unit", "octile", "costmap"]
_Heuristic = Literal["auto", "study", "chebyshev", "octile", "euclidean", "zero"]
_Obstacles = Literal["costly", "blocked"]

@final
class Grid:
    """An occupancy grid: one cost per cell on Nav2's scale (0 free, 1-252 graded, 253
    inscribed, 254 lethal, 255 unknown); arrays have shape (rows, cols), indexed [j, i]."""

    @staticmethod
    def from_numpy(
        array: npt.NDArray[Any], resolution: float = 1.0, origin: _Point = (0.0, 0.0)
    ) -> Grid: ...
    def to_numpy(self) -> npt.NDArray[np.uint8]: ...
    def obstacles(self) -> npt.NDArray[np.bool_]: ...
    @property
    def shape(self) -> tuple[int, int]: ...
    @property
    def resolution(self) -> float: ...
    @property
    def origin(self) -> _Point: ...
    def cell_of(self, point: _Point) -> _Cell: ...
    def centre(self, cell: _Cell) -> _Point: ...
    def state(self, cell: _Cell) -> Literal["free", "unknown", "inflated", "occupied", "unmapped"]: ...
    def to_svg(self) -> str: ...
    def to_png(self) -> bytes: ...
    def _repr_svg_(self) -> str: ...

@final
class Case:
    """A named start and goal in metres, with the grid the study plans it on."""

    @property
    def name(self) -> str: ...
    @property
    def start(self) -> _Point: ...
    @property
    def goal(self) -> _Point: ...
    @property
    def cell(self) -> float: ...
    @property
    def inflate(self) -> float: ...

@final
class World:
    """Bounds, point landmarks and named cases."""

    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def bounds(self) -> tuple[float, float, float, float]: ...
    @property
    def landmarks(self) -> npt.NDArray[np.float64]: ...
    @property
    def cases(self) -> list[str]: ...
    def case(self, name: str) -> Case: ...
    def grid(
        self, cell: float = 1.0, inflate: float = 0.0, shape: Literal["square", "disc"] = "square"
    ) -> Grid: ...

@final
class PlanResult:
    """A plan, or the news that there is none (found False, reason says why)."""

    @property
    def found(self) -> bool: ...
    @property
    def cost(self) -> float: ...
    @property
    def expanded(self) -> int: ...
    @property
    def reason(self) -> Optional[str]: ...
    @property
    def search_s(self) -> float: ...
    @property
    def cells(self) -> npt.NDArray[np.int64]: ...
    @property
    def waypoints(self) -> npt.NDArray[np.float64]: ...
    @property
    def length_m(self) -> float: ...
    def __len__(self) -> int: ...
    def to_svg(self) -> str: ...
    def to_png(self) -> bytes: ...
    def _repr_svg_(self) -> str: ...

@final
class Planner:
    """A planner whose search state is kept between queries."""

    def __new__(
        cls,
        *,
        cost: _Cost = "unit",
        corner_cutting: bool = True,
        heuristic: _Heuristic = "auto",
        obstacles: _Obstacles = "costly",
        penalty: float = 2.0,
        algorithm: Literal["astar", "jps"] = "astar",
    ) -> Planner: ...
    def plan(self, grid: Grid, start: _Cell, goal: _Cell) -> PlanResult: ...

@final
class OnlineResult:
    """An online run: sense, plan on what is known, move one cell."""

    @property
    def found(self) -> bool: ...
    @property
    def reason(self) -> Optional[str]: ...
    @property
    def cells(self) -> npt.NDArray[np.int64]: ...
    @property
    def replans(self) -> int: ...
    @property
    def expanded(self) -> int: ...
    @property
    def steps(self) -> list[dict[str, Any]]: ...
    @property
    def known(self) -> Grid: ...
    def known_at(self, step: int) -> Grid: ...
    def to_html(self) -> str: ...
    def to_svg(self) -> str: ...
    def to_png(self) -> bytes: ...
    def _repr_svg_(self) -> str: ...

@final
class DriveResult:
    """A drive: the trajectory (t, x, y, theta, v, omega per step) and its metrics."""

    @property
    def reached(self) -> bool: ...
    @property
    def trajectory(self) -> npt.NDArray[np.float64]: ...
    @property
    def metrics(self) -> dict[str, Any]: ...
    @property
    def estimates(self) -> npt.NDArray[np.float64]: ...
    def to_html(self) -> str: ...
    def to_svg(self) -> str: ...
    def to_png(self) -> bytes: ...
    def _repr_svg_(self) -> str: ...

def builtin_world() -> World: ...
def load_scenario(path: _Path) -> World: ...
def load_landmarks(path: _Path) -> World: ...
def load_map(
    path: _Path, unknown: Literal["blocked", "free"] = "blocked", robot_radius: Optional[float] = None
) -> Grid: ...
def plan(
    grid: Grid,
    start: _Cell,
    goal: _Cell,
    *,
    cost: _Cost = "unit",
    corner_cutting: bool = True,
    heuristic: _Heuristic = "auto",
    obstacles: _Obstacles = "costly",
    penalty: float = 2.0,
    algorithm: Literal["astar", "jps"] = "astar",
) -> PlanResult: ...
def plan_online(
    grid: Grid,
    start: _Cell,
    goal: _Cell,
    *,
    planner: Literal["dstar-lite", "replan"] = "dstar-lite",
    sense_radius: int = 1,
    cost: _Cost = "unit",
    corner_cutting: bool = True,
    heuristic: _Heuristic = "auto",
    obstacles: _Obstacles = "costly",
    penalty: float = 2.0,
    record: bool = False,
) -> OnlineResult: ...
def drive(
    world: World,
    case: str,
    *,
    mode: Literal["follow", "plan-while-driving"] = "plan-while-driving",
    controller: Literal["study", "pursuit"] = "study",
    planner: Literal["dstar-lite", "replan"] = "dstar-lite",
    noise: float = 0.0,
    seed: int = 0,
    cell: Optional[float] = None,
    inflate: Optional[float] = None,
    max_time: Optional[float] = None,
    record: bool = False,
    localize: Literal["truth", "odometry", "ekf", "pf"] = "truth",
    sensor_noise: float = 1.0,
    particles: int = 1000,
) -> DriveResult: ...
def localize(
    odometry: _Path,
    measurements: _Path,
    barcodes: _Path,
    *,
    landmarks: Optional[_Path] = None,
    estimator: Literal["odometry", "ekf", "pf"] = "ekf",
    start: Optional[tuple[float, float, float]] = None,
    particles: int = 1000,
    seed: int = 1,
    sd_v: Optional[float] = None,
    sd_w: Optional[float] = None,
    sd_range: Optional[float] = None,
    sd_bearing: Optional[float] = None,
    gate: Optional[float] = None,
) -> dict[str, Any]: ...
def eval(experiment: str, world: Optional[World] = None) -> list[dict[str, Any]]: ...
