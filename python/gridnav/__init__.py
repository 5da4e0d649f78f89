"""gridnav: plan and drive a differential-drive robot on occupancy grids.

Grids are numpy arrays of shape (rows, cols), indexed ``[j, i]`` with row j counted from the
bottom, as gridnav's cells ``(i, j)``; points are ``(x, y)`` in metres.

>>> import numpy as np, gridnav
>>> grid = gridnav.Grid.from_numpy(np.zeros((4, 6), dtype=bool))
>>> result = gridnav.plan(grid, (0, 0), (5, 3), cost="octile")
>>> result.found, round(result.cost, 6), result.cells[-1].tolist()
(True, 6.242641, [5, 3])
"""

from ._errors import (
    EndpointError,
    FigureError,
    GridError,
    GridnavError,
    InputError,
    ParseError,
    PlanError,
    ReadError,
    WriteError,
)
from ._gridnav import (
    Case,
    DriveResult,
    Grid,
    OnlineResult,
    Planner,
    PlanResult,
    World,
    builtin_world,
    drive,
    eval,
    load_landmarks,
    load_map,
    load_scenario,
    localize,
    plan,
    plan_online,
)

__all__ = [
    "Case",
    "DriveResult",
    "EndpointError",
    "FigureError",
    "Grid",
    "GridError",
    "GridnavError",
    "InputError",
    "OnlineResult",
    "ParseError",
    "PlanError",
    "PlanResult",
    "Planner",
    "ReadError",
    "World",
    "WriteError",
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
