"""uavplan.montecarlo: the dict of the CLI's `montecarlo --json` file, shards that merge into
it, and the Ray engine giving the local engine's variants and summary."""

from __future__ import annotations

import json
import pickle

import pytest

import uavplan

from conftest import SCENARIOS, run_cli, without_timing


def quantile(values, q):
    """Nearest rank, as docs/formats.md defines it."""
    v = sorted(values)
    return v[min(len(v) - 1, round(q * (len(v) - 1)))]


@pytest.fixture(scope="module")
def dynamic1():
    return uavplan.Scenario.preset("dynamic-1")


@pytest.fixture(scope="module")
def local(dynamic1):
    return uavplan.montecarlo(dynamic1, runs=12, seed=5, threat_motion="random")


def test_the_dict_is_the_cli_file(local, cli, tmp_path):
    out = tmp_path / "mc.json"
    done = run_cli(cli, "montecarlo", "dynamic-1", "--runs", "12", "--seed", "5", "--quiet", "--json", str(out), cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    from_cli = json.loads(out.read_text())
    assert without_timing(local) == without_timing(from_cli)
    assert list(local) == list(from_cli)
    assert set(local["timing"]) == set(from_cli["timing"])


def test_the_summary_is_that_of_the_variants(local):
    v = local["variants"]
    s = local["summary"]
    assert [x["seed"] for x in v] == list(range(5, 17))
    assert s["collision_rate"] == sum(x["collisions"] > 0 for x in v) / len(v)
    assert s["arrival_rate"] == sum(x["reached_goal"] for x in v) / len(v)
    seps = [x["min_separation_m"] / 1000 for x in v]
    assert s["min_separation_km"] == [quantile(seps, q) for q in (0, 0.05, 0.5, 0.95)]
    flights = [x["flight_time_s"] for x in v]
    assert s["flight_time_s"] == [quantile(flights, q) for q in (0.05, 0.5, 0.95, 1)]
    extra = [x["extra_time_s"] for x in v if x["encounter"]]
    assert s["encounters"] == len(extra) > 0
    assert s["extra_time_on_encounters_s_median"] == quantile(extra, 0.5)
    extra_km = [x["extra_length_m"] / 1000 for x in v if x["encounter"]]
    assert s["extra_length_on_encounters_km"] == [quantile(extra_km, q) for q in (0.5, 0.9, 1)]
    assert s["loops"] == sum(x["loops"] for x in v)
    assert s["runs_with_loops"] == sum(x["loops"] > 0 for x in v)
    assert s["reference_flight_time_s"] == local["reference_flight_time_s"]
    assert len(local["timing"]["planning_time_s"]) == 12


def test_shards_merge_into_the_whole_batch(local, dynamic1):
    parts = [uavplan.montecarlo(dynamic1, runs=12, seed=5, shard=(i, 3)) for i in (2, 3, 1)]
    assert [p["shard"]["index"] for p in parts] == [2, 3, 1]
    assert sorted(x["seed"] for p in parts for x in p["variants"]) == list(range(5, 17))
    merged = uavplan.merge(parts)
    assert without_timing(merged) == without_timing(local)
    with pytest.raises(uavplan.MergeError) as e:
        uavplan.merge(parts[:2])
    assert "shard 1/3 missing" in str(e.value)


def test_one_thread_gives_the_same_batch(local, dynamic1):
    one = uavplan.montecarlo(dynamic1, runs=12, seed=5, threads=1)
    assert without_timing(one) == without_timing(local)


def test_scenarios_pickle_as_what_they_were_made_from(tmp_path):
    made = [
        uavplan.Scenario.preset("dynamic-1"),
        uavplan.Scenario.load(SCENARIOS / "ridge-pass.toml"),
        uavplan.Scenario.from_dict(uavplan.Scenario.preset("mixed-1").to_dict()),
    ]
    for sc in made:
        back = pickle.loads(pickle.dumps(sc))
        assert back == sc and back.name == sc.name


def test_ray_gives_the_local_variants_and_summary(ray_local, local, dynamic1):
    for chunks in (None, 5, 12):
        on_ray = uavplan.montecarlo(dynamic1, runs=12, seed=5, threat_motion="random", engine="ray", chunks=chunks)
        assert on_ray["variants"] == local["variants"], chunks
        assert on_ray["summary"] == local["summary"], chunks
        assert without_timing(on_ray) == without_timing(local), chunks
        assert len(on_ray["timing"]["planning_time_s"]) == 12


def test_ray_on_a_scenario_file_with_a_dem(ray_local):
    sc = uavplan.Scenario.load(SCENARIOS / "ridge-pass.toml")
    local = uavplan.montecarlo(sc, runs=4, seed=1, threat_motion="constant")
    on_ray = uavplan.montecarlo(sc, runs=4, seed=1, threat_motion="constant", engine="ray", chunks=2)
    assert without_timing(on_ray) == without_timing(local)


def test_ray_refuses_bad_arguments_before_starting_tasks(ray_local, dynamic1):
    for kwargs, field in [({"runs": 0}, "runs"), ({"runs": 4, "chunks": 5}, "chunks"), ({"shard": (1, 2)}, "shard")]:
        with pytest.raises(uavplan.ArgumentError) as e:
            uavplan.montecarlo(dynamic1, engine="ray", **kwargs)
        assert e.value.field == field
