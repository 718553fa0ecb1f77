"""Shared fixtures of the Python package's tests (tests/python/CMakeLists.txt runs each file with
pytest). ctest sets FUSEGRAPH_CLI, FUSEGRAPH_SOURCE_DIR and FUSEGRAPH_SHARED_DATA_DIR; by hand
they default to this checkout, its build/ and ../shared/data beside it."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(os.environ.get("FUSEGRAPH_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
CLI = pathlib.Path(os.environ.get("FUSEGRAPH_CLI", REPO / "build" / "bin" / "fusegraph"))
DATA = pathlib.Path(os.environ.get("FUSEGRAPH_SHARED_DATA_DIR",
                                   REPO.parent / "shared" / "data")).resolve()
BROAD = DATA / "broad"
# Two dev BROAD trials (as the C++ tests use them: a slow and a fast rotation).
TRIALS = ["02_undisturbed_slow_rotation_B.csv.gz", "07_undisturbed_fast_rotation_B.csv.gz"]


def cli(*args, check=True):
    """Runs the fusegraph executable; returns the CompletedProcess (text)."""
    return subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True,
                          check=check)


@pytest.fixture
def broad_trials():
    paths = [BROAD / t for t in TRIALS]
    if not all(p.exists() for p in paths):
        pytest.skip(f"the BROAD recordings are not in {BROAD} (../shared/data absent)")
    return [str(p) for p in paths]


@pytest.fixture
def imucal_log():
    log = DATA / "calibration" / "imucal" / "annotated_session.csv"
    if not log.exists():
        pytest.skip(f"{log} is absent (../shared/data)")
    return log
