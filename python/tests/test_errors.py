"""Bad input raises with the command line's messages; bad keywords raise TypeError or ValueError naming them."""
import pytest

import amflat
from conftest import SCENE, run_cli


def cli_error(*args):
    """The message `amflat` prints for bad input (exit 2), without its 'error: ' prefix."""
    p = run_cli(*args, check=False)
    assert p.returncode == 2, p.stderr
    line = p.stderr.strip().splitlines()[-1]
    assert line.startswith("error: ")
    return line[len("error: "):]


def test_missing_scene_names_the_file(tmp_path):
    path = tmp_path / "no_such_scene.yaml"
    with pytest.raises(amflat.SceneError) as e:
        amflat.load_scene(path)
    assert str(path) in str(e.value)
    assert isinstance(e.value, ValueError)
    assert str(e.value) == cli_error("check-scene", path)


def test_bad_field_has_the_cli_message_and_fields(tmp_path):
    text = SCENE.read_text().replace("mass: 2.7", "mass: -2.7", 1)
    path = tmp_path / "negative_mass.yaml"
    path.write_text(text)
    with pytest.raises(amflat.SceneError) as e:
        amflat.load_scene(str(path))
    assert str(e.value) == cli_error("check-scene", path)
    assert e.value.file == str(path) and e.value.field == "robot.base.mass" and e.value.line > 0
    assert "robot.base.mass" in str(e.value)


def test_unknown_keyword_is_a_type_error(scene):
    with pytest.raises(TypeError, match="plan\\(\\) got an unexpected keyword argument 'sead'"):
        amflat.plan(scene, sead=3)
    with pytest.raises(TypeError, match="'rated'"):
        amflat.track(scene, "/nonexistent", rated=500)
    with pytest.raises(TypeError, match="'tolerance'"):
        amflat.verify(scene, {}, tolerance=1.0)


def test_wrong_types_and_ranges(scene):
    with pytest.raises(TypeError, match="seed must be an int, got float"):
        amflat.plan(scene, seed=1.5)
    with pytest.raises(TypeError, match="track must be True or False"):
        amflat.plan(scene, track="no")
    with pytest.raises(ValueError, match=r"dt: must be a finite number in \[0\.0001, 0\.005\] s, got 0\.1"):
        amflat.plan(scene, dt=0.1)
    with pytest.raises(ValueError, match=r"seed: must be a whole number in \[1, 4294967295\], got 0"):
        amflat.plan(scene, seed=0)
    with pytest.raises(ValueError, match="solver: 'snopt' not in {auto, sqp, ipopt}"):
        amflat.plan(scene, solver="snopt")
    with pytest.raises(TypeError):
        amflat.plan("scenes/paper_delivery.yaml")


def test_a_plan_folder_without_polynomials(scene, tmp_path):
    with pytest.raises(ValueError, match="polynomials.json"):
        amflat.track(scene, tmp_path)


def test_task_point_error_names_the_scene(tmp_path):
    # The via point inside the box: the planner refuses it before planning, as `amflat plan` (exit 2).
    text = SCENE.read_text().replace("- {xyz: [1, 1, 1.5], yaw: 0.5", "- {xyz: [2, 0, 1.0], yaw: 0.5", 1)
    path = tmp_path / "via_inside.yaml"
    path.write_text(text)
    scene = amflat.load_scene(path)
    with pytest.raises(amflat.TaskPointError) as e:
        amflat.plan(scene)
    assert isinstance(e.value, ValueError)
    assert str(e.value) == cli_error("plan", path, "--out", tmp_path / "out")
    assert str(e.value).startswith(f"{path}: task.via[0]: ")


def test_bad_trajectory_file_has_the_cli_message(scene, cli_plan, tmp_path):
    lines = (cli_plan / "trajectory.csv").read_text().splitlines()
    header = lines[0].split(",")
    drop = header.index("vy")
    rows = [",".join(c for i, c in enumerate(line.split(",")) if i != drop) for line in lines]
    path = tmp_path / "no_vy.csv"
    path.write_text("\n".join(rows) + "\n")
    with pytest.raises(amflat.CsvError) as e:
        amflat.verify(scene, path)
    assert str(e.value) == cli_error("verify", SCENE, path)
    assert str(e.value) == f"{path}:1: missing column 'vy'"


def test_version():
    assert amflat.__version__ == run_cli("--version").stdout.split()[-1]
