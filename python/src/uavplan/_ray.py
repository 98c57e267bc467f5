"""``uavplan.montecarlo(..., engine="ray")``: a batch's seeds in contiguous chunks, each a Ray
task, merged in seed order by the library's own merge (``uavplan merge``).

Ray is imported here only, so ``import uavplan`` does not need it.
"""

from __future__ import annotations

import json
import time
from typing import Any, Dict, Optional

from . import _native
from ._errors import ArgumentError

#: A chunk holds at most this many variants by default, so that a task of a large batch
#: stays short enough to retry.
CHUNK_VARIANTS = 5000


def _run_chunk(scenario: Any, runs: int, seed: int, method: str, threat_motion: str, index: int, count: int, threads: int) -> str:
    """One Ray task: chunk ``index`` of ``count`` of the batch, as the JSON text of its file
    (the file ``uavplan montecarlo --shard index/count --json`` writes)."""
    return str(
        _native.montecarlo(scenario._inner, runs, seed, method, threat_motion, shard=(index, count), threads=threads)
    )


def default_chunks(runs: int, cpus: int, threads: int) -> int:
    """Chunks for a batch of ``runs`` on ``cpus`` CPUs, ``threads`` a task: two per task
    slot (so that a slow chunk does not leave a slot idle at the end), more for batches over
    :data:`CHUNK_VARIANTS` variants a chunk, never more than ``runs``."""
    slots = max(1, cpus // threads)
    return max(1, min(runs, max(2 * slots, -(-runs // CHUNK_VARIANTS))))


def montecarlo(
    scenario: Any,
    runs: int,
    seed: int,
    method: str,
    threat_motion: str,
    chunks: Optional[int] = None,
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """The batch on Ray; see :func:`uavplan.montecarlo`. Each task runs on ``threads`` CPUs
    (default 1) with that many planning threads."""
    try:
        import ray
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("engine=\"ray\" needs Ray: pip install ray") from e
    # the arguments are checked here, before any task starts (the chunk count after runs)
    _native.montecarlo_check(runs, seed, method, threat_motion)
    threads = 1 if threads is None else threads
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise ArgumentError(f"threads: must be an integer ≥ 1, got {threads!r}", [("threads", f"must be an integer ≥ 1, got {threads!r}")])
    if not ray.is_initialized():
        ray.init()
    if chunks is None:
        chunks = default_chunks(runs, int(ray.cluster_resources().get("CPU", 1)), threads)
    if isinstance(chunks, bool) or not isinstance(chunks, int) or not 1 <= chunks <= runs:
        raise ArgumentError(
            f"chunks: must be an integer in [1, {runs}] (the runs), got {chunks!r}",
            [("chunks", f"must be an integer in [1, {runs}] (the runs), got {chunks!r}")],
        )
    task = ray.remote(num_cpus=threads)(_run_chunk)
    started = time.perf_counter()
    shared = ray.put(scenario)
    pending = [task.remote(shared, runs, seed, method, threat_motion, i, chunks, threads) for i in range(1, chunks + 1)]
    texts = ray.get(pending)
    wall_s = time.perf_counter() - started
    parts = [(f"chunk {i}/{chunks}", t) for i, t in enumerate(texts, start=1)]
    return json.loads(_native.merge(parts, wall_time_s=wall_s))  # type: ignore[no-any-return]
