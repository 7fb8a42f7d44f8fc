"""``uav-fusion-results``: docs/results.md (the paper's Tables 5-9 beside ours, the convergence
figure) from the evaluation logs and training logs kept in the repository.

    uav-fusion-results docs/results/data/results.yaml --out docs/results.md

``scripts/reproduce_results.sh`` runs exactly this. The spec (YAML, paths relative to it) names:

- ``episodes``: globs of ``uav-fusion-eval`` episode logs (``episodes.jsonl`` or ``.jsonl.gz``);
- ``timings``: globs of their ``timings.json`` (in-process time per decision, for Table 9's ASDT);
- ``models``: label -> the method names in those logs, one per training seed, e.g.
  ``SAC-P: [SACP_S0, SACP_S1, SACP_S2]`` (a classical planner: ``[APF]``); ``untrained``: the
  labels without training (their "training seeds" column reads "—");
- ``tables``: the labels each table shows: ``drl`` (Tables 5, 7, 8), ``classical`` (Table 6),
  ``sensors`` (Table 9: label -> the paper's sensor name), ``families`` (our held-out scenarios),
  ``ros`` (the ROS path with the safety filter), ``compact`` (optional: a model derived from
  another, the distilled depth CNN, beside its source: mission_1 with ASDT, then success on every
  scenario);
- ``training``: label -> run directories (``config.json``, ``progress.csv``, ``eval.jsonl``),
  one per training seed, for the convergence figure and the steps to convergence;
- ``paper``: the paper's values as its text states them (``paper.yaml``);
- ``template``: the Markdown text; each ``{{name}}`` in it is replaced by the generated block of
  that name (``table5`` ... ``table9``, ``families``, ``compact``, ``ros``, ``convergence``,
  ``missing``, ``summary``, ``sr_figure``, ``trajectories``); ``--readme README.md`` also writes
  ``summary`` (success on the paper's five scenarios, ours and the paper's) between the README's
  ``results:begin`` / ``results:end`` markers.

Our cells are mean ± SD over **training seeds** (sample SD, n - 1; the mean alone for one), each
model's rate pooling all its episodes of the scenario (every evaluation seed), as
:func:`.report.training_seed_rows` computes them. A model named in the spec but absent from the
logs (not trained or evaluated yet) gets a row that says so, and the ``missing`` block lists it:
the document never drops a method silently.
"""

from __future__ import annotations

import argparse
import glob
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .records import load_records, load_timings

__all__ = ["build", "main"]

PAPER_SD_NOTE = (
    "The paper's SDs are over three repeated evaluations of one trained model; ours are over "
    "training seeds."
)
RATES = ("SR", "CR", "OR", "TR")
MISSIONS = ["mission_1", "mission_2", "mission_3"]
PAPER_SCENARIOS = [*MISSIONS, "generalization_1", "generalization_2"]
#: the paper's tables in the order the summary looks a method's success up in them
PAPER_TABLES = ("table5", "table6", "table7", "table8", "table9")


def _fmt(mean: float, sd: float, percent: bool) -> str:
    if not np.isfinite(mean):
        return "n/a"
    scale = 100.0 if percent else 1.0
    return f"{scale * mean:.1f}" + (f" ± {scale * sd:.1f}" if np.isfinite(sd) else "")


def _paper_cell(value: Any) -> str:
    if value is None:
        return ""
    mean, sd = value
    if isinstance(mean, str):  # derived from a stated difference: "~67.2"
        return mean
    return f"{mean:.1f} ± {sd:.1f}" if sd is not None else f"{mean:.1f}"


class Results:
    """The spec, its episode logs and the per-(label, path, scenario) rows over training seeds."""

    def __init__(self, spec_path: Path):
        from .report import training_seed_rows

        self.spec_path = Path(spec_path)
        self.root = self.spec_path.parent
        self.spec = yaml.safe_load(self.spec_path.read_text())
        self.paper = yaml.safe_load((self.root / self.spec["paper"]).read_text())
        files = sorted(
            f for g in self.spec.get("episodes", []) for f in glob.glob(str(self.root / g))
        )
        records = [r for f in files for r in load_records(Path(f))]
        self.records = records
        self.episode_files = files
        self.models: dict[str, list[str]] = {k: list(v) for k, v in self.spec["models"].items()}
        self.untrained = set(self.spec.get("untrained", []))
        known = {r.method for r in records}
        # a label is present with the seeds whose models are in the logs
        self.present = {k: [m for m in v if m in known] for k, v in self.models.items()}
        groups = {k: v for k, v in self.present.items() if v}
        self.rows = {
            (r["label"], r["path"], r["scenario"]): r for r in training_seed_rows(records, groups)
        }
        self.timings: dict[tuple[str, str, str], list[float]] = {}
        for g in self.spec.get("timings", []):
            for f in sorted(glob.glob(str(self.root / g))):
                self.timings.update(load_timings(Path(f)))

    def seeds(self, label: str) -> str:
        """``have/planned`` models of ``label``; "—" for a method without training (the spec's
        ``untrained``: the planners and the oracle)."""
        if label in self.untrained:
            return "—"
        return f"{len(self.present.get(label, []))}/{len(self.models.get(label, []))}"

    def row(self, label: str, scenario: str, path: str = "in-process") -> dict[str, Any] | None:
        return self.rows.get((label, path, scenario))

    def asdt_ms(self, label: str, scenario: str) -> tuple[float, float]:
        """Mean and SD over training seeds of each model's mean in-process time per decision."""
        per = [
            float(np.mean(t))
            for m in self.present.get(label, [])
            if (t := self.timings.get(("in-process", m, scenario)))
        ]
        if not per:
            return float("nan"), float("nan")
        return float(np.mean(per)), float(np.std(per, ddof=1)) if len(per) > 1 else float("nan")

    # ---- blocks ---------------------------------------------------------------------------
    def metric_table(
        self,
        labels: list[str],
        scenario: str,
        paper: dict[str, Any] | None,
        metrics: tuple[str, ...] = (*RATES, "ATS"),
        path: str = "in-process",
        paper_names: dict[str, str] | None = None,
        extra: tuple[str, ...] = (),
    ) -> str:
        """One scenario: a row per label (ours) and, where the paper reports the method, a
        ``paper`` row under it."""
        heads = [f"{m} %" if m in RATES else m for m in metrics] + list(extra)
        lines = [
            "| method | training seeds | " + " | ".join(heads) + " |",
            "|---|---|" + "---|" * len(heads),
        ]
        for label in labels:
            r = self.row(label, scenario, path)
            if r is None:
                why = "not in the logs yet" if not self.present.get(label) else "not evaluated here"
                lines.append(f"| {label} | {self.seeds(label)} | {why} |" + " |" * (len(heads) - 1))
            else:
                cells = [_fmt(r[f"{m}_mean"], r[f"{m}_sd"], m in RATES) for m in metrics]
                if "ASDT ms" in extra:
                    cells.append(_fmt(*self.asdt_ms(label, scenario), percent=False))
                lines.append(f"| {label} | {self.seeds(label)} | " + " | ".join(cells) + " |")
            pname = (paper_names or {}).get(label, label)
            pv = (paper or {}).get(pname)
            if pv:
                cells = [_paper_cell(pv.get(m)) for m in metrics]
                if "ASDT ms" in extra:
                    cells.append(_paper_cell(pv.get("ASDT_ms")))
                lines.append(f"| *paper: {pname}* | | " + " | ".join(cells) + " |")
        return "\n".join(lines)

    def scenario_tables(self, table: str, labels: list[str], scenarios: list[str], **kw) -> str:
        out = []
        for sc in scenarios:
            out += [
                f"**{sc}**",
                "",
                self.metric_table(labels, sc, self.paper.get(table, {}).get(sc), **kw),
                "",
            ]
        return "\n".join(out)

    def sr_line(self, label: str, scenarios: list[str]) -> str:
        """One table row: ``label``'s success (%) per scenario ("—" where not evaluated)."""
        cells = [
            _fmt(r["SR_mean"], r["SR_sd"], True) if (r := self.row(label, sc)) else "—"
            for sc in scenarios
        ]
        return f"| {label} | {self.seeds(label)} | " + " | ".join(cells) + " |"

    @staticmethod
    def sr_header(scenarios: list[str]) -> list[str]:
        return [
            "| method | training seeds | " + " | ".join(scenarios) + " |",
            "|---|---|" + "---|" * len(scenarios),
        ]

    def families(self, labels: list[str], scenarios: list[str]) -> str:
        """Success (%) per label on our held-out families: one column per scenario."""
        return "\n".join(self.sr_header(scenarios) + [self.sr_line(k, scenarios) for k in labels])

    def ros(self, labels: list[str], scenarios: list[str]) -> str:
        """The ROS path with the safety filter: SR, CR and interventions per episode."""
        lines = [
            "| method | scenario | training seeds | SR % | CR % | TR % | interventions / episode |",
            "|---|---|---|---|---|---|---|",
        ]
        for label in labels:
            for sc in scenarios:
                r = self.row(label, sc, "ros")
                if r is None:
                    continue
                lines.append(
                    f"| {label} | {sc} | {self.seeds(label)} | "
                    + " | ".join(
                        _fmt(r[f"{m}_mean"], r[f"{m}_sd"], True) for m in ("SR", "CR", "TR")
                    )
                    + f" | {_fmt(r['interventions_mean'], r['interventions_sd'], False)} |"
                )
        if len(lines) == 2:
            lines.append("| (no ROS-path episodes in the logs yet) | | | | | | |")
        return "\n".join(lines)

    def convergence(self, figure: Path) -> str:
        """Steps to convergence per label (uav-fusion-plot's rule) and the training figure."""
        from . import plots

        training = self.spec.get("training") or {}
        have = {
            label: [self.root / d for d in dirs if (self.root / d / "progress.csv").exists()]
            for label, dirs in training.items()
        }
        runs = [run for dirs in have.values() for run in dirs]
        run_labels = [label for label, dirs in have.items() for _ in dirs]
        steps = iter(plots.plot_runs(runs, run_labels, figure) if runs else [])
        lines = [
            "| method | training seeds | steps to convergence (mean ± SD) | per seed |",
            "|---|---|---|---|",
        ]
        for label, dirs in training.items():
            convs = [next(steps) for _ in have[label]]
            ok = np.array([c for c in convs if c is not None], float)
            stat = "n/a"
            if ok.size:
                stat = f"{ok.mean():,.0f}" + (f" ± {ok.std(ddof=1):,.0f}" if ok.size > 1 else "")
            per = (
                ", ".join("not converged" if c is None else f"{c:,}" for c in convs)
                or "not in the logs yet"
            )
            lines.append(f"| {label} | {len(have[label])}/{len(dirs)} | {stat} | {per} |")
        pc = (self.paper.get("convergence") or {}).get("SAC-P")
        if pc:
            lines.append(f"| *paper: SAC-P (GPU)* | | {pc:,} | |")
        return "\n".join(lines)

    def summary(self, labels: list[str], paper_names: dict[str, str]) -> str:
        """Success (%) on the paper's five scenarios, one row per label and, under it, the
        paper's where it states one (Tables 5-9 in one table, for the README)."""
        lines = self.sr_header(PAPER_SCENARIOS)
        for label in labels:
            lines.append(self.sr_line(label, PAPER_SCENARIOS))
            pname = paper_names.get(label, label)
            stated = [_paper_cell(self.paper_sr(sc, pname)) for sc in PAPER_SCENARIOS]
            if any(stated):
                lines.append(f"| *paper: {pname}* | | " + " | ".join(stated) + " |")
        return "\n".join(lines)

    def paper_sr(self, scenario: str, name: str) -> Any:
        """The paper's success of method ``name`` on ``scenario``: from the first of its tables
        that states one (None if none does)."""
        for table in PAPER_TABLES:
            sr = ((self.paper.get(table) or {}).get(scenario, {}).get(name) or {}).get("SR")
            if sr:
                return sr
        return None

    def sr_figure(self, labels: list[str], scenarios: list[str], path: Path) -> None:
        """The success bars of ``labels`` on ``scenarios`` (mean ± SD over training seeds)."""
        from .report import sr_bar_figure

        cells = {
            (label, sc): (r["SR_mean"], r["SR_sd"])
            for label in labels
            for sc in scenarios
            if (r := self.row(label, sc))
        }
        sr_bar_figure(
            path, scenarios, labels, cells, "Success rate (mean ± SD over training seeds)"
        )

    def trajectories(self, labels: list[str], scenarios: list[str], out_dir: Path) -> list[Path]:
        """The paper's trajectory figures (11, 13-15) from the traced episodes of each label's
        first model in the logs (its training seed 0 where present), labelled by the label."""
        from dataclasses import replace

        from .report import trajectory_figures

        first = {self.present[k][0]: k for k in labels if self.present.get(k)}
        recs = [
            replace(r, method=first[r.method])
            for r in self.records
            if r.trajectory and r.method in first and r.scenario in scenarios
        ]
        return trajectory_figures(out_dir, recs, scenarios)

    def missing(self) -> str:
        gaps = [
            f"- {label}: " + ", ".join(m for m in ms if m not in self.present[label])
            for label, ms in self.models.items()
            if len(self.present[label]) < len(ms)
        ]
        return "\n".join(gaps) if gaps else "Every model the spec names is in the logs."


def _rel(figure: Path, out: Path) -> Path:
    """``figure`` as the Markdown file ``out`` links it."""
    return figure.relative_to(out.parent) if figure.is_relative_to(out.parent) else figure


def build(spec_path: Path, out: Path, readme: Path | None = None) -> str:
    """Writes ``out`` (and its figure next to it, in ``docs/results/``) and, with ``readme``, the
    success summary into its results block; returns the text."""
    res = Results(spec_path)
    t = res.spec["tables"]
    every = list(dict.fromkeys(t["drl"] + t["classical"]))  # SAC-P is in both
    compact = t.get("compact", [])  # a derived model beside the one it was derived from
    figure = res.root.parent / "convergence.png"
    bars = res.root.parent / "sr_bars.png"
    res.sr_figure(every, [*PAPER_SCENARIOS, *t["families"]], bars)
    paths = res.trajectories(every, [*MISSIONS, "generalization_2"], res.root.parent)
    blocks = {
        "table5": res.scenario_tables("table5", t["drl"], MISSIONS),
        "table6": res.scenario_tables("table6", t["classical"], MISSIONS),
        "table7": res.scenario_tables("table7", every, ["generalization_1"], metrics=RATES),
        "table8": res.scenario_tables("table8", every, ["generalization_2"], metrics=RATES),
        "table9": res.scenario_tables(
            "table9",
            list(t["sensors"]),
            ["mission_1"],
            paper_names=t["sensors"],
            extra=("ASDT ms",),
        )
        + "\n"
        + res.families(list(t["sensors"]), t["families"]),
        "families": res.families(every, t["families"]),
        "compact": res.scenario_tables("compact", compact, ["mission_1"], extra=("ASDT ms",))
        + "\n"
        + res.families(compact, [*PAPER_SCENARIOS, *t["families"]])
        if compact
        else "",
        "ros": res.ros(t["ros"], t["ros_scenarios"]),
        "convergence": res.convergence(figure) + f"\n\n![training curves]({_rel(figure, out)})",
        "missing": res.missing(),
        "sr_figure": f"![success rates]({_rel(bars, out)})",
        "trajectories": "\n\n".join(f"![{p.stem}]({_rel(p, out)})" for p in paths),
        "summary": res.summary(
            list(dict.fromkeys(every + list(t["sensors"]))),
            {k: v for k, v in t["sensors"].items() if v != "fusion"},
        ),
        "paper_note": PAPER_SD_NOTE,
        "sources": "\n".join(
            f"- `{Path(f).relative_to(res.root.parent.parent)}`" for f in res.episode_files
        ),
    }
    text = (res.root / res.spec["template"]).read_text()
    for name, block in blocks.items():
        text = text.replace("{{" + name + "}}", block)
    out.write_text(text)
    if readme is not None:
        write_readme_block(readme, blocks["summary"])
    return text


README_BEGIN = "<!-- results:begin (scripts/reproduce_results.sh writes this table) -->"
README_END = "<!-- results:end -->"


def write_readme_block(readme: Path, table: str) -> None:
    """Replaces the text between the README's results markers by ``table``."""
    text = readme.read_text()
    a, b = text.find(README_BEGIN), text.find(README_END)
    if a < 0 or b < a:
        raise ValueError(f"{readme}: no {README_BEGIN!r} ... {README_END!r} block")
    readme.write_text(text[: a + len(README_BEGIN)] + "\n" + table + "\n" + text[b:])


def main(argv: list[str] | None = None) -> int:
    """Entry point."""
    p = argparse.ArgumentParser(prog="uav-fusion-results", description=__doc__.split("\n")[0])
    p.add_argument("spec", type=Path, help="results spec (docs/results/data/results.yaml)")
    p.add_argument("--out", type=Path, required=True, help="Markdown to write (docs/results.md)")
    p.add_argument("--readme", type=Path, default=None, help="README whose results block to fill")
    args = p.parse_args(argv)
    build(args.spec, args.out, args.readme)
    print(f"[results] {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
