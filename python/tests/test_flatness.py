"""amflat.flatness_map: vectorized over samples, equal to the plan's trajectory at its flat outputs."""
import numpy as np
import pytest

import amflat
from conftest import SCENE, read_csv, run_cli

# The map's arrays and the trajectory file's columns they are.
VECTOR_COLUMNS = {
    "p_WB": ["x", "y", "z"], "rpy": ["roll", "pitch", "yaw"], "v_W": ["vx", "vy", "vz"], "w_B": ["wx", "wy", "wz"],
    "a_W": ["ax", "ay", "az"], "dw_B": ["dwx", "dwy", "dwz"], "tau_B": ["tau_x", "tau_y", "tau_z"],
}
JOINT_COLUMNS = {"q": "q", "dq": "dq", "ddq": "ddq", "tau_joints": "tau"}


def close(a, b, tol=1e-12):
    return np.max(np.abs(a - b) / np.maximum(1.0, np.abs(b)), initial=0.0) <= tol


def test_map_of_the_flat_outputs_is_the_trajectory(scene, py_plan):
    traj = py_plan.trajectory
    m = amflat.flatness_map(scene, py_plan.flat_outputs(traj["t"]))
    n, k = len(traj["t"]), scene.dof
    assert m["p_WB"].shape == (n, 3) and m["thrust"].shape == (n,) and m["q"].shape == (n, k)
    assert m["p_WB"].dtype == np.float64
    assert close(m["t"], traj["t"])
    for key, columns in VECTOR_COLUMNS.items():
        for i, column in enumerate(columns):
            assert close(m[key][:, i], traj[column]), column
    for key, prefix in JOINT_COLUMNS.items():
        for j in range(k):
            assert close(m[key][:, j], traj[f"{prefix}{j + 1}"]), f"{prefix}{j + 1}"
    assert close(m["thrust"], traj["thrust"])


def test_map_of_flat_csv_equals_amflat_flatmap(scene, py_plan, cli_plan, tmp_path):
    # flat.csv samples each payload phase on its own grid (the change at an instant, twice).
    out = tmp_path / "mapped.csv"
    run_cli("flatmap", SCENE, cli_plan / "flat.csv", "--out", out)
    expected = read_csv(out)
    m = amflat.flatness_map(scene, py_plan.flat)
    assert np.array_equal(m["t"], expected["t"])
    for key, columns in VECTOR_COLUMNS.items():
        for i, column in enumerate(columns):
            assert np.array_equal(m[key][:, i], expected[column]), column
    for key, prefix in JOINT_COLUMNS.items():
        for j in range(scene.dof):
            assert np.array_equal(m[key][:, j], expected[f"{prefix}{j + 1}"]), f"{prefix}{j + 1}"
    for key in ("thrust", "thrust_dot", "thrust_ddot"):
        assert np.array_equal(m[key], expected[key]), key


def test_flat_outputs_take_any_times(py_plan):
    t = py_plan.trajectory["t"]
    strided = py_plan.flat_outputs(t[::7])  # a strided view, and plain lists
    listed = py_plan.flat_outputs(list(t[::7]))
    assert np.array_equal(strided["t"], t[::7])
    for name in strided:
        assert np.array_equal(strided[name], listed[name]), name


def test_each_sample_is_mapped_on_its_own(scene, py_plan):
    every = amflat.flatness_map(scene, py_plan.flat)
    picked = [0, 17, len(py_plan.flat["t"]) - 1]
    some = amflat.flatness_map(scene, {name: column[picked] for name, column in py_plan.flat.items()})
    for key in ("p_WB", "rpy", "thrust", "tau_B", "tau_joints"):
        assert np.array_equal(some[key], every[key][picked])


def hover(n=4, payload=None):
    """n samples of a hover at (0, 0, 1.5) with the arm straight, as lists (any sequence of numbers is taken)."""
    flat = {f"{p}c{a}": [0.0] * n for p in ("", "d", "d2", "d3", "d4") for a in "xyz"}
    flat["cz"] = [1.5] * n
    flat.update({"yaw": [0.0] * n, "dyaw": [0.0] * n, "d2yaw": [0.0] * n})
    flat.update({f"{p}q{j}": [0.0] * n for p in ("", "d", "d2") for j in (1, 2)})
    if payload is not None:
        flat["payload"] = [payload] * n
    return flat


def test_hover_thrust_is_the_weight(scene):
    m = amflat.flatness_map(scene, hover())
    weight = (2.7 + 0.25 + 0.25) * 9.81
    assert np.allclose(m["thrust"], weight, rtol=1e-12)
    heavier = amflat.flatness_map(scene, hover(payload=0.5))
    assert np.allclose(heavier["thrust"], weight + 0.5 * 9.81, rtol=1e-12)


def test_free_fall_raises_with_the_time(scene):
    flat = hover()
    flat["d2cz"] = [0.0, 0.0, -9.81, 0.0]
    flat["t"] = [0.0, 0.01, 0.02, 0.03]
    with pytest.raises(ValueError, match=r"t = 0\.02 s: .*singularity.*free fall"):
        amflat.flatness_map(scene, flat)


def test_bad_columns_are_named(scene):
    flat = hover()
    del flat["d3cy"]
    with pytest.raises(ValueError, match="no column 'd3cy'"):
        amflat.flatness_map(scene, flat)
    flat = hover()
    flat["q3"] = [0.0] * 4
    with pytest.raises(ValueError, match="'q3'"):
        amflat.flatness_map(scene, flat)
    flat = hover()
    flat["cx"] = [0.0, 1.0]
    with pytest.raises(ValueError, match="column 'cy' has 4 rows, column 'cx' 2"):
        amflat.flatness_map(scene, flat)
    flat = hover()
    flat["cy"] = np.zeros((4, 2))
    with pytest.raises(ValueError, match="1-D"):
        amflat.flatness_map(scene, flat)
