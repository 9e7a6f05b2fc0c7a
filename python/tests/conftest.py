"""Shared fixtures: the module under test, the CLI it must agree with, and paper_delivery planned by both."""
import os
import pathlib
import subprocess

import numpy as np
import pytest

import amflat

SOURCE_DIR = pathlib.Path(os.environ.get("AMFLAT_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
BINARY_DIR = pathlib.Path(os.environ.get("AMFLAT_BINARY_DIR", SOURCE_DIR / "build"))
EXECUTABLE = os.environ.get("AMFLAT_EXECUTABLE", str(BINARY_DIR / "amflat"))
SCENE = SOURCE_DIR / "scenes" / "paper_delivery.yaml"


def run_cli(*args, check=True):
    """Runs build/amflat; returns the CompletedProcess (text output)."""
    return subprocess.run([EXECUTABLE, *map(str, args)], check=check, capture_output=True, text=True)


def read_csv(path):
    """A CSV file of amflat's as a dict of float64 columns (numpy parses %.17g back exactly)."""
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, i] for i, name in enumerate(header)}


def assert_columns_equal(actual, expected, tol=1e-12):
    """Same column names in the same order, and every value within tol (relative above 1)."""
    assert list(actual) == list(expected)
    for name in expected:
        a, e = np.asarray(actual[name]), np.asarray(expected[name])
        assert a.dtype == np.float64 and a.shape == e.shape, name
        err = np.max(np.abs(a - e) / np.maximum(1.0, np.abs(e)), initial=0.0)
        assert err <= tol, f"column {name}: {err:.3g}"


# Where report.json holds measured (wall-clock) times, which differ from run to run; "time_s"
# elsewhere is a time on the trajectory and is compared.
MEASURED = [("times_s",), ("stages", "*", "time_s"), ("stages", "waypoints", "legs", "*", "time_s"),
            ("stages", "optimization", "final_solve", "time_s")]


def measured(path):
    return any(len(p) == len(path) and all(a in ("*", b) for a, b in zip(p, path)) for p in MEASURED)


def without_timings(value, path=()):
    """The report with its measured times left out."""
    if isinstance(value, dict):
        return {k: without_timings(v, path + (k,)) for k, v in value.items() if not measured(path + (k,))}
    if isinstance(value, list):
        return [without_timings(v, path + ("*",)) for v in value]
    return value


@pytest.fixture(scope="session")
def scene():
    return amflat.load_scene(SCENE)


@pytest.fixture(scope="session")
def cli_plan(tmp_path_factory):
    """`amflat plan paper_delivery --no-track`: its output folder."""
    out = tmp_path_factory.mktemp("cli_plan")
    run_cli("plan", SCENE, "--out", out, "--no-track")
    return out


@pytest.fixture(scope="session")
def py_plan(scene):
    return amflat.plan(scene, track=False)
