"""Bad input raises the package's exceptions with the field at fault and the problem, never a
panic."""

from __future__ import annotations

import copy
import math
import pickle

import pytest

import uavplan


@pytest.fixture(scope="module")
def static1_dict():
    return uavplan.Scenario.preset("static-1").to_dict()


def test_a_dict_round_trips(static1_dict):
    assert uavplan.Scenario.from_dict(static1_dict) == uavplan.Scenario.preset("static-1")


def test_a_bad_value_names_its_field(static1_dict):
    d = copy.deepcopy(static1_dict)
    d["threats"][3]["radius_km"] = -5
    with pytest.raises(uavplan.ScenarioError) as e:
        uavplan.Scenario.from_dict(d)
    assert isinstance(e.value, ValueError)
    assert e.value.field == "threats[3].radius_km"
    assert e.value.problem == "must be > 0, got -5"
    assert "threats[3].radius_km: must be > 0, got -5" in str(e.value)


def test_every_bad_value_is_listed(static1_dict):
    d = copy.deepcopy(static1_dict)
    d["threats"][0]["radius_km"] = 0
    d["vehicle"]["max_bank_deg"] = 120
    with pytest.raises(uavplan.ScenarioError) as e:
        uavplan.Scenario.from_dict(d)
    fields = [p.field for p in e.value.problems]
    assert "threats[0].radius_km" in fields and "vehicle.max_bank_deg" in fields, e.value.problems


def test_a_wrong_type_or_unknown_field_names_its_path(static1_dict):
    d = copy.deepcopy(static1_dict)
    d["goal"]["radius_km"] = "ten"
    with pytest.raises(uavplan.ScenarioError) as e:
        uavplan.Scenario.from_dict(d)
    assert e.value.field == "goal.radius_km"
    d = copy.deepcopy(static1_dict)
    d["threats"][1]["colour"] = "red"
    with pytest.raises(uavplan.ScenarioError) as e:
        uavplan.Scenario.from_dict(d)
    assert e.value.field is not None and e.value.field.startswith("threats[1]")
    assert "colour" in e.value.problem


def test_a_non_finite_number_names_its_field(static1_dict):
    d = copy.deepcopy(static1_dict)
    d["start"]["speed_kmh"] = math.nan
    with pytest.raises(uavplan.ScenarioError) as e:
        uavplan.Scenario.from_dict(d)
    assert e.value.field == "start.speed_kmh"
    with pytest.raises(uavplan.ScenarioError):
        uavplan.Scenario.from_dict(["not", "a", "dict"])  # type: ignore[arg-type]


def test_unknown_presets_and_missing_files(tmp_path):
    with pytest.raises(uavplan.ScenarioError) as e:
        uavplan.Scenario.preset("static-9")
    assert "static-9" in str(e.value) and "static-1" in str(e.value)
    with pytest.raises(uavplan.ScenarioError) as e:
        uavplan.Scenario.load(tmp_path / "none.toml")
    assert "none.toml" in str(e.value)
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[area\n')
    with pytest.raises(uavplan.ScenarioError) as e:
        uavplan.Scenario.load(bad)
    assert "TOML" in str(e.value) and "line 2" in str(e.value)


@pytest.mark.parametrize(
    "kwargs, field, says",
    [
        ({"method": "a-star"}, "method", "unknown method `a-star`"),
        ({"threat_motion": "wild"}, "threat_motion", '"constant" or "random"'),
        ({"seed": -1}, "seed", "must be an integer in [0, 18446744073709551615], got -1"),
        ({"seed": 1.5}, "seed", "got 1.5"),
        ({"sample_s": 0}, "sample_s", "must be > 0"),
        ({"sample_s": 9.0}, "sample_s", "(0, 5]"),
        ({"sample_s": "1"}, "sample_s", "expected a number"),
    ],
)
def test_bad_plan_arguments_name_the_argument(kwargs, field, says):
    with pytest.raises(uavplan.ArgumentError) as e:
        uavplan.plan(uavplan.Scenario.preset("static-1"), **kwargs)
    assert isinstance(e.value, ValueError)
    assert e.value.field == field and says in e.value.problem, e.value.problem


@pytest.mark.parametrize(
    "kwargs, field, says",
    [
        ({"runs": 0}, "runs", "must be an integer in [1, 1000000], got 0"),
        ({"runs": 10**12}, "runs", "got 1000000000000"),
        ({"runs": True}, "runs", "got True"),
        ({"seed": -3}, "seed", "got -3"),
        ({"method": "x"}, "method", "unknown method"),
        ({"engine": "spark"}, "engine", "\"local\" or \"ray\""),
        ({"runs": 3, "shard": (4, 3)}, "shard", "got 4"),
        ({"runs": 3, "shard": (1, 5)}, "shard", "must be an integer in [1, 3], got 5"),
        ({"threads": 0}, "threads", "got 0"),
        ({"chunks": 2}, "chunks", "only for engine=\"ray\""),
    ],
)
def test_bad_montecarlo_arguments_name_the_argument(kwargs, field, says):
    with pytest.raises(uavplan.ArgumentError) as e:
        uavplan.montecarlo(uavplan.Scenario.preset("static-1"), **kwargs)
    assert e.value.field == field and says in e.value.problem, e.value.problem


def test_a_scenario_must_be_a_scenario():
    with pytest.raises(uavplan.ArgumentError) as e:
        uavplan.plan("static-1")  # type: ignore[arg-type]
    assert e.value.field == "scenario"


def test_errors_pickle_with_their_fields(static1_dict):
    d = copy.deepcopy(static1_dict)
    d["threats"][3]["radius_km"] = -5
    with pytest.raises(uavplan.ScenarioError) as e:
        uavplan.Scenario.from_dict(d)
    back = pickle.loads(pickle.dumps(e.value))
    assert type(back) is uavplan.ScenarioError
    assert back.problems == e.value.problems and str(back) == str(e.value)
