"""The type stubs: mypy (strict) passes on the package and these tests, and stubtest finds the
stubs of the compiled core in agreement with what it really exports."""

from __future__ import annotations

import pathlib
import subprocess
import sys

from mypy import api

HERE = pathlib.Path(__file__).resolve().parent


def test_mypy_strict_passes_on_the_package_and_its_tests() -> None:
    config = str(HERE.parent / "pyproject.toml")
    out, err, status = api.run(["--config-file", config, str(HERE.parent / "gridnav"), str(HERE)])
    assert status == 0, out + err


def test_the_stubs_match_the_compiled_module() -> None:
    run = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "gridnav._gridnav"],
        capture_output=True,
        text=True,
        cwd=HERE,
    )
    assert run.returncode == 0, run.stdout + run.stderr
