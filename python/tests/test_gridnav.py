"""gridnav from Python: plans against a plain Dijkstra written here, the study's costs, numpy
round trips, errors as Python exceptions, online runs, drives, evaluations, figures, and the
GIL released while Rust works."""

from __future__ import annotations

import heapq
import os
import math
import pathlib
import random
import threading
import time

import numpy as np
import numpy.typing as npt
import pytest

import gridnav

SHARED = pathlib.Path(__file__).resolve().parents[3] / "shared"


def dijkstra(blocked: npt.NDArray[np.bool_], start: tuple[int, int], goal: tuple[int, int],
             diagonal: float, corner_cutting: bool) -> float:
    """The cheapest path's cost on `blocked` (indexed [j, i]), 1 per straight move and
    `diagonal` per diagonal one; a diagonal past a blocked side cell only with corner cutting."""
    rows, cols = blocked.shape
    best = {start: 0.0}
    queue = [(0.0, start)]
    while queue:
        d, (i, j) = heapq.heappop(queue)
        if (i, j) == goal:
            return d
        if d > best.get((i, j), math.inf):
            continue
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                if di == 0 and dj == 0:
                    continue
                a, b = i + di, j + dj
                if not (0 <= a < cols and 0 <= b < rows) or blocked[b, a]:
                    continue
                step = 1.0
                if di and dj:
                    if not corner_cutting and (blocked[j, a] or blocked[b, i]):
                        continue
                    step = diagonal
                if d + step < best.get((a, b), math.inf):
                    best[(a, b)] = d + step
                    heapq.heappush(queue, (d + step, (a, b)))
    return math.inf


def random_grid(rng: random.Random, rows: int, cols: int, density: float) -> npt.NDArray[np.bool_]:
    return np.array([[rng.random() < density for _ in range(cols)] for _ in range(rows)], dtype=bool)


def free_cell(rng: random.Random, blocked: npt.NDArray[np.bool_]) -> tuple[int, int]:
    rows, cols = blocked.shape
    while True:
        i, j = rng.randrange(cols), rng.randrange(rows)
        if not blocked[j, i]:
            return i, j


@pytest.mark.parametrize("corner_cutting", [True, False])
def test_octile_plans_cost_what_dijkstra_finds(corner_cutting: bool) -> None:
    rng = random.Random(7)
    found = 0
    for _ in range(60):
        blocked = random_grid(rng, rng.randrange(3, 20), rng.randrange(3, 20), 0.3)
        grid = gridnav.Grid.from_numpy(blocked)
        start, goal = free_cell(rng, blocked), free_cell(rng, blocked)
        expected = dijkstra(blocked, start, goal, math.sqrt(2), corner_cutting)
        result = gridnav.plan(grid, start, goal, cost="octile", corner_cutting=corner_cutting)
        assert result.found == math.isfinite(expected), (start, goal)
        if result.found:
            found += 1
            assert result.cost == pytest.approx(expected, abs=1e-6)
            cells = result.cells
            assert tuple(cells[0]) == start and tuple(cells[-1]) == goal
            assert not blocked[cells[:, 1], cells[:, 0]].any(), "a path through an obstacle"
            steps = np.abs(np.diff(cells, axis=0))
            assert steps.max() == 1, "moves are to neighbours"
        else:
            assert result.reason and len(result) == 0
    assert found > 20, "the test needs grids with paths"


def test_jps_agrees_with_astar_and_dijkstra_without_corner_cutting() -> None:
    rng = random.Random(11)
    jps = gridnav.Planner(cost="octile", corner_cutting=False, algorithm="jps")
    astar = gridnav.Planner(cost="octile", corner_cutting=False)
    for _ in range(40):
        blocked = random_grid(rng, 24, 24, 0.25)
        grid = gridnav.Grid.from_numpy(blocked)
        start, goal = free_cell(rng, blocked), free_cell(rng, blocked)
        a, j = astar.plan(grid, start, goal), jps.plan(grid, start, goal)
        expected = dijkstra(blocked, start, goal, math.sqrt(2), False)
        assert a.found == j.found == math.isfinite(expected)
        if a.found:
            assert a.cost == pytest.approx(expected, abs=1e-6)
            assert j.cost == pytest.approx(expected, abs=1e-6)


def test_the_study_costs_one_per_move_and_a_thousand_into_an_obstacle() -> None:
    # A wall with no gap: the study's unit model goes through it, paying for the obstacle cell.
    blocked = np.zeros((5, 5), dtype=bool)
    blocked[:, 2] = True
    grid = gridnav.Grid.from_numpy(blocked)
    through = gridnav.plan(grid, (0, 2), (4, 2))
    assert through.found and through.cost == pytest.approx(1000 + 3)
    walled = gridnav.plan(grid, (0, 2), (4, 2), obstacles="blocked")
    assert not walled.found and walled.reason
    # Without a wall every move, diagonal or not, costs one.
    open_grid = gridnav.Grid.from_numpy(np.zeros((5, 5), dtype=bool))
    assert gridnav.plan(open_grid, (0, 0), (4, 3)).cost == pytest.approx(4)
    # On the study's fine grid too the unit model counts moves.
    world = gridnav.builtin_world()
    fine = world.grid(cell=0.1, inflate=0.3)
    case = world.case("B1")
    result = gridnav.plan(fine, fine.cell_of(case.start), fine.cell_of(case.goal), obstacles="blocked")
    assert result.found
    assert result.cost == pytest.approx(len(result) - 1)
    octile = gridnav.plan(fine, fine.cell_of(case.start), fine.cell_of(case.goal), cost="octile")
    assert octile.length_m == pytest.approx(octile.cost), "octile costs are metres"


def test_a_planner_keeps_its_state_and_gives_what_a_fresh_one_gives() -> None:
    rng = random.Random(3)
    kept = gridnav.Planner(cost="octile")
    for _ in range(30):
        blocked = random_grid(rng, rng.randrange(5, 30), rng.randrange(5, 30), 0.2)
        grid = gridnav.Grid.from_numpy(blocked)
        start, goal = free_cell(rng, blocked), free_cell(rng, blocked)
        a, b = kept.plan(grid, start, goal), gridnav.plan(grid, start, goal, cost="octile")
        assert (a.found, a.cost, a.cells.tolist()) == (b.found, b.cost, b.cells.tolist())


def test_numpy_round_trips_keep_rows_from_the_bottom() -> None:
    blocked = np.zeros((3, 4), dtype=bool)
    blocked[0, 3] = True  # row 0 (the bottom), column 3
    grid = gridnav.Grid.from_numpy(blocked, resolution=0.5, origin=(1.0, -2.0))
    assert grid.shape == (3, 4) and grid.resolution == 0.5 and grid.origin == (1.0, -2.0)
    assert grid.state((3, 0)) == "occupied" and grid.state((0, 2)) == "free"
    assert grid.cell_of((2.9, -1.9)) == (3, 0)
    assert grid.centre((3, 0)) == (2.75, -1.75)
    costs = grid.to_numpy()
    assert costs.dtype == np.uint8 and costs.shape == (3, 4)
    assert (costs == np.where(blocked, 254, 0)).all()
    assert (grid.obstacles() == blocked).all()
    # uint8 costs come back as given; a transposed (not C-contiguous) array reads the same.
    graded = np.arange(12, dtype=np.uint8).reshape(3, 4) * 20
    assert (gridnav.Grid.from_numpy(graded).to_numpy() == graded).all()
    transposed = np.ascontiguousarray(graded.T).T
    assert not transposed.flags["C_CONTIGUOUS"]
    assert (gridnav.Grid.from_numpy(transposed).to_numpy() == graded).all()
    # The study's grid: its landmark cells are the occupied ones.
    world = gridnav.builtin_world()
    coarse = world.grid(cell=1.0)
    occupied = coarse.to_numpy() == 254
    assert occupied.sum() == len({coarse.cell_of((float(x), float(y))) for x, y in world.landmarks})


def test_errors_are_python_exceptions_with_gridnavs_messages(tmp_path: pathlib.Path) -> None:
    grid = gridnav.Grid.from_numpy(np.zeros((2, 2), dtype=bool))
    with pytest.raises(gridnav.InputError, match=r"outside the grid of 2 x 2"):
        gridnav.plan(grid, (0, 0), (5, 5))
    with pytest.raises(ValueError, match="cost must be"):
        gridnav.plan(grid, (0, 0), (1, 1), cost="manhattan")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="jps plans octile"):
        gridnav.Planner(algorithm="jps")
    with pytest.raises(ValueError, match="2-D numpy array"):
        gridnav.Grid.from_numpy(np.zeros(4, dtype=bool))
    with pytest.raises(ValueError):
        gridnav.Grid.from_numpy(np.zeros((2, 2), dtype=np.float64))
    missing = tmp_path / "missing.toml"
    with pytest.raises(OSError) as read:
        gridnav.load_scenario(missing)
    assert isinstance(read.value, gridnav.ReadError) and str(missing) in str(read.value)
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\nbounds = [0, 1, 0, 1]\nlandmarks = [[0.5, "a"]]\n')
    with pytest.raises(gridnav.ParseError) as parsed:
        gridnav.load_scenario(bad)
    assert isinstance(parsed.value, ValueError) and "bad.toml" in str(parsed.value)
    with pytest.raises(gridnav.ParseError, match="experiment:2: unknown field `bogus`"):
        gridnav.eval("seeds = 2\nbogus = 1\n")
    with pytest.raises(gridnav.ParseError, match="noise"):
        gridnav.eval("seeds = 2\nnoise = [-1.0]\n")
    with pytest.raises(ValueError, match="no case"):
        gridnav.builtin_world().case("Z9")
    with pytest.raises(gridnav.ParseError, match=r"\.map .*\.yaml"):
        gridnav.load_map(tmp_path / "map.txt")


def test_maps_load_from_moving_ai_and_ros_files(tmp_path: pathlib.Path) -> None:
    (tmp_path / "tiny.map").write_text("type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n@...\n")
    tiny = gridnav.load_map(tmp_path / "tiny.map")
    assert tiny.shape == (3, 4)
    # Moving AI rows run from the top; gridnav's from the bottom.
    assert tiny.obstacles().tolist() == [[True, False, False, False], [False, True, True, False], [False] * 4]
    pgm = b"P5\n3 2\n255\n" + bytes([254, 0, 205, 254, 254, 254])
    (tmp_path / "room.pgm").write_bytes(pgm)
    (tmp_path / "room.yaml").write_text(
        "image: room.pgm\nresolution: 0.5\norigin: [1.0, 2.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    room = gridnav.load_map(tmp_path / "room.yaml")
    assert room.shape == (2, 3) and room.origin == (1.0, 2.0) and room.resolution == 0.5
    # The image's top row (254 = free, 0 = occupied, 205 = unknown) is the grid's top row.
    assert [room.state((i, 1)) for i in range(3)] == ["free", "occupied", "unmapped"]
    free_unknown = gridnav.load_map(tmp_path / "room.yaml", unknown="free")
    assert free_unknown.state((2, 1)) == "free"
    depot = SHARED / "bench" / "ros" / "depot.yaml"
    if not depot.exists():
        pytest.skip(f"{depot} is absent: the Nav2 depot map check needs ../shared beside the repository")
    big = gridnav.load_map(depot, robot_radius=0.22)
    assert big.shape == (307, 604) and big.resolution == 0.05
    assert big.obstacles().sum() > gridnav.load_map(depot).obstacles().sum()


def test_online_planning_records_what_was_known_at_each_step() -> None:
    world = gridnav.builtin_world()
    truth = world.grid(cell=0.1, inflate=0.3)
    case = world.case("B1")
    start, goal = truth.cell_of(case.start), truth.cell_of(case.goal)
    for planner in ("dstar-lite", "replan"):
        run = gridnav.plan_online(truth, start, goal, planner=planner)
        assert run.found and tuple(run.cells[-1]) == goal and run.replans == len(run.steps)
        first = run.known_at(0).to_numpy()
        assert (first != 255).sum() == run.steps[0]["sensed"] == 9
        assert (run.known_at(len(run.steps) - 1).to_numpy() != 255).sum() <= (run.known.to_numpy() != 255).sum()
        # What became known is the truth.
        known, real = run.known.to_numpy(), truth.to_numpy()
        assert (known[known != 255] == real[known != 255]).all()
        # Every obstacle cell found before a plan was counted; the goal's last look may add some.
        assert 0 < sum(s["discovered"] for s in run.steps) <= ((known == 253) | (known == 254)).sum()
    with pytest.raises(ValueError, match="step 999"):
        run.known_at(999)


def test_drives_are_reproducible_and_measured() -> None:
    world = gridnav.builtin_world()
    a = gridnav.drive(world, "B1", controller="pursuit", noise=0.2, seed=5)
    b = gridnav.drive(world, "B1", controller="pursuit", noise=0.2, seed=5)
    c = gridnav.drive(world, "B1", controller="pursuit", noise=0.2, seed=6)
    assert a.trajectory.shape[1] == 6 and a.trajectory.shape[0] == a.metrics["steps"]
    assert (a.trajectory == b.trajectory).all() and a.metrics == b.metrics
    assert a.trajectory.shape != c.trajectory.shape or (a.trajectory != c.trajectory).any()
    assert a.metrics["time_s"] == pytest.approx(a.trajectory[-1, 0])
    x, y = a.trajectory[-1, 1], a.trajectory[-1, 2]
    goal_cell = world.grid(cell=0.1, inflate=0.3).cell_of(world.case("B1").goal)
    assert a.reached and world.grid(cell=0.1, inflate=0.3).cell_of((x, y)) == goal_cell
    follow = gridnav.drive(world, "A1", mode="follow")
    assert follow.reached and follow.metrics["failure"] is None
    with pytest.raises(ValueError, match="controller must be"):
        gridnav.drive(world, "A1", controller="pid")  # type: ignore[arg-type]


def test_an_experiment_returns_every_groups_summary() -> None:
    text = 'name = "py"\ncases = ["A1", "B1"]\ncontrollers = ["study", "pursuit"]\nseeds = 8\n'
    summaries = gridnav.eval(text)
    assert [(s["case"], s["controller"]) for s in summaries] == [
        ("A1", "study"), ("A1", "pursuit"), ("B1", "study"), ("B1", "pursuit")]
    for s in summaries:
        assert s["n"] == 8 and 0.0 <= s["success_rate"] <= 1.0
        lo, hi = s["success_ci"]
        assert lo <= s["success_rate"] <= hi
    assert gridnav.eval(text) == summaries, "the same experiment, the same numbers"


def test_an_experiment_on_a_map_draws_its_pairs(tmp_path: pathlib.Path) -> None:
    rows = ["." * 30] * 10 + ["." * 12 + "@" * 6 + "." * 12] + ["." * 30] * 9
    (tmp_path / "hall.map").write_text("type octile\nheight 20\nwidth 30\nmap\n" + "\n".join(rows) + "\n")
    text = (f'map = "{tmp_path / "hall.map"}"\ndraw_pairs = {{ count = 3, min_distance_m = 10.0 }}\n'
            'costs = ["unit", "costmap"]\nrobot_radius = [1.0]\nsense_radius = [2]\nseeds = 2\n')
    summaries = gridnav.eval(text)
    assert [(s["case"], s["cost"]) for s in summaries] == [
        (p, c) for p in ("p1", "p2", "p3") for c in ("unit", "costmap")]
    assert all(s["robot_radius_m"] == 1.0 and s["sense_radius"] == 2 and s["n"] == 2 for s in summaries)
    assert gridnav.eval(text) == summaries, "the same draw, the same numbers"


def test_figures_show_inline_as_svg_and_render_as_png() -> None:
    world = gridnav.builtin_world()
    grid = world.grid(cell=1.0)
    case = world.case("A1")
    result = gridnav.plan(grid, grid.cell_of(case.start), grid.cell_of(case.goal))
    for thing in (grid, result, gridnav.drive(world, "A1"),
                  gridnav.plan_online(grid, grid.cell_of(case.start), grid.cell_of(case.goal))):
        svg = thing._repr_svg_()
        assert svg.startswith("<svg") and svg.rstrip().endswith("</svg>")
        assert thing.to_png()[:8] == b"\x89PNG\r\n\x1a\n"
    # Replays, when the run was recorded.
    recorded = gridnav.drive(world, "B1", record=True)
    assert "<canvas" in recorded.to_html()
    with pytest.raises(ValueError, match="record=True"):
        gridnav.drive(world, "B1").to_html()
    online = gridnav.plan_online(grid, grid.cell_of(case.start), grid.cell_of(case.goal), record=True)
    assert '"plans"' in online.to_html()
    walled = np.zeros((3, 3), dtype=bool)
    walled[1, :] = True
    none = gridnav.plan(gridnav.Grid.from_numpy(walled), (0, 0), (0, 2), obstacles="blocked")
    assert not none.found and "no path" in none.to_svg()


def test_long_calls_release_the_gil() -> None:
    """While one thread is inside a long gridnav call, another keeps running Python. With the GIL
    held through the call the other thread could run only at its very start (before the call
    takes the interpreter): none of its steps would fall well inside the call."""
    ticks: list[float] = []
    done = threading.Event()

    def spin() -> None:
        k = 0
        while not done.is_set():
            k += 1
            if k % 200 == 0:
                ticks.append(time.perf_counter())

    span: list[float] = []

    def work() -> None:
        span.append(time.perf_counter())
        gridnav.eval('cases = ["A3"]\ncells = [0.1]\ninflation = 0.3\nseeds = 1000\n')
        span.append(time.perf_counter())

    spinner = threading.Thread(target=spin)
    spinner.start()
    worker = threading.Thread(target=work)
    worker.start()
    worker.join()
    done.set()
    spinner.join()
    start, end = span
    assert end - start > 0.1, f"the call took {end - start:.3f} s: too short to show anything"
    inside = [t for t in ticks if start + 0.03 < t < end - 0.03]
    assert len(inside) > 10, f"{len(inside)} steps of the other thread inside a {end - start:.3f} s call"


def test_a_drive_can_steer_by_an_estimate() -> None:
    world = gridnav.builtin_world()
    truth = gridnav.drive(world, "B1", mode="follow", noise=0.02, seed=3)
    assert truth.estimates.shape == (0, 7) and truth.metrics["localisation_error"] is None
    ekf = gridnav.drive(world, "B1", mode="follow", noise=0.02, seed=3, localize="ekf")
    assert ekf.estimates.shape == (ekf.metrics["steps"], 7)
    error = ekf.metrics["localisation_error"]
    assert ekf.reached and 0.0 < error["rmse_m"] < 0.05 and error["max_m"] >= error["p95_m"]
    assert ekf.metrics["sightings"] > 0 and ekf.metrics["localize"] == "ekf"
    # The estimate follows the true pose (the trajectory's x, y) to within centimetres.
    gap = np.hypot(*(ekf.estimates[:, :2] - ekf.trajectory[:, 1:3]).T)
    assert gap.max() == pytest.approx(error["max_m"])
    dead = gridnav.drive(world, "B1", mode="follow", noise=0.02, seed=3, localize="odometry")
    assert dead.metrics["localisation_error"]["rmse_m"] > error["rmse_m"]
    with pytest.raises(ValueError, match="localize must be"):
        gridnav.drive(world, "B1", localize="gps")  # type: ignore[arg-type]


def test_localize_runs_the_filters_over_the_real_log() -> None:
    ds1 = SHARED / "data" / "ds1"
    if not (ds1 / "ds1_Control.dat").exists():
        if os.environ.get("CI"):
            pytest.fail(f"{ds1} is missing in CI")
        pytest.skip(f"{ds1} is absent: the log lives in ../shared beside the repository")
    files = [ds1 / f for f in ("ds1_Control.dat", "ds1_Measurement.dat", "ds1_Barcodes.dat")]
    ekf = gridnav.localize(*files)
    n = ekf["t"].shape[0]
    assert ekf["pose"].shape == (n, 3) and ekf["covariance"].shape == (n, 3, 3)
    assert 0.9 <= ekf["nis_within_95"] <= 0.99 and ekf["estimator"] == "ekf"
    assert ekf["start_source"].startswith("fitted") and ekf["robot_sightings_skipped"] > 0
    pf = gridnav.localize(*files, estimator="pf", particles=300)
    gap = np.hypot(*(pf["pose"][:, :2] - ekf["pose"][:, :2]).T)
    assert gap.mean() < 0.1
    dead = gridnav.localize(*files, estimator="odometry", start=ekf["start"])
    assert np.hypot(*(dead["pose"][-1, :2] - ekf["pose"][-1, :2])) > 3.0
    with pytest.raises(gridnav.ReadError):
        gridnav.localize(ds1 / "missing.dat", files[1], files[2])
