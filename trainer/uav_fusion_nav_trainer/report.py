"""Tables and figures of an evaluation run (``uav-fusion-eval`` writes them; ``uav-fusion-eval
--report-only OUT`` redraws them from ``OUT/episodes.jsonl``), from the records and metrics of
:mod:`.records` (``load_records`` is re-exported here for the report's readers).

- ``summary.csv``: one row per (path, method, scenario, tags) with each metric's mean and SD over
  seeds, and the episodes' least true clearance (mean and SD over seeds, and the least of all);
- ``tables.md``: the paper's Tables 5-8 layout (methods x metrics, one table per scenario);
- ``sr_bars.png``: success rate per method per scenario, mean +- SD over seeds (Figures 10, 12);
- ``trajectories_SCENARIO.png``: one episode per method over the obstacle layout (Figures 11, 13;
  for generalization scenarios, several sample episodes each with its own layout, Figures 14, 15);
- ``robustness.md`` and ``robustness_AXIS.png``: where records are tagged ``axis`` and ``level``
  (``uav-fusion-eval --tag``, sweeps/robustness.yaml), success and collision rates against the
  level of each axis, one line per (method, path) (:func:`write_robustness`).
"""

from __future__ import annotations

import csv
import json
import math
import re
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from .records import EpisodeRecord, aggregate, episode_metrics, load_records

__all__ = [
    "SEED_METRICS",
    "curve_axes",
    "load_records",
    "main",
    "robustness_markdown",
    "robustness_rows",
    "summarise",
    "training_seed_rows",
    "wilson_interval",
    "write_report",
    "write_robustness",
]

METRICS = (
    "SR",
    "CR",
    "OR",
    "TR",
    "ATS",
    "path_m",
    "return",
    "safety",
    "d_timeout",
    "ASDT_ms",
    "ASDT_p99_ms",
)
PERCENT = {"SR", "CR", "OR", "TR", "safety"}
#: what :func:`training_seed_rows` averages over training seeds (a metric a model lacks, such as
#: ATS without a success or interventions off the ROS path, is left out of its mean)
SEED_METRICS = ("SR", "CR", "OR", "TR", "ATS", "interventions")


def summarise(
    records: list[EpisodeRecord], timings: dict[tuple[str, str, str], list[float]] | None = None
) -> list[dict[str, Any]]:
    """Rows (path, method, scenario, [tags,] seeds, episodes, METRIC_mean, METRIC_sd, ...,
    clearance_m_mean, clearance_m_sd, clearance_min_m).

    Records with tags (``--tag``) are grouped by them too, and every row then has ``tags``
    (``"axis=wind level=2"``, ``""`` untagged). ``clearance_m`` is the mean over the episodes of
    their least true clearance (m; mean and SD over seeds), ``clearance_min_m`` the least of all
    the group's episodes. ``timings[(path, method, scenario)]`` are per-decision times in ms (the
    in-process batch-1 measurement); on the ROS path the episodes' own ``decision_ms`` are used.
    """
    groups: dict[tuple[str, str, str, str], dict[int, list[EpisodeRecord]]] = defaultdict(
        lambda: defaultdict(list)
    )
    order: list[tuple[str, str, str, str]] = []
    for r in records:
        key = (r.path, r.method, r.scenario, r.tag_key())
        if key not in groups:
            order.append(key)
        groups[key][r.seed].append(r)
    tagged = any(key[3] for key in order)
    rows = []
    for key in order:
        per_seed = [episode_metrics(v) for _, v in sorted(groups[key].items())]
        agg = aggregate(per_seed)
        ms = list((timings or {}).get(key[:3], []))
        if not ms:
            ms = [t for v in groups[key].values() for r in v for t in (r.decision_ms or [])]
        row: dict[str, Any] = {"path": key[0], "method": key[1], "scenario": key[2]}
        if tagged:
            row["tags"] = key[3]
        row["seeds"] = len(per_seed)
        row["episodes"] = sum(m["n"] for m in per_seed)
        for m in METRICS[:-2]:
            row[f"{m}_mean"], row[f"{m}_sd"] = agg[m]
        arr = np.asarray(ms, float)
        row["ASDT_ms_mean"] = float(arr.mean()) if arr.size else float("nan")
        row["ASDT_ms_sd"] = float(arr.std()) if arr.size else float("nan")
        row["ASDT_p99_ms_mean"] = float(np.percentile(arr, 99)) if arr.size else float("nan")
        row["ASDT_p99_ms_sd"] = float("nan")
        row["clearance_m_mean"], row["clearance_m_sd"] = agg["clearance_m"]
        least = [m["clearance_min_m"] for m in per_seed if np.isfinite(m["clearance_min_m"])]
        row["clearance_min_m"] = float(min(least)) if least else float("nan")
        rows.append(row)
    return rows


def _cell(row: dict[str, Any], m: str) -> str:
    mean, sd = row[f"{m}_mean"], row[f"{m}_sd"]
    if not np.isfinite(mean):
        return "n/a"
    if m in PERCENT:
        return f"{100 * mean:.1f} ± {100 * sd:.1f}"
    if m in ("ASDT_ms", "ASDT_p99_ms"):
        return f"{mean:.2f}"
    return f"{mean:.1f} ± {sd:.1f}"


def tables_markdown(rows: list[dict[str, Any]], command: str = "") -> str:
    """One table per (path, scenario): methods x SR/CR/OR/TR/ATS/path/safety/ASDT."""
    out = ["# Evaluation", ""]
    if command:
        out += [f"Command: `{command}`", ""]
    out += [
        "Rates in % (mean ± SD over seeds), ATS in decision steps over successful episodes,",
        "path length in m over successful episodes, d@timeout = mean distance to the goal left",
        "when an episode timed out (m), safety = share of steps the safety filter",
        "changed the command (ROS path only), ASDT = mean and p99 time per decision in ms",
        "(in-process: the exported files or the C++ planner at batch 1 through Python, one",
        "thread; ROS: decision_stats total_ms of the decision nodelet, a model's CNN running",
        "before it in depth_encoder).",
        "",
    ]
    heads = [
        "SR %",
        "CR %",
        "OR %",
        "TR %",
        "ATS",
        "path m",
        "d@timeout m",
        "safety %",
        "ASDT ms",
        "p99 ms",
    ]
    keys = [
        "SR",
        "CR",
        "OR",
        "TR",
        "ATS",
        "path_m",
        "d_timeout",
        "safety",
        "ASDT_ms",
        "ASDT_p99_ms",
    ]
    by: dict[tuple[str, str, str], list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        by[(r["path"], r["scenario"], r.get("tags", ""))].append(r)
    for (path, scenario, tags), rs in by.items():
        n = rs[0]["episodes"] // max(1, rs[0]["seeds"])
        tail = f" [{tags}]" if tags else ""
        out += [f"## {scenario} ({path}, {rs[0]['seeds']} seeds x {n} episodes){tail}", ""]
        out.append("| method | " + " | ".join(heads) + " |")
        out.append("|---" * (len(heads) + 1) + "|")
        for r in rs:
            out.append(f"| {r['method']} | " + " | ".join(_cell(r, k) for k in keys) + " |")
        out.append("")
    return "\n".join(out)


def write_report(
    out: Path,
    records: list[EpisodeRecord],
    timings=None,
    command: str = "",
    curves: list[str] | None = None,
) -> list[Path]:
    """summary.csv, tables.md and the figures into ``out``; with records tagged ``axis`` and
    ``level``, the robustness curves of ``curves`` (default: every tagged axis;
    :func:`write_robustness`). Returns the robustness files written."""
    out = Path(out)
    rows = summarise(records, timings)
    if rows:
        with (out / "summary.csv").open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    (out / "tables.md").write_text(tables_markdown(rows, command) + "\n")
    _figures(out, rows, records)
    return write_robustness(out, records, curves, command)


# -- robustness curves --------------------------------------------------------------------------


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval (95 % for z = 1.96) of a rate of ``successes`` in ``n`` episodes,
    as fractions; (NaN, NaN) for no episodes."""
    if n <= 0:
        return float("nan"), float("nan")
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def curve_axes(records: list[EpisodeRecord]) -> list[str]:
    """The axes (tag ``axis``) of the records that are tagged with an ``axis`` and a
    ``level``, in first-seen order."""
    return list(
        dict.fromkeys(
            r.tags["axis"] for r in records if r.tags and "axis" in r.tags and "level" in r.tags
        )
    )


def robustness_rows(
    records: list[EpisodeRecord], axes: list[str] | None = None
) -> list[dict[str, Any]]:
    """One row per (axis, level, path, method) of the records tagged ``axis`` (those of
    ``axes``, default :func:`curve_axes`) and ``level`` (x = float(level)): axis, unit (tag
    ``unit``, "" without), level, method, path, scenarios, seeds, n, SR/CR/OR/TR mean and SD over
    evaluation seeds (each seed's rate over its episodes; scenarios of a level pooled), and for SR
    and CR the error bar (``SR_lo``, ``SR_hi``): mean +- SD over seeds, or with one seed the
    Wilson 95 % interval over episodes (``bar``: "sd" or "wilson"); clearance_m (mean over the
    episodes of their least true clearance, m) and clearance_min_m (the least). Rows by axis,
    then level, then (path, method) in first-seen order. ValueError for an axis no record has
    (naming those there are) or a level that is not a number."""
    present = curve_axes(records)
    axes = present if axes is None else list(axes)
    missing = [a for a in axes if a not in present]
    if missing:
        raise ValueError(
            f"--curves {','.join(missing)}: no records tagged axis={missing[0]} with a level; "
            f"the records' axes: {', '.join(present) or 'none (--tag axis=NAME level=X)'}"
        )
    groups: dict[tuple[str, float, str, str], dict[int, list[EpisodeRecord]]] = defaultdict(
        lambda: defaultdict(list)
    )
    lines: list[tuple[str, str]] = []
    units: dict[str, str] = {}
    for r in records:
        tags = r.tags or {}
        if tags.get("axis") not in axes or "level" not in tags:
            continue
        try:
            level = float(tags["level"])
        except ValueError:
            raise ValueError(
                f"axis {tags['axis']}: level {tags['level']!r} is not a number "
                f"({r.method}, {r.scenario}, seed {r.seed}, episode {r.episode})"
            ) from None
        if tags.get("unit") and not units.get(tags["axis"]):
            units[tags["axis"]] = tags["unit"]
        if (r.path, r.method) not in lines:
            lines.append((r.path, r.method))
        groups[(tags["axis"], level, r.path, r.method)][r.seed].append(r)
    rows = []
    for key in sorted(groups, key=lambda k: (axes.index(k[0]), k[1], lines.index(k[2:]))):
        axis, level, path, method = key
        by_seed = groups[key]
        recs = [r for _, v in sorted(by_seed.items()) for r in v]
        agg = aggregate([episode_metrics(v) for _, v in sorted(by_seed.items())])
        pooled = episode_metrics(recs)
        row: dict[str, Any] = {
            "axis": axis,
            "unit": units.get(axis, ""),
            "level": level,
            "method": method,
            "path": path,
            "scenarios": ", ".join(dict.fromkeys(r.scenario for r in recs)),
            "seeds": len(by_seed),
            "n": len(recs),
            "bar": "sd" if len(by_seed) > 1 else "wilson",
        }
        for m in ("SR", "CR", "OR", "TR"):
            row[f"{m}_mean"], row[f"{m}_sd"] = agg[m]
        for m, outcome in (("SR", "success"), ("CR", "collision")):
            if row["bar"] == "sd":
                row[f"{m}_lo"] = row[f"{m}_mean"] - row[f"{m}_sd"]
                row[f"{m}_hi"] = row[f"{m}_mean"] + row[f"{m}_sd"]
            else:
                k = sum(r.outcome == outcome for r in recs)
                row[f"{m}_lo"], row[f"{m}_hi"] = wilson_interval(k, len(recs))
        row["clearance_m"] = pooled["clearance_m"]
        row["clearance_min_m"] = pooled["clearance_min_m"]
        rows.append(row)
    return rows


def _rate(row: dict[str, Any], m: str) -> str:
    """A rate of a robustness row in %, with its SD over seeds or, for SR and CR of one seed,
    its Wilson interval."""
    mean = 100 * row[f"{m}_mean"]
    if row["bar"] == "sd":
        return f"{mean:.1f} ± {100 * row[f'{m}_sd']:.1f}"
    if m in ("SR", "CR"):
        return f"{mean:.1f} [{100 * row[f'{m}_lo']:.1f}, {100 * row[f'{m}_hi']:.1f}]"
    return f"{mean:.1f}"


def robustness_markdown(rows: list[dict[str, Any]], command: str = "") -> str:
    """robustness.md: one table per axis, a row per (level, method, path): SR, CR, OR, TR, n
    and the episodes' least true clearance (mean and least)."""
    out = ["# Robustness curves", ""]
    if command:
        out += [f"Command: `{command}`", ""]
    out += [
        "Rates in % of the episodes of each (axis, level, method, path): mean ± SD over",
        "evaluation seeds, or with one seed, for SR and CR, [the Wilson 95 % interval] over",
        "episodes (the error bars of robustness_AXIS.png). n = episodes. clearance = the mean",
        "over the episodes of each episode's least true clearance to an obstacle (m), least = the",
        "smallest of them (n/a: no obstacle in reach).",
        "",
    ]

    def metres(v: float) -> str:
        return f"{v:.2f}" if np.isfinite(v) else "n/a"

    for axis in dict.fromkeys(r["axis"] for r in rows):
        rs = [r for r in rows if r["axis"] == axis]
        unit = f" ({rs[0]['unit']})" if rs[0]["unit"] else ""
        out += [
            f"## {axis}{unit}",
            "",
            f"| axis | level{unit} | method | path | scenario | seeds | n | SR % | CR % | OR % "
            "| TR % | clearance m | least m |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for r in rs:
            out.append(
                f"| {axis} | {r['level']:g} | {r['method']} | {r['path']} | {r['scenarios']} | "
                f"{r['seeds']} | {r['n']} | "
                + " | ".join(_rate(r, m) for m in ("SR", "CR", "OR", "TR"))
                + f" | {metres(r['clearance_m'])} | {metres(r['clearance_min_m'])} |"
            )
        out.append("")
    return "\n".join(out)


def write_robustness(
    out: Path, records: list[EpisodeRecord], axes: list[str] | None = None, command: str = ""
) -> list[Path]:
    """``out/robustness.md`` (:func:`robustness_markdown`) and ``out/robustness_AXIS.png``
    (``plots.robustness_figure``) for each axis of ``axes`` (default: every axis the records
    are tagged with; nothing without one). Returns the files written."""
    from .plots import robustness_figure

    rows = robustness_rows(records, axes)
    if not rows:
        return []
    out = Path(out)
    written = [out / "robustness.md"]
    written[0].write_text(robustness_markdown(rows, command) + "\n")
    for axis in dict.fromkeys(r["axis"] for r in rows):
        path = out / f"robustness_{re.sub(r'[^A-Za-z0-9_.-]', '_', axis)}.png"
        robustness_figure(path, [r for r in rows if r["axis"] == axis])
        written.append(path)
    return written


def sr_bar_figure(
    path: Path,
    scenarios: list[str],
    methods: list[str],
    cells: dict[tuple[str, str], tuple[float, float]],
    title: str,
) -> None:
    """Grouped bars (the paper's Figures 10, 12): success % per scenario, one bar per method,
    ``cells[(method, scenario)] = (SR mean, SR SD)`` as fractions (a missing cell: no bar; a NaN
    SD: no error bar)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(min(14.0, max(6.0, 0.25 * len(scenarios) * len(methods))), 4))
    width = 0.8 / len(methods)
    for j, m in enumerate(methods):
        means, sds = [], []
        for s in scenarios:
            mean, sd = cells.get((m, s), (np.nan, np.nan))
            means.append(100 * mean)
            sds.append(100 * sd if np.isfinite(sd) else 0.0)
        ax.bar(np.arange(len(scenarios)) + j * width, means, width, yerr=sds, label=m, capsize=2)
    ax.set_xticks(np.arange(len(scenarios)) + 0.4 - width / 2, scenarios)
    ax.set_ylabel("success rate %")
    ax.set_ylim(0, 105)
    ax.legend(fontsize=7, ncol=min(4, len(methods)))
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _figures(out: Path, rows: list[dict[str, Any]], records: list[EpisodeRecord]) -> None:
    in_proc = [r for r in rows if r["path"] == "in-process"] or rows
    if in_proc:

        def group(r: dict[str, Any]) -> str:  # a tagged group (--tag) is a bar group of its own
            return f"{r['scenario']}\n{r['tags']}" if r.get("tags") else r["scenario"]

        by = {(r["method"], group(r)): (r["SR_mean"], r["SR_sd"]) for r in in_proc}
        sr_bar_figure(
            out / "sr_bars.png",
            list(dict.fromkeys(group(r) for r in in_proc)),
            list(dict.fromkeys(r["method"] for r in in_proc)),
            by,
            "Success rate per scenario (mean ± SD over seeds)",
        )

    trajectory_figures(out, records)


def trajectory_figures(
    out: Path, records: list[EpisodeRecord], scenarios: list[str] | None = None
) -> list[Path]:
    """``out/trajectories_SCENARIO.png`` for each scenario with traced in-process episodes (or
    those of ``scenarios``; the paper's Figures 11 and 13-15): a fixed map (missions) overlays the
    first traced episode of each method, a generated one shows three sample episodes per method
    on their own layouts. Returns the files written."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Rectangle

    written = []

    def draw_obstacles(ax, obstacles):
        for o in obstacles or []:
            if o["shape"] == "cylinder":
                ax.add_patch(Circle((o["x_m"], o["y_m"]), o["radius_m"], color="0.5"))
            else:
                sx, sy = o["size_x_m"], o["size_y_m"]
                ax.add_patch(
                    Rectangle(
                        (o["x_m"] - sx / 2, o["y_m"] - sy / 2),
                        sx,
                        sy,
                        angle=np.degrees(o["yaw_rad"]),
                        rotation_point="center",
                        color="0.5",
                    )
                )

    with_traj = [r for r in records if r.trajectory]
    colors = {
        "success": "tab:green",
        "collision": "tab:red",
        "timeout": "tab:orange",
        "out_of_bounds": "tab:purple",
    }
    for scenario in dict.fromkeys(r.scenario for r in with_traj):
        if scenarios is not None and scenario not in scenarios:
            continue
        recs = [r for r in with_traj if r.scenario == scenario and r.path == "in-process"]
        methods = list(dict.fromkeys(r.method for r in recs))
        fixed = len({json.dumps(r.obstacles, sort_keys=True) for r in recs}) == 1
        if fixed:  # missions: one map, one episode per method overlaid
            fig, ax = plt.subplots(figsize=(7, 4.2))
            draw_obstacles(ax, recs[0].obstacles)
            for m in methods:
                r = min((x for x in recs if x.method == m), key=lambda x: (x.seed, x.episode))
                t = np.array(r.trajectory)
                ax.plot(t[:, 0], t[:, 1], label=f"{m} ({r.outcome})", lw=1.4)
            r0 = recs[0]
            ax.plot(*r0.start[:2], "k^", ms=8)
            ax.plot(*r0.goal[:2], "k*", ms=12)
            ax.set_title(f"{scenario}: one episode per method (seed {r0.seed}, episode 0)")
            ax.legend(fontsize=7)
            ax.set_aspect("equal")
        else:  # generalization: sample episodes, each with its own layout, per method
            samples = 3
            fig, axes = plt.subplots(
                len(methods), samples, figsize=(3.2 * samples, 2.8 * len(methods)), squeeze=False
            )
            for i, m in enumerate(methods):
                mine = sorted((x for x in recs if x.method == m), key=lambda x: (x.seed, x.episode))
                for k in range(samples):
                    ax = axes[i][k]
                    ax.set_aspect("equal")
                    if k >= len(mine):
                        ax.axis("off")
                        continue
                    r = mine[k]
                    draw_obstacles(ax, r.obstacles)
                    t = np.array(r.trajectory)
                    ax.plot(t[:, 0], t[:, 1], color=colors.get(r.outcome, "k"), lw=1.4)
                    ax.plot(*r.start[:2], "k^")
                    ax.plot(*r.goal[:2], "k*", ms=10)
                    ax.set_title(f"{m}: ep {r.episode} {r.outcome}", fontsize=8)
                    ax.autoscale_view()
            fig.suptitle(
                f"{scenario}: sample episodes (green success, red collision, " "orange timeout)",
                fontsize=9,
            )
        fig.tight_layout()
        fig.savefig(out / f"trajectories_{scenario}.png", dpi=120)
        plt.close(fig)
        written.append(out / f"trajectories_{scenario}.png")
    return written


def training_seed_rows(
    records: list[EpisodeRecord], groups: dict[str, list[str]]
) -> list[dict[str, Any]]:
    """Rows (path, label, scenario, per_seed SR, mean and SD over training seeds of each of
    ``SEED_METRICS``: SR, CR, OR, TR, ATS and the safety filter's interventions per episode) for
    ``groups``: label -> the harness's method names of one model per training seed. Each
    model's rate pools its episodes of the scenario (every evaluation seed); the SD is the sample
    SD over the training seeds (n - 1; NaN for one seed), the spread a reader of "mean +- SD over
    3 training seeds" expects. Scenarios in first-seen order; a model without episodes of a
    scenario leaves that (label, scenario) out."""
    by: dict[tuple[str, str, str], list[EpisodeRecord]] = defaultdict(list)
    order: list[tuple[str, str]] = []
    for r in records:
        by[(r.path, r.method, r.scenario)].append(r)
        if (r.path, r.scenario) not in order:
            order.append((r.path, r.scenario))
    rows = []
    for label, methods in groups.items():
        for path, scenario in order:
            per = [by.get((path, m, scenario)) for m in methods]
            if not all(per):
                continue
            metrics = [episode_metrics(v) for v in per]
            row: dict[str, Any] = {"path": path, "label": label, "scenario": scenario}
            row["per_seed_SR"] = [m["SR"] for m in metrics]
            row["episodes"] = [m["n"] for m in metrics]
            for k in SEED_METRICS:
                v = np.array([m[k] for m in metrics], float)
                v = v[np.isfinite(v)]  # ATS of a model without successes, unknown interventions
                row[f"{k}_mean"] = float(v.mean()) if v.size else float("nan")
                row[f"{k}_sd"] = float(v.std(ddof=1)) if v.size > 1 else float("nan")
            rows.append(row)
    return rows


def training_seed_markdown(rows: list[dict[str, Any]]) -> str:
    """One table per path: label x scenario, success per training seed and mean +- SD (%)."""
    out = []
    for path in dict.fromkeys(r["path"] for r in rows):
        rs = [r for r in rows if r["path"] == path]
        n = max(len(r["per_seed_SR"]) for r in rs)
        out += [
            f"## {path}: success over training seeds (%, SD over seeds, n - 1)",
            "",
            "| method | scenario | "
            + " | ".join(f"seed {i}" for i in range(n))
            + " | SR mean +- SD | CR % | OR % | TR % | episodes per seed |",
            "|---|---|" + "---|" * n + "---|---|---|---|---|",
        ]
        for r in rs:
            seeds = [f"{100 * s:.1f}" for s in r["per_seed_SR"]] + [""] * (
                n - len(r["per_seed_SR"])
            )
            sd = r["SR_sd"]
            out.append(
                f"| {r['label']} | {r['scenario']} | "
                + " | ".join(seeds)
                + f" | {100 * r['SR_mean']:.1f} +- "
                + (f"{100 * sd:.1f}" if np.isfinite(sd) else "n/a")
                + f" | {100 * r['CR_mean']:.1f} | {100 * r['OR_mean']:.1f} | "
                f"{100 * r['TR_mean']:.1f} | {'/'.join(str(e) for e in r['episodes'])} |"
            )
        out.append("")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    """``uav-fusion-report``: mean +- SD over training seeds from the harness's episode logs.

    ``uav-fusion-report runs/eval_a/episodes.jsonl runs/eval_b/episodes.jsonl --group
    SAC-P=SACP_S0,SACP_S1,SACP_S2 --group SAC=SAC_S0,SAC_S1,SAC_S2 --out table.md``: each
    ``--group`` names one model per training seed, as its method label in the logs."""
    import argparse

    p = argparse.ArgumentParser(prog="uav-fusion-report", description=main.__doc__.split("\n")[0])
    p.add_argument("episodes", nargs="+", type=Path, help="episodes.jsonl files of uav-fusion-eval")
    p.add_argument("--group", action="append", required=True, help="LABEL=METHOD,METHOD,...")
    p.add_argument("--out", type=Path, default=None, help="Markdown file (default: print)")
    args = p.parse_args(argv)
    groups: dict[str, list[str]] = {}
    for g in args.group:
        label, sep, methods = g.partition("=")
        if not sep or not label or not methods:
            p.error(f"--group {g!r}: expected LABEL=METHOD,METHOD,...")
        groups[label] = methods.split(",")
    records = [r for path in args.episodes for r in load_records(path)]
    known = {r.method for r in records}
    missing = sorted({m for ms in groups.values() for m in ms} - known)
    if missing:
        p.error(f"methods not in the logs: {missing}; the logs hold {sorted(known)}")
    text = training_seed_markdown(training_seed_rows(records, groups))
    if args.out:
        args.out.write_text(text)
        print(f"[report] {args.out}")
    else:
        print(text)
    return 0
