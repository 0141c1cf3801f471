"""Shared fixtures of the Python tests: where the source tree, the build and the slamlab
command are (ctest passes them in the environment; run by hand, they default to the tree
this file is in and its build/)."""

import csv
import io
import json
import math
import os
import subprocess
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("SLAMLAB_SOURCE_DIR", Path(__file__).resolve().parents[2]))
BUILD_DIR = Path(os.environ.get("SLAMLAB_BUILD_DIR", SOURCE_DIR / "build"))
SLAMLAB_EXE = Path(os.environ.get("SLAMLAB_EXE", BUILD_DIR / "slamlab"))
SCENARIOS = SOURCE_DIR / "scenarios"
GOLDEN = SOURCE_DIR / "tests" / "data" / "golden"
MRCLAM_CUT = SOURCE_DIR / "tests" / "data" / "mrclam_cut"


def cli(*args, check=True):
    """Runs the slamlab command; returns the CompletedProcess."""
    p = subprocess.run([str(SLAMLAB_EXE), *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"slamlab {' '.join(map(str, args))}: {p.returncode}\n{p.stderr}")
    return p


def without_runtime(value):
    """The measured runtime is the only value two equal runs may differ in."""
    if isinstance(value, dict):
        return {k: without_runtime(v) for k, v in value.items() if k != "runtime_us_per_step"}
    if isinstance(value, list):
        return [without_runtime(v) for v in value]
    return value


def read_csv(text):
    return list(csv.DictReader(io.StringIO(text)))


def same_number(a: float, b: float) -> bool:
    """Bit for bit: equal, or both NaN."""
    return (math.isnan(a) and math.isnan(b)) or a == b


@pytest.fixture(scope="session")
def slamlab_module():
    import slamlab

    return slamlab
