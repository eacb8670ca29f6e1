"""The README's main command: the sheet task end to end, its timeline and its chart.

It runs the demo's own command with the sheet scene and the shipped alpha 4.5 profile, their
times shortened (the suckers reach the sheet after 0.5 s, shorter arm motions) through the
demo's --scene and --profile: the same nodes, wrap pressure and chart in a third of the time.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import checkout_env
from task_graph import fast_profile, scene_file

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_demo_runs_the_sheet_task_and_draws_the_chart(tmp_path: Path) -> None:
    out = tmp_path / "sheet.png"
    scene = scene_file(tmp_path, "sheet", contact_delay_s=0.5)
    demo = ["--scene", scene, "--profile", fast_profile(tmp_path), "--out", str(out)]
    result = subprocess.run(
        [sys.executable, "-m", "octogripper_ros.nodes.demo", *demo],
        env=checkout_env(),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    timeline = result.stdout[result.stdout.index("phase timeline") :]
    order = [line.split()[-1] for line in timeline.splitlines()[1:] if " - " in line]
    assert order[order.index("attach") : order.index("transport") + 1] == [
        "attach",
        "lift",
        "wrap",
        "transport",
    ]
    assert order[-1] == "idle"
    found = re.search(r"peak inflation ([\d.]+) kPa", result.stdout)
    assert found is not None, result.stdout
    peak = float(found.group(1))
    assert 240.0 <= peak <= 250.0  # it wrapped at 250 kPa and never passed the envelope
    assert out.read_bytes()[:4] == b"\x89PNG"
