"""Shared fixtures: the command-line tool to compare with, and a local Ray instance."""

from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path
from typing import Any, Dict

import pytest

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `uavplan` binary: $UAVPLAN_BIN, else the repository's release build."""
    path = Path(os.environ.get("UAVPLAN_BIN") or REPO / "target" / "release" / "uavplan")
    if not path.is_file():
        pytest.fail(f"no uavplan binary at {path}: build it (cargo build --release) or set UAVPLAN_BIN")
    return path


def run_cli(cli: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(cli), *args], cwd=cwd, capture_output=True, text=True, timeout=600)


# the fields of a result file that are wall times, and so differ between two runs
TIMING = re.compile(r'"(planning_time_ms|solve_time_ms)": [-0-9.e+]+')


def without_timing_text(text: str) -> str:
    """A result's JSON text with its wall times blanked."""
    return TIMING.sub(lambda m: f'"{m.group(1)}": 0', text)


def without_timing(doc: Dict[str, Any]) -> Dict[str, Any]:
    """A Monte Carlo file's dict without its `timing`."""
    return {k: v for k, v in doc.items() if k != "timing"}


@pytest.fixture(scope="session")
def ray_local():
    """A local Ray instance of two CPUs on the loopback interface, for the whole session."""
    if os.environ.get("UAVPLAN_REQUIRE_PYTHON") == "1":
        import ray  # must be there
    else:
        ray = pytest.importorskip("ray", reason="Ray is not installed (pip install ray)")
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    ray.init(num_cpus=2, include_dashboard=False, _node_ip_address="127.0.0.1", log_to_driver=False)
    yield ray
    ray.shutdown()
