"""amflat.verify against `amflat verify --out report.json`, on a file and on the same columns as a dict."""
import json

import numpy as np
import pytest

import amflat
from conftest import SCENE, read_csv, run_cli, without_timings


@pytest.fixture(scope="module")
def cli_report(cli_plan, tmp_path_factory):
    out = tmp_path_factory.mktemp("verify") / "report.json"
    run_cli("verify", SCENE, cli_plan / "trajectory.csv", "--out", out)
    return json.loads(out.read_text())


def test_verify_a_file_equals_the_cli(scene, cli_plan, cli_report):
    report = amflat.verify(scene, cli_plan / "trajectory.csv")
    assert report["feasible"] is True and report["mode"] == "verify"
    assert without_timings(report) == without_timings(cli_report)


def test_verify_a_dict_equals_the_file(scene, cli_plan, cli_report):
    columns = read_csv(cli_plan / "trajectory.csv")
    report = amflat.verify(scene, columns)
    assert "trajectory_file" not in report  # no file was read
    expected = dict(cli_report)
    del expected["trajectory_file"]
    assert without_timings(report) == without_timings(expected)


def test_verify_the_plans_own_arrays(scene, py_plan):
    report = amflat.verify(scene, py_plan.trajectory, clearance=0.0)
    assert report["feasible"] is True
    names = [c["name"] for c in report["constraints"]]
    assert "thrust_max" in names and "clearance" in names


def test_a_violation_is_found(scene, py_plan):
    columns = {k: np.array(v) for k, v in py_plan.trajectory.items()}
    columns["tau1"][len(columns["tau1"]) // 2] = 100.0  # beyond the 6 N m limit, and inconsistent
    report = amflat.verify(scene, columns)
    assert report["feasible"] is False and report["stage"] == "audit"
    tau1 = next(c for c in report["constraints"] if c["name"] == "tau1")
    assert tau1["margin"] < 0


def test_bad_tables_name_the_column(scene, py_plan):
    columns = dict(py_plan.trajectory)
    del columns["vy"]
    with pytest.raises(amflat.CsvError, match="trajectory:1: missing column 'vy'"):
        amflat.verify(scene, columns)
    columns = {k: np.array(v) for k, v in py_plan.trajectory.items()}
    columns["t"][5] += 0.002
    with pytest.raises(ValueError, match="column 't'"):
        amflat.verify(scene, columns)
    columns["t"][5] = np.nan
    with pytest.raises(ValueError, match="trajectory:6: column 't': expected a finite number"):
        amflat.verify(scene, columns)
    with pytest.raises(TypeError):
        amflat.verify(scene, 42)


def test_a_missing_file_is_named(scene, tmp_path):
    path = tmp_path / "missing.csv"
    with pytest.raises(ValueError, match=str(path)):
        amflat.verify(scene, path)
