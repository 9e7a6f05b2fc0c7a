"""`cmake --install` puts the module where Python finds it under the prefix."""
import os
import subprocess
import sys

from conftest import BINARY_DIR


def test_installed_module_imports(tmp_path):
    prefix = tmp_path / "prefix"
    subprocess.run(["cmake", "--install", BINARY_DIR, "--prefix", prefix], check=True, capture_output=True)
    site = prefix / os.environ.get("AMFLAT_PYTHON_INSTALL_DIR", f"lib/python{sys.version_info[0]}.{sys.version_info[1]}/dist-packages")
    env = dict(os.environ, PYTHONPATH=str(site))
    p = subprocess.run([sys.executable, "-c", "import amflat; print(amflat.__file__)"], env=env, capture_output=True,
                       text=True, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip().startswith(str(site))
