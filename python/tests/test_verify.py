"""uavplan.verify: the checker `uavplan verify` runs, on good and on forged results."""

from __future__ import annotations

import json

import pytest

import uavplan

from conftest import run_cli


@pytest.fixture(scope="module")
def static1():
    sc = uavplan.Scenario.preset("static-1")
    return sc, uavplan.plan(sc)


def test_a_planned_result_passes_every_check(static1):
    sc, res = static1
    v = uavplan.verify(sc, res)
    assert v.ok and bool(v) and v.violations == []
    assert v.measured["arrived"] is True
    # measured from the samples by the checker, within the sampling's chord error
    assert v.measured["length_km"] == pytest.approx(res.metrics["length_km"], rel=1e-3)
    assert v.measured["exposure_km"] == pytest.approx(res.metrics["exposure_km"], rel=1e-2, abs=0.05)


def test_a_forged_result_fails_as_the_cli_says(static1, cli, tmp_path):
    sc, res = static1
    forged = res.to_dict()
    # the path teleported 30 km sideways for one sample, and less exposure claimed
    mid = len(forged["samples"]) // 2
    forged["samples"][mid]["x_km"] += 30.0
    forged["metrics"]["exposure_km"] = 0.0
    v = uavplan.verify(sc, forged)
    assert not v.ok and not bool(v)
    assert len(v.violations) >= 2
    assert all(isinstance(x, uavplan.Violation) for x in v.violations)
    assert any(x.t_s == forged["samples"][mid]["t_s"] for x in v.violations), v.violations
    # the CLI's checker finds the same violations
    path = tmp_path / "forged.json"
    path.write_text(json.dumps(forged))
    done = run_cli(cli, "verify", "static-1", str(path), cwd=tmp_path)
    assert done.returncode == 1, done.stdout + done.stderr
    for x in v.violations:
        assert f"VIOLATION {x}" in done.stdout
    # the same verdict from the file, its text and a Result
    for given in (path, str(path), json.dumps(forged), uavplan.Result.from_dict(forged)):
        assert uavplan.verify(sc, given).violations == v.violations


def test_a_result_for_another_scenario_fails(static1):
    _, res = static1
    v = uavplan.verify(uavplan.Scenario.preset("static-2"), res)
    assert not v.ok


def test_a_result_not_in_the_format_is_a_result_error(static1):
    sc, res = static1
    d = res.to_dict()
    d["samples"][2]["x_km"] = "east"
    with pytest.raises(uavplan.ResultError) as e:
        uavplan.verify(sc, d)
    assert e.value.field == "samples[2].x_km"
    assert isinstance(e.value, ValueError)
    d = res.to_dict()
    d["format_version"] = 99
    with pytest.raises(uavplan.ResultError) as e:
        uavplan.Result.from_dict(d)
    assert e.value.field == "format_version" and "99" in e.value.problem
