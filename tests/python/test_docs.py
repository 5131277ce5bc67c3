"""The documentation site: Sphinx builds it with warnings as errors (the API reference from
the docstrings, the Markdown pages), and the tutorial's code runs as written."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import pyedmd

DOCS = Path(__file__).resolve().parents[2] / "docs"


def _env():
    env = dict(os.environ, MPLBACKEND="Agg")
    env["PYTHONPATH"] = os.pathsep.join(
        [str(Path(pyedmd.__file__).resolve().parents[1])]
        + [p for p in [env.get("PYTHONPATH")] if p])
    return env


def test_sphinx_builds_without_warnings(tmp_path):
    pytest.importorskip("sphinx")
    pytest.importorskip("myst_parser")
    p = subprocess.run([sys.executable, "-m", "sphinx", "-E", "-W", "--keep-going", "-q",
                        "-b", "html", str(DOCS), str(tmp_path / "html")],
                       capture_output=True, text=True, env=_env(), timeout=600)
    assert p.returncode == 0, p.stderr[-4000:]
    api = (tmp_path / "html" / "api.html").read_text(encoding="utf-8")
    # the reference is generated from the docstrings
    for name in ("Gas.from_atoms", "unwrapped_positions", "ThermoLog", "structure_factor",
                 "TrajectoryWriter"):
        assert name in api, name
    assert (tmp_path / "html" / "tutorial.html").exists()


def tutorial_code():
    text = (DOCS / "tutorial.md").read_text(encoding="utf-8")
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


def test_tutorial_runs(tmp_path):
    pytest.importorskip("freud")
    pytest.importorskip("gsd")
    blocks = tutorial_code()
    assert len(blocks) >= 5
    script = tmp_path / "tutorial.py"
    script.write_text("\n".join(blocks), encoding="utf-8")
    p = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                       cwd=tmp_path, env=_env(), timeout=600)
    assert p.returncode == 0, p.stderr[-4000:]
    assert p.stdout.startswith("time[time],collisions[1]")
    for name in ("equilibrated.gsd", "run.gsd", "thermo.csv", "final.png"):
        assert (tmp_path / name).stat().st_size > 0, name
