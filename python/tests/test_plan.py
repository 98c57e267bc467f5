"""uavplan.plan, compare and the result: the CLI's result file byte for byte, the samples as
NumPy arrays, the GIL released while planning."""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import uavplan

from conftest import SCENARIOS, run_cli, without_timing_text


@pytest.mark.parametrize(
    "preset, method, seed, motion, sample_s",
    [
        ("static-1", "through-out", None, "constant", 1.0),
        ("dynamic-1", "through-out", 4, "random", 2.0),
        ("static-2", "cross-gaps", 0, "constant", 0.5),
        ("mixed-1", "through-out", 3, "random", 1.0),
        # a static method among moving threats: a result that fails the check (exit 3)
        ("mixed-1", "detour", 3, "random", 1.0),
        ("ridge-pass", "through-out", 0, "constant", 1.0),
    ],
)
def test_to_json_is_the_file_the_cli_writes(cli, tmp_path, preset, method, seed, motion, sample_s):
    out = tmp_path / "cli.json"
    args = ["plan", preset, "--method", method, "--threat-motion", motion, "--sample-s", str(sample_s)]
    if seed is not None:
        args += ["--seed", str(seed)]
    done = run_cli(cli, *args, "--out", str(out), cwd=tmp_path)
    # 3: the result is written but fails the tool's own check
    assert done.returncode in (0, 3), done.stderr
    res = uavplan.plan(uavplan.Scenario.preset(preset), method=method, seed=seed, threat_motion=motion, sample_s=sample_s)
    # the same text, wall times aside
    assert without_timing_text(res.to_json()) == without_timing_text(out.read_text())
    cli_doc = json.loads(out.read_text())
    assert res.reached_goal is cli_doc["reached_goal"]
    assert res.metrics == cli_doc["metrics"]
    assert (res.method, res.scenario, res.seed) == (method, preset, seed or 0)
    # the tool's own check, as the CLI ran it
    assert res.passed is (done.returncode == 0)
    if not res.passed:
        assert f"the first: {res.violations[0]}" in done.stderr
        assert f"{len(res.violations)} violation(s)" in done.stderr


def test_a_scenario_file_with_a_dem_plans_as_the_cli_plans_it(cli, tmp_path):
    path = SCENARIOS / "ridge-pass.toml"
    out = tmp_path / "cli.json"
    done = run_cli(cli, "plan", str(path), "--out", str(out), cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    sc = uavplan.Scenario.load(path)
    assert sc == uavplan.Scenario.preset("ridge-pass")
    assert without_timing_text(uavplan.plan(sc).to_json()) == without_timing_text(out.read_text())


def test_samples_are_arrays_of_every_sample_key():
    res = uavplan.plan(uavplan.Scenario.preset("static-1"), sample_s=2.0)
    samples = json.loads(res.to_json())["samples"]
    keys = {k for s in samples for k in s}
    assert set(res.samples) == keys >= {"t_s", "x_km", "y_km", "speed_kmh", "heading_deg"}
    for k, column in res.samples.items():
        assert isinstance(column, np.ndarray) and column.dtype == np.float64
        assert column.tolist() == [s[k] for s in samples], k
    t = res.samples["t_s"]
    assert t[0] == 0.0 and np.all(np.diff(t[:-1]) == pytest.approx(2.0))
    # the path starts at the start and ends in the arrival circle (100, 100) km, r 10 km
    assert (res.samples["x_km"][0], res.samples["y_km"][0]) == (0.0, 0.0)
    end = np.hypot(res.samples["x_km"][-1] - 100.0, res.samples["y_km"][-1] - 100.0)
    assert end <= 10.0
    assert 100.0 <= res.samples["speed_kmh"].min() and res.samples["speed_kmh"].max() <= 150.0


def test_samples_in_three_dimensions_have_altitude_and_ground():
    res = uavplan.plan(uavplan.Scenario.preset("ridge-pass"))
    s = res.samples
    assert {"altitude_m", "ground_m", "lat_deg", "lon_deg"} <= set(s)
    assert len(s["altitude_m"]) == len(s["t_s"]) and not np.isnan(s["ground_m"]).any()
    # flown above the ground
    assert np.all(s["altitude_m"] > s["ground_m"])


def test_compare_plans_every_method_of_the_cli_compare():
    results = uavplan.compare(uavplan.Scenario.preset("static-1"))
    assert list(results) == ["through-out", "cross-gaps", "detour"]
    for method, r in results.items():
        assert r.method == method and r.passed is True and r.violations == []
    # on the paper's scene only Through-out reaches the covered arrival circle
    assert [r.reached_goal for r in results.values()] == [True, False, False]


@pytest.mark.parametrize(
    "call",
    [
        pytest.param(lambda sc: uavplan.plan(sc), id="plan"),
        pytest.param(lambda sc: uavplan.compare(sc), id="compare"),
        pytest.param(lambda sc: uavplan.montecarlo(sc, runs=2, threads=1), id="montecarlo"),
    ],
)
def test_the_gil_is_released_while_planning(call):
    """A Python thread keeps running while this one plans: with the GIL held it could not
    record a single tick inside a call."""
    sc = uavplan.Scenario.preset("dynamic-1")
    period = 0.002
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(period)

    thread = threading.Thread(target=ticker)
    thread.start()
    time.sleep(0.05)
    windows = []
    try:
        while sum(e - s for s, e in windows) < 0.5:
            started = time.perf_counter()
            call(sc)
            windows.append((started, time.perf_counter()))
    finally:
        stop.set()
        thread.join()
    inside = sum(any(s < t < e for s, e in windows) for t in ticks)
    busy = sum(e - s for s, e in windows)
    # a quarter of the ticks a free thread records, allowing for a loaded machine
    assert inside >= 0.25 * busy / period, (inside, busy, len(windows))


def test_results_read_back_and_say_they_were_not_planned_here(tmp_path):
    res = uavplan.plan(uavplan.Scenario.preset("static-2"))
    path = tmp_path / "r.json"
    res.save(path)
    for back in (uavplan.Result.load(path), uavplan.Result.from_json(res.to_json()), uavplan.Result.from_dict(res.to_dict())):
        assert back.to_json() == res.to_json()
        assert back.passed is None and res.passed is True
