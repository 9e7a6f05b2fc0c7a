"""examples/plan_and_plot.py plans, plots and writes a PNG."""
import os
import subprocess
import sys

import amflat
from conftest import SOURCE_DIR


def test_example_writes_a_png(tmp_path):
    out = tmp_path / "plan.png"
    env = dict(os.environ, PYTHONPATH=os.path.dirname(amflat.__file__))  # the module under test, from any cwd
    p = subprocess.run([sys.executable, SOURCE_DIR / "examples" / "plan_and_plot.py", "--out", out],
                       cwd=tmp_path, env=env, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    data = out.read_bytes()
    assert len(data) > 1000 and data[:8] == b"\x89PNG\r\n\x1a\n"
    assert "paper_delivery" in p.stdout
