"""Episode records and the paper's metrics over them, shared by the evaluation harness
(:mod:`.harness`, which writes records), the report (:mod:`.report`, which reads them back and
tabulates them) and the training loop's evaluation (:mod:`.evaluate`, which needs the outcome
rates only).

- :class:`EpisodeRecord`: one finished episode, one line of ``episodes.jsonl``;
- :func:`outcome_metrics`: SR, CR, OR, TR, ATS and mean return of a list of outcomes;
- :func:`episode_metrics`: those plus path length, safety share, d@timeout and the least true
  clearance of records;
- :func:`aggregate`: mean and SD over seeds of per-seed metrics;
- :func:`save_timings` / :func:`load_timings`: timings.json, per-decision times of the harness;
- :func:`strict_json`: JSON text without NaN (a rate of no episodes), for readers other than
  Python's (the C++ manifest reader).

Imports neither torch nor the simulator.
"""

from __future__ import annotations

import gzip
import json
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

__all__ = [
    "EpisodeRecord",
    "aggregate",
    "clearance_or_none",
    "episode_metrics",
    "load_records",
    "load_timings",
    "outcome_metrics",
    "save_timings",
    "strict_json",
]


def strict_json(obj: object, **kwargs: object) -> str:
    """``json.dumps`` of ``obj`` with every non-finite float (ATS of no successful episode is
    NaN) written as ``null``: Python's default ``NaN`` is not JSON, and the C++ reader refuses
    it."""

    def clean(o: object) -> object:
        if isinstance(o, float) and not np.isfinite(o):
            return None
        if isinstance(o, dict):
            return {k: clean(v) for k, v in o.items()}
        if isinstance(o, list | tuple):
            return [clean(v) for v in o]
        return o

    return json.dumps(clean(obj), allow_nan=False, **kwargs)


@dataclass
class EpisodeRecord:
    """One finished episode (what episodes.jsonl holds, one per line)."""

    method: str
    scenario: str
    seed: int
    episode: int
    outcome: str
    steps: int
    path_length_m: float
    episode_return: float
    final_distance_m: float | None = None  #: distance to the goal when it ended (m)
    path: str = "in-process"  #: or "ros"
    safety_interventions: int | None = None  #: steps the safety filter changed (ROS path)
    decision_ms: list[float] | None = None  #: per-decision times where measured (ROS path)
    trajectory: list[list[float]] | None = None  #: [[x, y], ...] world frame, if recorded
    start: list[float] = field(default_factory=list)
    goal: list[float] = field(default_factory=list)
    obstacles: list[dict] | None = None  #: with the trajectory: the episode's layout
    #: least true clearance of the episode (m; the simulator's min_clearance_m); None (JSON null)
    #: where it was +inf (no obstacle) or not measured (logs older than the field)
    min_clearance_m: float | None = None
    #: --tag NAME=VALUE of the run (e.g. axis, level, unit of a robustness sweep), for grouping
    #: merged runs; None: untagged
    tags: dict[str, str] | None = None

    def to_json(self) -> str:
        """One JSON line (``min_clearance_m`` always written, null for +inf; other unset
        optional fields left out)."""
        return json.dumps(
            {k: v for k, v in asdict(self).items() if v is not None or k == "min_clearance_m"}
        )

    def tag_key(self) -> str:
        """The tags as one sortable text, ``"axis=wind level=2"`` (``""`` untagged)."""
        return " ".join(f"{k}={v}" for k, v in sorted((self.tags or {}).items()))


def clearance_or_none(value: float) -> float | None:
    """A clearance as a record stores it (m): None for +inf, an episode without obstacles."""
    value = float(value)
    return value if np.isfinite(value) else None


def _read_text(path: Path) -> str:
    """The text of ``path``, gunzipped when it ends in ``.gz`` (docs/results/data keeps its logs
    so)."""
    return gzip.decompress(path.read_bytes()).decode() if path.suffix == ".gz" else path.read_text()


def load_records(path: Path) -> list[EpisodeRecord]:
    """Reads episodes.jsonl, or its gzip (``episodes.jsonl.gz``)."""
    recs = []
    for line in _read_text(Path(path)).splitlines():
        if line.strip():
            recs.append(EpisodeRecord(**json.loads(line)))
    return recs


def save_timings(path: Path, timings: dict[tuple[str, str, str], list[float]]) -> None:
    """timings.json: ``"path|method|scenario" -> [ms, ...]``."""
    path.write_text(json.dumps({"|".join(k): v for k, v in timings.items()}))


def load_timings(path: Path) -> dict[tuple[str, str, str], list[float]]:
    """Inverse of :func:`save_timings` (empty if the file is missing); reads its gzip
    (``timings.json.gz``) too."""
    if not path.exists():
        return {}
    return {tuple(k.split("|")): v for k, v in json.loads(_read_text(path)).items()}


def outcome_metrics(
    outcomes: Sequence[str], steps: Sequence[int], returns: Sequence[float]
) -> dict[str, float]:
    """SR, CR, OR, TR (rates of each outcome name), ATS (mean steps of the successes) and the
    mean return of a list of finished episodes (NaN where undefined, e.g. no episodes)."""
    out = np.asarray(list(outcomes), dtype=str)
    st = np.asarray(steps, float)
    ok = out == "success"
    nan = float("nan")

    def rate(name: str) -> float:
        return float((out == name).mean()) if out.size else nan

    return {
        "SR": rate("success"),
        "CR": rate("collision"),
        "OR": rate("out_of_bounds"),
        "TR": rate("timeout"),
        "ATS": float(st[ok].mean()) if ok.any() else nan,
        "return": float(np.mean(returns)) if len(returns) else nan,
    }


def episode_metrics(records: Iterable[EpisodeRecord]) -> dict[str, float]:
    """SR, CR, OR, TR (rates), ATS (mean steps of successes), path length (mean over
    successes, m), return, safety share (interventions per step, where known), interventions
    (the safety filter's per episode, where known), d_timeout (mean distance to the goal of the
    timed-out episodes, m), clearance_m and clearance_min_m (mean and least of the episodes'
    least true clearance, m, over the episodes that have one) and n."""
    recs = list(records)
    nan = float("nan")
    ok = np.array([r.outcome == "success" for r in recs], bool)
    path = np.array([r.path_length_m for r in recs], float)
    known = [r for r in recs if r.safety_interventions is not None]
    safety = (
        sum(r.safety_interventions for r in known) / max(1, sum(r.steps for r in known))
        if known
        else nan
    )
    timed_out = [r.final_distance_m for r in recs if r.outcome == "timeout"]
    timed_out = [d for d in timed_out if d is not None]
    clear = [r.min_clearance_m for r in recs if r.min_clearance_m is not None]
    m = outcome_metrics(
        [r.outcome for r in recs], [r.steps for r in recs], [r.episode_return for r in recs]
    )
    return {
        **{k: m[k] for k in ("SR", "CR", "OR", "TR", "ATS")},
        "path_m": float(path[ok].mean()) if ok.any() else nan,
        "return": m["return"],
        "safety": float(safety),
        "interventions": (
            float(np.mean([r.safety_interventions for r in known])) if known else nan
        ),
        "d_timeout": float(np.mean(timed_out)) if timed_out else nan,
        "clearance_m": float(np.mean(clear)) if clear else nan,
        "clearance_min_m": float(np.min(clear)) if clear else nan,
        "n": len(recs),
    }


def aggregate(per_seed: Sequence[dict[str, float]]) -> dict[str, tuple[float, float]]:
    """Mean and SD over seeds of each metric (NaN-aware; SD 0 for one seed)."""
    keys = per_seed[0].keys() if per_seed else []
    out = {}
    for k in keys:
        v = np.array([m[k] for m in per_seed], float)
        v = v[np.isfinite(v)]
        out[k] = (float(v.mean()), float(v.std())) if v.size else (float("nan"), float("nan"))
    return out
