"""Optional parts are extras: the core install (README command 1) runs without them, and using
an optional part without its extra is a usage error that names the extra (exit 2)."""
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from visors_logic.errors import MissingDependency, pyplot

ROOT = Path(__file__).resolve().parents[2]


def test_matplotlib_is_the_plots_extra_not_a_core_dependency():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert not any(d.startswith("matplotlib") for d in project["dependencies"])
    assert any(d.startswith("matplotlib") for d in project["optional-dependencies"]["plots"])
    assert "visors-logic[plots]" in project["optional-dependencies"]["test"]


def test_plots_without_matplotlib_name_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib -> ImportError
    with pytest.raises(MissingDependency) as err:
        pyplot()
    assert err.value.exit_code == 2 and "visors-logic[plots]" in str(err.value)


def test_the_main_job_runs_without_matplotlib(tmp_path):
    """check and prove (README command 1) never import matplotlib."""
    code = ("import sys; sys.modules['matplotlib'] = None\n"
            "from visors_logic.cli import main\n"
            f"sys.exit(main(['check', {str(ROOT / 'spec' / 'visors')!r}]) or "
            f"main(['prove', {str(ROOT / 'spec' / 'visors')!r}, '--only', 'l2.complete', '--no-reachability']))\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
