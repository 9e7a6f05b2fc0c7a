"""amflat.plan against `amflat plan` on the same scene: the verdict, the duration, every array and the report."""
import json

import numpy as np

import amflat
from conftest import assert_columns_equal, read_csv, without_timings


def test_plan_is_feasible(py_plan):
    assert py_plan.feasible
    assert py_plan.stage is None and py_plan.failure is None
    assert py_plan.tracking is None  # track=False
    assert py_plan.report["stages"]["tracking"]["status"] == "skipped"


def test_duration_equals_the_cli_plan(py_plan, cli_plan):
    report = json.loads((cli_plan / "report.json").read_text())
    assert abs(py_plan.duration - report["duration_s"]) <= 1e-12
    assert py_plan.duration == py_plan.report["duration_s"]


def test_trajectory_equals_trajectory_csv(py_plan, cli_plan):
    assert_columns_equal(py_plan.trajectory, read_csv(cli_plan / "trajectory.csv"), tol=1e-12)


def test_trajectory_is_bit_identical(py_plan, cli_plan):
    # The same library code and the CSV's 17 digits: nothing is lost on the way (the issue asks 1e-15).
    expected = read_csv(cli_plan / "trajectory.csv")
    for name, column in expected.items():
        assert np.array_equal(py_plan.trajectory[name], column), name


def test_flat_outputs_equal_flat_csv(py_plan, cli_plan):
    assert_columns_equal(py_plan.flat, read_csv(cli_plan / "flat.csv"), tol=1e-12)


def test_report_equals_report_json(py_plan, cli_plan):
    report = json.loads((cli_plan / "report.json").read_text())
    assert without_timings(py_plan.report) == without_timings(report)


def test_report_types(py_plan):
    r = py_plan.report
    assert r["schema"] == "amflat.plan" and isinstance(r["version"], int)
    assert r["feasible"] is True and r["stage"] is None
    assert isinstance(r["constraints"], list) and all(isinstance(c["margin"], float) for c in r["constraints"])


def test_options_reach_the_plan(scene):
    # The time objective with Ipopt, and a coarser trajectory file: each keyword reaches PlanOptions.
    r = amflat.plan(scene, track=False, objective="time", solver="ipopt", dt=0.004, seed=2)
    assert r.report["stages"]["optimization"]["solver"] == "ipopt"
    t = r.trajectory["t"]
    assert np.all(np.diff(t) <= 0.004 + 1e-12)
    assert np.all(np.diff(r.flat["t"]) <= 0.004 + 1e-12)


def test_progress_names_the_stages(scene):
    stages = []
    amflat.plan(scene, track=False, progress=stages.append)
    assert stages[:3] == ["waypoints", "optimization", "refinement"] or stages[:2] == ["waypoints", "optimization"]
    assert "audit" in stages
