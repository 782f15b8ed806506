"""The package's examples run (short settings)."""

import pathlib
import subprocess
import sys

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def test_tune_a_controller_finds_a_controller_that_succeeds():
    out = subprocess.run(
        [sys.executable, str(EXAMPLES / "tune_a_controller.py"), "--generations", "3"],
        capture_output=True, text=True, timeout=120, check=True,
    ).stdout
    assert "stopped early by their bound" in out
    steps = int(out.rsplit("success in ", 1)[1].split()[0])
    assert steps <= 10, out
