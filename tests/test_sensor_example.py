"""scripts/sensor_in_your_diagram.py, run as a user runs it: the measured force beside the
plant's, and its Meshcat replay with the taxels."""

import base64
import os
import re
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parent.parent / "scripts" / "sensor_in_your_diagram.py"


def _run(*args):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(SCRIPT.parent.parent)] + os.environ.get("PYTHONPATH", "").split(os.pathsep)))
    result = subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True,
                            text=True, env=env, timeout=300)
    assert result.returncode == 0, result.stderr
    return result.stdout


def test_the_example_prints_the_measured_and_the_true_force(tmp_path):
    html = tmp_path / "replay.html"
    out = _run("--html", str(html))
    measured = float(re.search(r"\(force_S\): .* \|f\| = ([\d.]+) N", out).group(1))
    true = float(re.search(r"\(true_wrench\): .* \|f\| = ([\d.]+) N", out).group(1))
    assert true == 1.196
    assert abs(measured - true) < 0.01 * true
    commands = [base64.b64decode(blob) for blob in re.findall(
        r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html.read_text())]
    animation = b"".join(c for c in commands if b"set_animation" in c)
    assert b"/drake/tactile/fingertip_tactile_sensor/force_0" in animation
