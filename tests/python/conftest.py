"""Shared paths for the pytest suites (ctest sets the environment; see CMakeLists.txt)."""
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("TRACKBENCH_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
EXE = os.environ.get("TRACKBENCH_EXE", str(SOURCE_DIR / "build" / "apps" / "trackbench"))
FIXTURES = pathlib.Path(__file__).resolve().parent / "fixtures"
CIRCLE_POLAR = SOURCE_DIR / "scenarios" / "paper" / "circle_polar.yaml"
PY_POLAR = SOURCE_DIR / "examples" / "python" / "polar.py"


# What the programs this suite starts get: this interpreter's environment less LD_PRELOAD, which a
# sanitized build sets for python3 alone (the module's ASan runtime); a program linked with its own
# ASan runtime refuses to start with a second one preloaded.
CHILD_ENV = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}


def cli(*args, cwd=None):
    """Runs the trackbench program; returns the CompletedProcess (text)."""
    return subprocess.run([EXE, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=300,
                          env=CHILD_ENV)


@pytest.fixture
def write_scenario(tmp_path):
    def write(text, name="scenario.yaml"):
        path = tmp_path / name
        path.write_text(text)
        return path

    return write
