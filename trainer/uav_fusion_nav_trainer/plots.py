"""``uav-fusion-plot``: the paper's Figure 9 analogue from training runs.

    uav-fusion-plot runs/sacp_gated_s0 runs/sacp_gated_s1 runs/sac_s0 --out docs/results/fig9.png

Two panels against environment steps: the mean episodic return over the last 100 episodes
(sliding window, as logged in progress.csv) and the success rate over the last 100 episodes, and
a third where the runs evaluated held-out validation families (``train.validation``, eval.jsonl):
their mean success at each evaluation, the number model selection goes by. One line per label
(``config.json`` algo and sensors, or ``--label`` per run), mean +- SD over the runs (seeds) that
share it (an oracle warm-up's demonstrations left out). Steps to convergence, per run, by this
rule: the first logged step
from which the sliding success rate stays at or above 90 % of its mean over the last 20 % of the
run for three consecutive logs; printed with the mean over seeds.

Also the evaluation's robustness curves (:func:`robustness_figure`, drawn by
``uav-fusion-eval --curves`` through ``report.write_robustness``): success and collision rates
against the level of one disturbance axis.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "convergence_step",
    "load_run",
    "load_validation",
    "main",
    "plot_runs",
    "robustness_figure",
]


def load_run(run: Path) -> tuple[str, np.ndarray, np.ndarray, np.ndarray]:
    """(label, steps, sliding return, sliding success rate) of one run directory. With an oracle
    warm-up (``train.warmup_policy: oracle``) the rows up to ``learning_starts`` are left out:
    their episodes are the oracle's demonstrations, not the learner's (they would read as a
    converged start and a collapse at the first update)."""
    cfg = json.loads((run / "config.json").read_text())
    tcfg = cfg.get("train") or {}
    label = f"{cfg['algo']} ({cfg['sensors']})"
    if tcfg.get("sim_overrides"):
        label += " *"
    first = int(tcfg.get("learning_starts", 0)) if tcfg.get("warmup_policy") == "oracle" else 0
    steps, ret, sr = [], [], []
    with (run / "progress.csv").open() as f:
        for row in csv.DictReader(f):
            if row["train_return"] in ("", "nan") or int(row["step"]) <= first:
                continue
            steps.append(int(row["step"]))
            ret.append(float(row["train_return"]))
            sr.append(float(row["train_success_rate"]))
    return label, np.array(steps), np.array(ret), np.array(sr)


def load_validation(run: Path) -> tuple[np.ndarray, np.ndarray]:
    """(steps, mean validation success over the families) of one run's eval.jsonl; empty arrays
    when the run evaluated no validation family."""
    steps, sr = [], []
    path = run / "eval.jsonl"
    for line in path.read_text().splitlines() if path.exists() else []:
        rec = json.loads(line)
        val = rec.get("validation") or {}
        if val:
            steps.append(int(rec["step"]))
            sr.append(float(np.mean([m["SR"] for m in val.values()])))
    return np.array(steps), np.array(sr)


def convergence_step(steps: np.ndarray, sr: np.ndarray, hold: int = 3) -> int | None:
    """First step from which ``sr`` stays >= 0.9 x its mean over the last 20 % for ``hold`` logs."""
    if len(sr) < hold + 1:
        return None
    plateau = float(np.mean(sr[int(0.8 * len(sr)) :]))
    if plateau <= 0.0:
        return None
    ok = sr >= 0.9 * plateau
    for i in range(len(ok) - hold + 1):
        if ok[i : i + hold].all():
            return int(steps[i])
    return None


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    p = argparse.ArgumentParser(prog="uav-fusion-plot", description=__doc__.split("\n")[0])
    p.add_argument("runs", nargs="+", type=Path, help="run directories of uav-fusion-train")
    p.add_argument("--label", action="append", default=None, help="label per run (in order)")
    p.add_argument("--out", type=Path, required=True, help="PNG to write")
    args = p.parse_args(argv)
    plot_runs(args.runs, args.label, args.out)
    return 0


def plot_runs(runs: list[Path], labels: list[str] | None, out: Path) -> list[int | None]:
    """Writes the figure of ``runs`` (``labels``: one per run, else each run's own) to ``out``,
    prints each run's and label's figures; returns each run's step of convergence (None: not
    converged)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups: dict[str, list[tuple[np.ndarray, np.ndarray, np.ndarray]]] = defaultdict(list)
    val_groups: dict[str, list[tuple[np.ndarray, np.ndarray]]] = defaultdict(list)
    convergence: list[int | None] = []
    for k, run in enumerate(runs):
        label, steps, ret, sr = load_run(run)
        if labels:
            label = labels[k]
        groups[label].append((steps, ret, sr))
        vsteps, vsr = load_validation(run)
        if len(vsteps):
            val_groups[label].append((vsteps, vsr))
        conv = convergence_step(steps, sr)
        convergence.append(conv)
        print(
            f"{run}: {label}, {steps[-1] if len(steps) else 0} steps, final sliding success "
            f"{sr[-1] if len(sr) else float('nan'):.2f}, converged at "
            f"{conv if conv is not None else 'n/a'}"
        )
    fig, axes = plt.subplots(1, 3 if val_groups else 2, figsize=(16 if val_groups else 11, 4))
    for label, runs in groups.items():
        n = min(len(r[0]) for r in runs)
        steps = runs[0][0][:n]
        for ax, idx in ((axes[0], 1), (axes[1], 2)):
            ys = np.stack([r[idx][:n] for r in runs])
            m, sd = ys.mean(0), ys.std(0)
            ax.plot(steps, m, label=f"{label} (n={len(runs)})")
            ax.fill_between(steps, m - sd, m + sd, alpha=0.25)
        convs = [c for c in (convergence_step(r[0], r[2]) for r in runs) if c is not None]
        if convs:
            print(
                f"{label}: steps to convergence {np.mean(convs):.0f} +- {np.std(convs):.0f} "
                f"({len(convs)}/{len(runs)} runs converged)"
            )
    for label, runs in val_groups.items():
        n = min(len(r[0]) for r in runs)
        ys = np.stack([r[1][:n] for r in runs])
        m, sd = ys.mean(0), ys.std(0)
        axes[2].plot(runs[0][0][:n], m, marker=".", label=f"{label} (n={len(runs)})")
        axes[2].fill_between(runs[0][0][:n], m - sd, m + sd, alpha=0.25)
        best = int(m.argmax())
        print(f"{label}: best mean validation success {m[best]:.2f} at {runs[0][0][best]}")
    axes[0].set(xlabel="environment steps", ylabel="mean episodic return (last 100 episodes)")
    axes[1].set(xlabel="environment steps", ylabel="success rate (last 100 episodes)", ylim=(0, 1))
    if val_groups:
        axes[2].set(
            xlabel="environment steps", ylabel="validation success (mean of families)", ylim=(0, 1)
        )
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right", fontsize=8)
    fig.suptitle("Training curves (mean +- SD over seeds); * = reward variant, see docs/design.md")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"[plot] {out}")
    return convergence


def robustness_figure(out: Path, rows: list[dict[str, Any]]) -> Path:
    """``out`` (PNG): the robustness curves of one axis, from ``report.robustness_rows``'s rows
    of that axis: success rate (left) and collision rate (right), in %, against the level, one
    line per (method, path) (the path named only where the rows have several; the lines set a
    little apart along x so that equal rates stay visible), with error bars
    from each row's ``SR_lo``/``SR_hi`` and ``CR_lo``/``CR_hi`` (SD over evaluation seeds, or the
    Wilson 95 % interval over episodes with one seed). Returns ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    axis, unit = rows[0]["axis"], rows[0]["unit"]
    lines = list(dict.fromkeys((r["method"], r["path"]) for r in rows))
    several_paths = len({p for _, p in lines}) > 1
    levels = sorted({r["level"] for r in rows})
    # lines side by side around each level (1.2 % of the range apart), so equal rates stay visible
    dodge = 0.012 * ((levels[-1] - levels[0]) or 1.0)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for i, (method, path) in enumerate(lines):
        rs = sorted(
            (r for r in rows if (r["method"], r["path"]) == (method, path)),
            key=lambda r: r["level"],
        )
        x = np.array([r["level"] for r in rs]) + (i - (len(lines) - 1) / 2) * dodge
        label = f"{method} ({path})" if several_paths else method
        for ax, m in ((axes[0], "SR"), (axes[1], "CR")):
            y = 100 * np.array([r[f"{m}_mean"] for r in rs])
            lo = 100 * np.array([r[f"{m}_lo"] for r in rs])
            hi = 100 * np.array([r[f"{m}_hi"] for r in rs])
            err = np.clip(np.stack([y - lo, hi - y]), 0.0, None)
            ax.errorbar(x, y, yerr=err, marker="o", ms=4, capsize=3, lw=1.4, label=label)
    xlabel = f"{axis} level ({unit})" if unit else f"{axis} level"
    axes[0].set(xlabel=xlabel, ylabel="success rate %", ylim=(-2, 102))
    axes[1].set(xlabel=xlabel, ylabel="collision rate %", ylim=(-2, 102))
    for ax in axes:
        ax.set_xticks(levels)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    n = sorted({r["n"] for r in rows})
    bars = {r["bar"] for r in rows}
    how = " or ".join(
        {"sd": "SD over evaluation seeds", "wilson": "Wilson 95 % over episodes"}[b]
        for b in sorted(bars)
    )
    fig.suptitle(
        f"Robustness: {axis} ({'-'.join(map(str, (n[0], n[-1]))) if len(n) > 1 else n[0]} "
        f"episodes per point; error bars: {how})",
        fontsize=10,
    )
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


if __name__ == "__main__":
    sys.exit(main())
