"""Threat-aware path planning for fixed-wing UAVs, from Python.

The Rust library ``uavplan`` behind the command-line tool, with the same results::

    import uavplan

    sc = uavplan.Scenario.preset("static-1")      # or Scenario.load(path), Scenario.from_dict(d)
    res = uavplan.plan(sc, method="through-out")
    res.reached_goal, res.metrics["length_km"]
    res.samples["x_km"]                           # NumPy arrays, one per sample key
    res.to_json()                                 # the JSON `uavplan plan --out` writes
    uavplan.verify(sc, res).ok                    # the independent checker
    mc = uavplan.montecarlo(sc, runs=1000, seed=7, engine="local")   # or engine="ray"

Planning and Monte Carlo batches release the GIL. Errors are exceptions carrying the field
at fault and the problem (:class:`ScenarioError`, :class:`ArgumentError`, …).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._errors import (
    ArgumentError,
    CheckError,
    FieldProblem,
    MergeError,
    ResultError,
    ScenarioError,
    UavplanError,
)

__version__: str = _native.VERSION

__all__ = [
    "ArgumentError",
    "CheckError",
    "FieldProblem",
    "MAX_RUNS",
    "METHODS",
    "MergeError",
    "Result",
    "ResultError",
    "Scenario",
    "ScenarioError",
    "UavplanError",
    "Verification",
    "Violation",
    "compare",
    "merge",
    "montecarlo",
    "plan",
    "verify",
]

#: Most variants of a Monte Carlo batch.
MAX_RUNS: int = _native.MAX_RUNS

#: The planning methods, by the names the command line takes.
METHODS: Tuple[str, ...] = ("through-out", "cross-gaps", "detour", "greedy-vo")

PathLike = Union[str, "os.PathLike[str]"]


def _first_non_finite(value: Any, path: str = "") -> Optional[str]:
    """Path of the first float in ``value`` that JSON cannot hold (NaN, ±inf)."""
    if isinstance(value, float) and not math.isfinite(value):
        return path or "."
    if isinstance(value, Mapping):
        for k, v in value.items():
            found = _first_non_finite(v, f"{path}.{k}" if path else str(k))
            if found:
                return found
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            found = _first_non_finite(v, f"{path}[{i}]")
            if found:
                return found
    return None


class Scenario:
    """A validated scenario: a preset, a file, or a dict in the file format
    (``docs/formats.md``).

    Scenarios pickle (for Ray and multiprocessing) as what they were made from: a preset's
    name, or the text of the file or dict, with the directory a DEM it names is read from
    (which must then exist where it is unpickled).
    """

    __slots__ = ("_inner", "_recipe")

    _inner: Any
    _recipe: Tuple[Any, ...]

    def __init__(self) -> None:
        raise TypeError("make a Scenario with Scenario.preset(name), Scenario.load(path) or Scenario.from_dict(d)")

    @classmethod
    def _make(cls, inner: Any, recipe: Tuple[Any, ...]) -> "Scenario":
        obj = object.__new__(cls)
        obj._inner = inner
        obj._recipe = recipe
        return obj

    @staticmethod
    def presets() -> List[str]:
        """Names of the built-in scenarios (``uavplan scenarios``)."""
        return list(_native.preset_names())

    @classmethod
    def preset(cls, name: str) -> "Scenario":
        """A built-in scenario, e.g. ``"static-1"``; :class:`ScenarioError` for an unknown
        name."""
        return cls._make(_native.preset(name), ("preset", name))

    @classmethod
    def load(cls, path: PathLike) -> "Scenario":
        """A scenario file (``.json`` or ``.toml``, else by its content), read as
        ``uavplan plan FILE`` reads it: a DEM it names is read relative to the file."""
        text, fmt, directory = _native.read_scenario_text(os.fspath(path))
        directory = os.path.abspath(os.fspath(directory))
        return cls._make(_native.scenario_from_text(text, fmt, directory), ("text", text, fmt, directory))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], directory: Optional[PathLike] = None) -> "Scenario":
        """A scenario from a dict in the file format (as ``json.load`` of a scenario file
        gives); a DEM it names is read relative to ``directory`` (default: the working
        directory). :class:`ScenarioError` names every field at fault."""
        if not isinstance(d, Mapping):
            raise ScenarioError(
                f"a scenario is a dict of its fields, got {type(d).__name__}",
                [(".", f"a scenario is a dict of its fields, got {type(d).__name__}")],
            )
        bad = _first_non_finite(d)
        if bad is not None:
            raise ScenarioError(f"{bad}: must be a finite number", [(bad, "must be a finite number")])
        try:
            text = json.dumps(d, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise ScenarioError(f"not a scenario: {e}", [(None, str(e))]) from None
        directory = os.path.abspath(os.fspath(directory) if directory is not None else os.getcwd())
        return cls._make(_native.scenario_from_text(text, "json", directory), ("text", text, "json", directory))

    @property
    def name(self) -> str:
        """The scenario's name."""
        return str(self._inner.name)

    @property
    def description(self) -> Optional[str]:
        """One line on what the scene shows."""
        return self._inner.description  # type: ignore[no-any-return]

    def to_dict(self) -> Dict[str, Any]:
        """The scenario as a file holds it (``uavplan scenario show --format json``): the
        document as written for a geographic scenario, else the km-frame file."""
        return self._inner.to_dict()  # type: ignore[no-any-return]

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Scenario) and bool(self._inner == other._inner)

    def __hash__(self) -> int:
        return hash(self.name)

    def __repr__(self) -> str:
        return f"Scenario({self.name!r})"

    def __reduce__(self) -> Tuple[Any, Tuple[Any, ...]]:
        return (_restore_scenario, (self._recipe,))


def _restore_scenario(recipe: Tuple[Any, ...]) -> Scenario:
    """A scenario from what it was made from (unpickling)."""
    if recipe[0] == "preset":
        return Scenario.preset(recipe[1])
    _, text, fmt, directory = recipe
    return Scenario._make(_native.scenario_from_text(text, fmt, directory), recipe)


class Violation(NamedTuple):
    """Something in a result that breaks the scenario: the sample's time (``None`` for a
    check of the whole path), the rule's short name (``speed_max``…) and what is wrong."""

    t_s: Optional[float]
    rule: str
    message: str

    def __str__(self) -> str:
        if self.t_s is None:
            return f"{self.rule}: {self.message}"
        return f"t = {self.t_s:.1f} s: {self.rule}: {self.message}"


class Result:
    """A planned result: the JSON result file of ``uavplan plan --out`` (``docs/formats.md``),
    with the tool's own check of it when it was planned here."""

    __slots__ = ("_inner", "_head", "_metrics", "_samples")

    def __init__(self) -> None:
        raise TypeError("results come from uavplan.plan(), Result.from_json(), from_dict() or load()")

    @classmethod
    def _make(cls, inner: Any) -> "Result":
        obj = object.__new__(cls)
        obj._inner = inner
        obj._head = None
        obj._metrics = None
        obj._samples = None
        return obj

    @classmethod
    def from_json(cls, text: str) -> "Result":
        """A result from its JSON text; :class:`ResultError` names the field at fault."""
        return cls._make(_native.result_from_json(text))

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Result":
        """A result from the dict ``json.loads`` of a result file gives."""
        return cls.from_json(json.dumps(d))

    @classmethod
    def load(cls, path: PathLike) -> "Result":
        """A result file."""
        with open(os.fspath(path), encoding="utf-8") as f:
            return cls.from_json(f.read())

    def to_json(self) -> str:
        """The result as JSON text, exactly as ``uavplan plan --out`` writes it for the
        same inputs (its planning times aside)."""
        return str(self._inner.to_json())

    def to_dict(self) -> Dict[str, Any]:
        """The result as ``json.loads(self.to_json())`` gives it."""
        return self._inner.to_dict()  # type: ignore[no-any-return]

    def save(self, path: PathLike) -> None:
        """Writes :meth:`to_json` to ``path``."""
        with open(os.fspath(path), "w", encoding="utf-8") as f:
            f.write(self.to_json())

    def _fields(self) -> Dict[str, Any]:
        if self._head is None:
            self._head = self._inner.head()
        return self._head  # type: ignore[no-any-return]

    @property
    def reached_goal(self) -> bool:
        """Whether the arrival circle was entered."""
        return bool(self._inner.reached_goal)

    @property
    def metrics(self) -> Dict[str, Any]:
        """The result's ``metrics``: ``length_km``, ``exposure_km``, ``max_depth``,
        ``flight_time_s``, ``cost``, ``collisions``, ``min_separation_km``, …"""
        if self._metrics is None:
            self._metrics = self._inner.metrics()
        return self._metrics  # type: ignore[no-any-return]

    @property
    def samples(self) -> Dict[str, np.ndarray]:
        """The flown path's samples as NumPy arrays, one per key a sample has: ``t_s``,
        ``x_km``, ``y_km``, ``speed_kmh``, ``heading_deg``, and where present ``lat_deg``,
        ``lon_deg``, ``altitude_m``, ``climb_mps``, ``ground_m``."""
        if self._samples is None:
            self._samples = {k: np.asarray(v, dtype=np.float64) for k, v in self._inner.sample_columns()}
        return self._samples  # type: ignore[no-any-return]

    @property
    def scenario(self) -> str:
        """Name of the scenario planned."""
        return str(self._fields()["scenario"])

    @property
    def method(self) -> str:
        """Planning method."""
        return str(self._fields()["method"])

    @property
    def seed(self) -> int:
        """Seed of the random threat manoeuvres."""
        return int(self._fields()["seed"])

    @property
    def threat_motion(self) -> str:
        """How the moving threats moved (``constant_velocity`` or ``random_manoeuvre``)."""
        return str(self._fields()["threat_motion"])

    @property
    def reason(self) -> Optional[str]:
        """Why the arrival circle was not reached, when it was not."""
        return self._fields().get("reason")

    @property
    def explanation(self) -> Optional[str]:
        """Why the path enters the threats it enters."""
        return self._fields().get("explanation")

    @property
    def notes(self) -> List[str]:
        """Notes of the run."""
        return list(self._fields().get("notes", []))

    @property
    def planning_time_ms(self) -> float:
        """Planning wall time, ms."""
        return float(self._fields()["planning_time_ms"])

    @property
    def passed(self) -> Optional[bool]:
        """Whether the result passed the tool's own check when it was planned (what makes
        ``uavplan plan`` exit 3 when it does not); ``None`` for a result read from JSON."""
        if not self._inner.was_planned:
            return None
        return not self._inner.check_violations and self._inner.check_unchecked is None

    @property
    def violations(self) -> List[Violation]:
        """What the tool's own check found when it was planned (empty when it passed)."""
        return [Violation(*v) for v in self._inner.check_violations]

    def __repr__(self) -> str:
        return f"Result(scenario={self.scenario!r}, method={self.method!r}, reached_goal={self.reached_goal})"


@dataclass(frozen=True)
class Verification:
    """What :func:`verify` found: ``ok`` when every check holds, else the ``violations``;
    ``measured`` holds what the checker measured itself (``length_km``, ``exposure_km``,
    ``max_depth_km``, ``speed_range_kmh``, ``min_separation_km``, …)."""

    ok: bool
    violations: List[Violation] = field(default_factory=list)
    measured: Dict[str, Any] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.ok


def _seed(seed: Optional[int]) -> int:
    return 0 if seed is None else seed


def plan(
    scenario: Scenario,
    method: str = "through-out",
    seed: Optional[int] = None,
    threat_motion: str = "constant",
    sample_s: float = 1.0,
) -> Result:
    """Plans ``scenario`` and flies it through the closed loop, as ``uavplan plan`` does.

    ``method``: ``through-out``, ``cross-gaps``, ``detour`` or ``greedy-vo``. ``seed``: of the
    random threat manoeuvres (``None``: 0). ``threat_motion``: ``constant`` (straight lines)
    or ``random`` (seeded manoeuvres). ``sample_s``: interval of the samples, in (0, 5] s.
    The result is checked as ``uavplan verify`` checks it (:attr:`Result.passed`).
    """
    _check_scenario(scenario)
    return Result._make(_native.plan(scenario._inner, method, _seed(seed), threat_motion, _float(sample_s, "sample_s")))


def compare(
    scenario: Scenario,
    seed: Optional[int] = None,
    threat_motion: str = "constant",
    sample_s: float = 1.0,
) -> Dict[str, Result]:
    """Plans ``scenario`` with every method ``uavplan compare`` runs (``through-out``,
    ``cross-gaps``, ``detour``, in that order), each result by its method's name."""
    _check_scenario(scenario)
    results = _native.compare(scenario._inner, _seed(seed), threat_motion, _float(sample_s, "sample_s"))
    return {r.method: r for r in (Result._make(x) for x in results)}


def _result(result: Union[Result, Mapping[str, Any], str, "os.PathLike[str]"]) -> Result:
    if isinstance(result, Result):
        return result
    if isinstance(result, Mapping):
        return Result.from_dict(result)
    if isinstance(result, str) and result.lstrip().startswith("{"):
        return Result.from_json(result)
    if isinstance(result, (str, os.PathLike)):
        return Result.load(result)
    raise ArgumentError(
        f"result: expected a Result, a dict, JSON text or a path, got {type(result).__name__}",
        [("result", f"expected a Result, a dict, JSON text or a path, got {type(result).__name__}")],
    )


def verify(scenario: Scenario, result: Union[Result, Mapping[str, Any], str, "os.PathLike[str]"]) -> Verification:
    """Checks ``result`` (a :class:`Result`, its dict, its JSON text or a result file's path)
    against ``scenario`` with the independent checker of ``uavplan verify``: the geometry,
    the vehicle limits, the threats, the geographic frame, and in three dimensions the
    ground, the vertical limits and the radars.

    Returns a :class:`Verification` (``ok`` and the violations); raises :class:`CheckError`
    when the result cannot be checked and :class:`ResultError` when it is not a result.
    """
    _check_scenario(scenario)
    res = _result(result)
    violations, measured = _native.verify(scenario._inner, res._inner)
    found = [Violation(*v) for v in violations]
    return Verification(ok=not found, violations=found, measured=measured)


def montecarlo(
    scenario: Scenario,
    runs: int = 100,
    seed: int = 0,
    threat_motion: str = "random",
    method: str = "through-out",
    engine: str = "local",
    shard: Optional[Tuple[int, int]] = None,
    chunks: Optional[int] = None,
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """Flies ``runs`` seeded variants of ``scenario`` (variant ``i`` with threat seed
    ``seed + i``) and returns the dict of the file ``uavplan montecarlo --json`` writes:
    ``variants`` in seed order, ``summary``, ``timing`` (``docs/formats.md``).

    ``engine="local"`` runs on this machine's cores (``threads`` of them, default all);
    ``engine="ray"`` runs ``chunks`` contiguous slices of the seeds as Ray tasks on the
    cluster ``ray.init()`` connects to (started here when Ray is not initialised yet) and
    merges them: the variants and the summary are the local run's. ``shard=(I, N)`` runs
    only the I-th (1-based) of N slices locally, as ``--shard I/N`` does.
    """
    _check_scenario(scenario)
    if engine == "local":
        if chunks is not None:
            raise ArgumentError("chunks: only for engine=\"ray\"", [("chunks", "only for engine=\"ray\"")])
        text = _native.montecarlo(scenario._inner, runs, seed, method, threat_motion, shard=shard, threads=threads)
        return json.loads(text)  # type: ignore[no-any-return]
    if engine == "ray":
        if shard is not None:
            raise ArgumentError("shard: only for engine=\"local\"", [("shard", "only for engine=\"local\"")])
        from . import _ray

        return _ray.montecarlo(scenario, runs, seed, method, threat_motion, chunks=chunks, threads=threads)
    raise ArgumentError(
        f"engine: expected \"local\" or \"ray\", got {engine!r}", [("engine", f"expected \"local\" or \"ray\", got {engine!r}")]
    )


def merge(parts: Sequence[Union[Mapping[str, Any], str, "os.PathLike[str]"]]) -> Dict[str, Any]:
    """Merges the files of a sharded Monte Carlo batch (their dicts, or paths), as
    ``uavplan merge`` does, into the dict of the whole batch's file;
    :class:`MergeError` names the part at fault."""
    named = []
    for k, p in enumerate(parts):
        if isinstance(p, Mapping):
            named.append((f"parts[{k}]", json.dumps(p)))
        else:
            with open(os.fspath(p), encoding="utf-8") as f:
                named.append((os.fspath(p), f.read()))
    return json.loads(_native.merge(named))  # type: ignore[no-any-return]


def _check_scenario(scenario: Any) -> None:
    if not isinstance(scenario, Scenario):
        raise ArgumentError(
            f"scenario: expected a uavplan.Scenario, got {type(scenario).__name__}",
            [("scenario", f"expected a uavplan.Scenario, got {type(scenario).__name__}")],
        )


def _float(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ArgumentError(f"{name}: expected a number, got {value!r}", [(name, f"expected a number, got {value!r}")])
    return float(value)
