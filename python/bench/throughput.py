"""Throughput of one Monte Carlo batch on this machine by every path: the command line,
``engine="local"``, ``engine="ray"`` on a local Ray instance, and the command line's shards
merged (run side by side, and one after the other).

    python python/bench/throughput.py [--runs 1000] [--scenario dynamic-1] [--seed 7]
                                      [--repeat 2] [--bin target/release/uavplan]
                                      [--paths cli,shards,shards-in-turn,ray]

Each path uses every core: the command line and ``engine="local"`` on all of them, Ray as
``ray.init(num_cpus=CORES)`` with one single-threaded task a CPU, and the shards as CORES
processes of one thread each (``RAYON_NUM_THREADS=1 uavplan montecarlo --shard I/CORES``)
then ``uavplan merge``, or two shards one after the other on every core (as two nodes of a
cluster would run them, added up). Times are wall times around each call (for the command
line around the processes). Ray's start (``ray.init``) is timed on its own; the first batch on Ray also pays
for starting its worker processes. Every path's variants and summary are checked equal to
the command line's. Needs the package and Ray installed.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import uavplan


def wall(f):
    started = time.perf_counter()
    out = f()
    return time.perf_counter() - started, out


def without_timing(doc):
    return {k: v for k, v in doc.items() if k != "timing"}


def main() -> None:
    repo = Path(__file__).resolve().parents[2]
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--runs", type=int, default=1000)
    p.add_argument("--scenario", default="dynamic-1")
    p.add_argument("--seed", type=int, default=7)
    p.add_argument("--repeat", type=int, default=2)
    p.add_argument("--bin", default=os.environ.get("UAVPLAN_BIN", repo / "target" / "release" / "uavplan"))
    p.add_argument("--paths", default="cli,shards,shards-in-turn,ray",
                   help="which besides engine=local, of cli, shards, shards-in-turn, ray")
    a = p.parse_args()
    a.paths = a.paths.split(",")
    cores = os.cpu_count() or 1
    sc = uavplan.Scenario.preset(a.scenario)
    work = Path(tempfile.mkdtemp(prefix="uavplan-throughput-"))
    batch = ["montecarlo", a.scenario, "--runs", str(a.runs), "--seed", str(a.seed), "--quiet"]
    times: dict[str, list[float]] = {}
    reference = None

    def record(name, seconds, doc):
        nonlocal reference
        times.setdefault(name, []).append(seconds)
        if reference is None:
            reference = without_timing(doc)
        assert without_timing(doc) == reference, f"{name}: not the command line's batch"
        print(f"  {name:<24} {seconds:8.2f} s", flush=True)

    def cli():
        out = work / "cli.json"
        subprocess.run([str(a.bin), *batch, "--json", str(out)], check=True, capture_output=True)
        return json.loads(out.read_text())

    def merged(parts):
        out = work / "merged.json"
        subprocess.run([str(a.bin), "merge", *map(str, parts), "--json", str(out)], check=True, capture_output=True)
        return json.loads(out.read_text())

    def shards_side_by_side():
        env = dict(os.environ, RAYON_NUM_THREADS="1")
        parts = [work / f"part-{i}.json" for i in range(1, cores + 1)]
        procs = [
            subprocess.Popen([str(a.bin), *batch, "--shard", f"{i}/{cores}", "--json", str(part)], env=env,
                             stdout=subprocess.DEVNULL)
            for i, part in enumerate(parts, start=1)
        ]
        if any(proc.wait() != 0 for proc in procs):
            raise SystemExit("a shard failed")
        return merged(parts)

    def shards_in_turn():
        parts = [work / f"part-{i}.json" for i in (1, 2)]
        for i, part in enumerate(parts, start=1):
            subprocess.run([str(a.bin), *batch, "--shard", f"{i}/2", "--json", str(part)], check=True,
                           stdout=subprocess.DEVNULL)
        return merged(parts)

    import ray

    print(f"{a.runs} runs of {a.scenario}, seed {a.seed}, on {cores} cores")
    for k in range(a.repeat):
        print(f"round {k + 1}")
        if "cli" in a.paths:
            record("command line", *wall(cli))
        record("engine=local", *wall(lambda: uavplan.montecarlo(sc, runs=a.runs, seed=a.seed)))
        if "shards" in a.paths:
            record(f"{cores} shards side by side + merge", *wall(shards_side_by_side))
        if "shards-in-turn" in a.paths:
            record("2 shards in turn + merge", *wall(shards_in_turn))
        if "ray" not in a.paths:
            continue
        if k == 0:
            os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
            t_init, _ = wall(lambda: ray.init(num_cpus=cores, include_dashboard=False, log_to_driver=False))
            times["ray.init"] = [t_init]
            print(f"  {'ray.init':<24} {t_init:8.2f} s", flush=True)
            record("engine=ray, first batch", *wall(lambda: uavplan.montecarlo(sc, runs=a.runs, seed=a.seed, engine="ray")))
        else:
            record("engine=ray", *wall(lambda: uavplan.montecarlo(sc, runs=a.runs, seed=a.seed, engine="ray")))
    if ray.is_initialized():
        ray.shutdown()

    base = statistics.median(times["engine=local"])
    print(f"\nmedians, against engine=local ({base:.2f} s):")
    print("| path | wall s | runs/s | against local |\n|---|---:|---:|---:|")
    for name, ts in times.items():
        m = statistics.median(ts)
        if name == "ray.init":
            print(f"| {name} (once) | {m:.2f} | | |")
        else:
            print(f"| {name} | {m:.2f} | {a.runs / m:.2f} | {100 * (m / base - 1):+.1f} % |")
    if "ray.init" not in times:
        return
    cold = times["ray.init"][0] + times["engine=ray, first batch"][0]
    print(f"| engine=ray with its start (ray.init + first batch) | {cold:.2f} | {a.runs / cold:.2f} | "
          f"{100 * (cold / base - 1):+.1f} % |")


if __name__ == "__main__":
    main()
