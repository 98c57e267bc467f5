"""The notebook-style example runs, plots and compares the two methods."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "plan_and_compare.py"


def test_the_example_plans_plots_and_compares(tmp_path):
    if os.environ.get("UAVPLAN_REQUIRE_PYTHON") != "1":
        pytest.importorskip("matplotlib", reason="matplotlib is not installed")
    done = subprocess.run([sys.executable, str(EXAMPLE), str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    rows = {line.split()[0]: line.split() for line in lines if line.split()[:1] in (["through-out"], ["cross-gaps"])}
    # Through-out arrives, Cross Gaps cannot without entering a threat; both pass the checker
    assert rows["through-out"][1] == "True" and rows["cross-gaps"][1] == "False"
    assert rows["through-out"][-1] == "True" and rows["cross-gaps"][-1] == "True"
    png = tmp_path / "plan_and_compare.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
