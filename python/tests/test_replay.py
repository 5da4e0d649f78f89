"""The replay pages `gridnav drive --html` and `gridnav plan --online --html` write, used as a
person would, in headless Chromium driven by Playwright: the slider, the arrow keys, the step
buttons and the mouse; what the page shows is checked against the run's own JSON.

Needs Debian's chromium (/usr/bin/chromium) and the playwright package: scripts/test installs
the package and .ci/run the browser. In CI a missing one fails the test; elsewhere it skips,
saying what is missing."""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import subprocess
from collections.abc import Iterator
from typing import Any, NoReturn

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", "--no-first-run", "--disable-quic"]


def missing(what: str) -> NoReturn:
    if os.environ.get("CI"):
        pytest.fail(f"{what} is missing in CI: .ci/run must install it")
    pytest.skip(f"{what} is missing (apt-get install chromium; pip install playwright)")


def gridnav_bin() -> pathlib.Path:
    given = os.environ.get("GRIDNAV_BIN")
    candidates = [pathlib.Path(given)] if given else [ROOT / "target" / d / "gridnav" for d in ("release", "debug")]
    found = [p for p in candidates if p.exists()]
    if not found:
        pytest.fail(f"no gridnav binary at {', '.join(map(str, candidates))}: run cargo build first")
    return max(found, key=lambda p: p.stat().st_mtime)


def gridnav(*args: str) -> dict[str, Any]:
    out = subprocess.run([str(gridnav_bin()), *args, "--json"], capture_output=True, text=True, check=False)
    assert out.returncode in (0, 3), out.stderr
    result: dict[str, Any] = json.loads(out.stdout)
    return result


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        missing("the playwright package")
    if not pathlib.Path(CHROMIUM).exists():
        missing("chromium")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


class Page:
    """A replay page opened at a width, with every console error and request it makes kept."""

    def __init__(self, browser: Any, path: pathlib.Path, width: int) -> None:
        self.page = browser.new_page(viewport={"width": width, "height": 900})
        self.errors: list[str] = []
        self.requests: list[str] = []
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.url = path.resolve().as_uri()
        self.page.goto(self.url)

    def text(self, id: str) -> str:
        value: str = self.page.text_content(f"#{id}")
        return value

    def frame(self) -> int:
        return int(self.text("frame").split(" of ")[0])

    def robot(self) -> tuple[float, float, float]:
        x, y, theta = self.text("robot").replace(" m", "").replace(" rad", "").split(", ")
        return float(x), float(y), float(theta)

    def known(self) -> int:
        return int(self.text("known"))

    def close(self) -> None:
        assert self.errors == [], self.errors
        assert self.requests == [self.url], f"the page fetched {self.requests}"
        self.page.close()


def close_to(a: tuple[float, ...], b: list[float]) -> bool:
    return all(abs(x - y) <= 1e-3 + 1e-9 for x, y in zip(a, b))


@pytest.mark.parametrize("width", [800, 1920])
def test_a_drive_replays_step_by_step_as_its_json_says(browser: Any, tmp_path: pathlib.Path, width: int) -> None:
    html = tmp_path / "b2.html"
    run = gridnav("drive", "--case", "B2", "--controller", "pursuit", "--noise-v", "0.2", "--noise-w", "0.2",
                  "--seed", "1", "--html", str(html))
    assert html.stat().st_size < 300_000, f"{html.stat().st_size} bytes"
    poses = [run["start_pose"]] + [row[1:4] for row in run["trajectory"]]
    plans = run["plans"]

    def known(frame: int) -> int:
        return sum(p["sensed"] for p in plans if p["step"] <= frame)

    page = Page(browser, html, width)
    assert page.frame() == 0 and close_to(page.robot(), poses[0]) and page.known() == known(0)
    assert page.text("frame") == f"0 of {len(poses) - 1}"
    # The arrow keys step anywhere on the page.
    page.page.click("h1")
    for _ in range(7):
        page.page.keyboard.press("ArrowRight")
    assert page.frame() == 7 and close_to(page.robot(), poses[7]) and page.known() == known(7)
    page.page.keyboard.press("ArrowLeft")
    assert page.frame() == 6 and close_to(page.robot(), poses[6])
    # The slider, set as a person drags it (its input event), and moved by its own keys.
    for frame in (len(poses) // 3, len(poses) - 1, 40):
        page.page.fill("#slider", str(frame))
        assert page.frame() == frame and close_to(page.robot(), poses[frame]) and page.known() == known(frame)
    page.page.focus("#slider")
    page.page.keyboard.press("ArrowRight")
    assert page.frame() == 41 and page.page.input_value("#slider") == "41"
    # The step buttons.
    page.page.click("#fwd")
    page.page.click("#fwd")
    page.page.click("#back")
    assert page.frame() == 42 and close_to(page.robot(), poses[42]) and page.known() == known(42)
    # Play runs the frames on by itself; pause stops it.
    page.page.select_option("#speed", "16")
    page.page.click("#play")
    page.page.wait_for_function("() => window.gridnavReplay.frame() > 60")
    page.page.click("#play")
    stopped = page.frame()
    page.page.wait_for_timeout(300)
    assert page.frame() == stopped
    # Hovering a cell names it; layers toggle and zoom without an error.
    box = page.page.locator("#canvas").bounding_box()
    page.page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    assert page.text("hover").startswith("cell (")
    for layer in ("l-truth", "l-plan", "l-first", "l-traj", "l-lm", "l-grid"):
        page.page.click(f"#{layer}")
    for button in ("zin", "zin", "zout", "fit", "region"):
        page.page.click(f"#{button}")
    page.close()


def test_an_online_plan_on_a_moving_ai_map_replays_what_was_known(browser: Any, tmp_path: pathlib.Path) -> None:
    # A 64 x 48 map with walls the robot finds as it goes.
    rows = ["." * 64 for _ in range(48)]
    rows = [r[:20] + "@" + r[21:] if 5 <= k < 44 else r for k, r in enumerate(rows)]
    rows = [r[:40] + "@" + r[41:] if 4 <= k < 48 else r for k, r in enumerate(rows)]
    (tmp_path / "walls.map").write_text("type octile\nheight 48\nwidth 64\nmap\n" + "\n".join(rows) + "\n")
    html = tmp_path / "walls.html"
    run = gridnav("plan", "--map", str(tmp_path / "walls.map"), "--online", "--start", "2.5,2.5",
                  "--goal", "60.5,45.5", "--html", str(html))
    assert run["found"]
    cells, steps = run["cells"], run["steps"]
    page = Page(browser, html, 1280)
    assert page.text("frame") == f"0 of {len(cells) - 1}"
    for k in (0, 1, len(steps) // 2, len(steps) - 1):
        page.page.fill("#slider", str(k))
        centre = (cells[k][0] + 0.5, cells[k][1] + 0.5)
        assert close_to(page.robot()[:2], list(centre)), (k, page.robot(), centre)
        assert page.known() == sum(s["sensed"] for s in steps[: k + 1])
        assert float(page.text("cost")) == round(steps[k]["plan_cost"], 3)
        assert int(page.text("expanded")) == steps[k]["expanded"]
    page.close()


def test_a_drive_that_steers_by_the_ekf_replays_its_belief(browser: Any, tmp_path: pathlib.Path) -> None:
    html = tmp_path / "b2-ekf.html"
    run = gridnav("drive", "--case", "B2", "--noise-v", "0.2", "--noise-w", "0.2", "--localize", "ekf",
                  "--seed", "2", "--html", str(html))
    beliefs = run["estimates"]
    page = Page(browser, html, 1280)
    # The belief's layer, row and key show only for such a drive.
    assert page.page.is_visible("#belief-layer") and page.page.is_visible("#belief-row")
    frame = len(beliefs) // 2
    page.page.fill("#slider", str(frame))
    x, y = (float(v) for v in page.text("belief").split(" m,")[0].split(", "))
    # Frame k is the belief after step k (frame 0 the start's, which the JSON leaves out).
    assert abs(x - beliefs[frame - 1][0]) <= 1e-3 and abs(y - beliefs[frame - 1][1]) <= 1e-3
    error = float(page.text("belief").split("(")[1].split(" m)")[0])
    rx, ry = page.robot()[:2]
    assert abs(error - ((x - rx) ** 2 + (y - ry) ** 2) ** 0.5) <= 2e-3
    page.page.click("#l-belief")
    page.close()
    plain = tmp_path / "b2.html"
    gridnav("drive", "--case", "B2", "--seed", "2", "--html", str(plain))
    page = Page(browser, plain, 1280)
    assert not page.page.is_visible("#belief-layer")
    page.close()
