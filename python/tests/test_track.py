"""amflat.track against `amflat track --plan DIR`: the same summary and the same recorded arrays."""
import json

import numpy as np
import pytest

import amflat
from conftest import SCENE, assert_columns_equal, read_csv, run_cli, without_timings


@pytest.fixture(scope="module")
def cli_track(cli_plan, tmp_path_factory):
    out = tmp_path_factory.mktemp("track")
    run_cli("track", SCENE, "--plan", cli_plan, "--out", out, "--mass-error", "0.05")
    return out


def test_track_a_plan_folder_equals_the_cli(scene, cli_plan, cli_track):
    r = amflat.track(scene, cli_plan, mass_error=0.05)
    assert_columns_equal(r.samples, read_csv(cli_track / "tracking.csv"), tol=1e-12)
    summary = json.loads((cli_track / "tracking.json").read_text())
    assert without_timings(r.summary) == without_timings(summary)
    assert r.feasible == summary["feasible"]


def test_track_a_plan_result(scene, py_plan, cli_plan):
    # The PlanResult's polynomials and its folder's polynomials.json are the same plan.
    a = amflat.track(scene, py_plan)
    b = amflat.track(scene, cli_plan)
    assert a.feasible
    for name in ("e_cx", "e_cy", "e_cz", "thrust"):
        assert np.max(np.abs(a.samples[name] - b.samples[name])) <= 1e-9, name


def test_the_plans_own_tracking_stage(scene):
    planned = amflat.plan(scene, trials=0)
    assert planned.feasible and planned.tracking is not None
    flown = amflat.track(scene, planned)
    assert_columns_equal(flown.samples, planned.tracking, tol=1e-12)


def test_track_options_are_checked(scene, py_plan):
    with pytest.raises(ValueError, match="initial_offset needs 6 values"):
        amflat.track(scene, py_plan, initial_offset=[0.1, 0.0])
    with pytest.raises(ValueError, match="paper=True excludes objective"):
        amflat.track(scene, py_plan, paper=True, objective="feedback")
    with pytest.raises(ValueError, match="output_dt"):
        amflat.track(scene, py_plan, output_dt=0.5)
