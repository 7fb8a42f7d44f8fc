"""The run directory of ``uav-fusion-train``: every file a run writes, and how it reads them back.

=================  ===========================================================================
``config.json``    algorithm, sensors, seed and every config section as the run used them
``sim.yaml``       the simulator config the run trains on (``sim_overrides`` applied)
``encoder.pt``     the frozen depth CNN (written by the trainer or the pre-training)
``progress.csv``   one row per ``log_every`` transitions (:data:`PROGRESS_COLUMNS`)
``tb/``            TensorBoard scalars of the same (where tensorboard is installed)
``eval.jsonl``     one line per periodic evaluation: training scenario and validation families
``actor_best.pt``  the model-selection actor: the latest evaluation within one standard error
                   of the best mean validation success so far (:func:`select_evaluation`)
``checkpoint.pkl`` what ``--resume`` continues from (learner, counters, random states)
``actor.pt``       the final actor
``summary.json``   totals and the final evaluation
=================  ===========================================================================

:class:`TrainStats` is what the loop accumulates between two progress rows; :class:`RunLog`
writes it and the rest.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import pickle
from collections import deque
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml
from tqdm import tqdm

from .envs import OUTCOMES, REWARD_TERMS
from .records import strict_json

__all__ = ["PROGRESS_COLUMNS", "RunLog", "TrainStats"]

#: ``at_bounds`` of an evaluation (the fraction of its decisions with every action at its bound)
#: from which its log line warns of a saturated actor
SATURATION_WARNING = 0.9

#: The columns of progress.csv (plots.py and docs/training.md read them by name).
PROGRESS_COLUMNS = [
    "step",
    "wall_s",
    "episodes",
    "train_success_rate",
    "train_return",
    "eval_success_rate",
    "eval_collision_rate",
    "eval_return",
    "eval_ats",
    "alpha",
    "loss_critic",
    "loss_actor",
    "env_steps_per_s",
    "updates_per_s",
    *[f"term_{t}" for t in REWARD_TERMS],
]

HISTORY = 100  #: episodes behind the training success rate and return of a progress row


class TrainStats:
    """Episodes, reward terms, update metrics and timings of the training loop."""

    def __init__(self, episodes: int = 0, history: list[tuple[int, float]] = ()) -> None:
        """Counters from zero, or from a checkpoint's ``episodes`` and ``history``."""
        self.episodes = episodes
        #: (success, return) of the learner's recent episodes (demonstrations left out)
        self.history: deque[tuple[int, float]] = deque(history, maxlen=HISTORY)
        self.terms_sum = np.zeros(len(REWARD_TERMS))  #: reward terms summed since the last row
        self.metrics: dict[str, float] = {}  #: of the last update
        self.t_env = self.t_upd = 0.0  #: seconds stepping envs / updating, this process
        self.updates = 0  #: updates done by this process

    def record_step(self, info: dict[str, np.ndarray], demo_envs: int) -> None:
        """One step of the batch: its reward terms and the episodes it finished (those of the
        first ``demo_envs`` envs are counted but are not the learner's)."""
        self.terms_sum += info["terms"].sum(axis=0)
        for i in np.flatnonzero(info["done"]):
            self.episodes += 1
            if i < demo_envs:
                continue
            success = int(info["outcome"][i] == OUTCOMES.index("success"))
            self.history.append((success, float(info["episode_return"][i])))

    def record_updates(self, n: int, metrics: dict[str, float], seconds: float) -> None:
        """``n`` > 0 updates that took ``seconds``; ``metrics`` of the last."""
        self.metrics = metrics
        self.updates += n
        self.t_upd += seconds

    def success_rate(self) -> float:
        """Over the last :data:`HISTORY` episodes (NaN before the first)."""
        return float(np.mean([h[0] for h in self.history])) if self.history else float("nan")

    def mean_return(self) -> float:
        """Over the last :data:`HISTORY` episodes (NaN before the first)."""
        return float(np.mean([h[1] for h in self.history])) if self.history else float("nan")


def validation_success(train: dict[str, float], validation: dict[str, dict[str, float]]) -> float:
    """The model-selection score of one evaluation: the mean success over the validation
    scenarios (the training scenario's held-out success where there are none)."""
    if validation:
        return float(np.mean([m["SR"] for m in validation.values()]))
    return float(train["SR"])


def select_evaluation(evals: list[dict[str, Any]], episodes: int) -> int | None:
    """Index of the evaluation whose actor ``actor_best.pt`` keeps: **the latest one whose
    validation success is within one standard error of the best so far** (the one-standard-
    error rule), the SE being the binomial one of the best's rate over ``episodes`` episodes per
    validation scenario, pooled. Why not the argmax: 48 episodes per family give an SE of about
    2 points at 95 %, so the argmax picks noise, and early: seed 1 of sacp_guide.yaml peaked at
    0.965 at 100k (later evaluations 0.92-0.96) and its 100k actor then flew 90.7 / 95.7 / 96.3 %
    on 3 x 100 of forest / baffles / warehouse against 95.0 / 97.7 / 99.0 % for its 300k actor
    (validation families only). ``evals``: ``eval.jsonl``'s records in order; None if empty."""
    best, pick = -1.0, None
    for i, e in enumerate(evals):
        sr = validation_success(e["train"], e["validation"])
        best = max(best, sr)
        n = episodes * max(1, len(e["validation"]))
        if sr >= best - math.sqrt(best * (1.0 - best) / n):
            pick = i
    return pick


class RunLog:
    """Writes and reads the files of one run directory (see the module docstring)."""

    def __init__(self, out: Path) -> None:
        """Creates ``out`` if needed; nothing is written yet."""
        self.out = Path(out)
        self.out.mkdir(parents=True, exist_ok=True)
        self._csv = None
        self._writer = None
        self.tb = None

    @property
    def checkpoint_path(self) -> Path:
        """``checkpoint.pkl``."""
        return self.out / "checkpoint.pkl"

    def write_config(
        self,
        algo: str,
        sensors: str,
        seed: int,
        agent_cfg: Any,
        enc_cfg: Any,
        tcfg: Any,
        config_file: Path,
    ) -> None:
        """``config.json``: what export.py and plots.py read back."""
        record = {
            "algo": algo,
            "sensors": sensors,
            "seed": seed,
            "agent": agent_cfg.to_dict(),
            "encoder": dataclasses.asdict(enc_cfg),
            "train": dataclasses.asdict(tcfg),
            "config_file": str(config_file),
        }
        (self.out / "config.json").write_text(json.dumps(record, indent=2))

    def write_sim_config(self, sim_cfg: dict) -> str:
        """``sim.yaml``; returns its path (what the run's envs and evaluations load)."""
        path = self.out / "sim.yaml"
        path.write_text(yaml.safe_dump(sim_cfg, sort_keys=False))
        return str(path)

    # -- checkpoints ----------------------------------------------------------------------

    def save_checkpoint(
        self, learner: Any, step: int, stats: TrainStats, rng: np.random.Generator
    ) -> None:
        """``checkpoint.pkl``, replaced atomically (a crash mid-write leaves the old one)."""
        state = {
            "learner": learner.state_dict(),
            "step": step,
            "episodes": stats.episodes,
            "history": list(stats.history),
            "rng": rng,
            "torch_rng": torch.get_rng_state(),
        }
        tmp = self.checkpoint_path.with_suffix(".tmp")
        with tmp.open("wb") as f:
            pickle.dump(state, f, protocol=pickle.HIGHEST_PROTOCOL)
        tmp.replace(self.checkpoint_path)

    def load_checkpoint(self, learner: Any) -> dict[str, Any] | None:
        """Restores ``learner`` and torch's random state from ``checkpoint.pkl``; returns the
        checkpoint (``step``, ``episodes``, ``history``, ``rng`` for the caller), or None where
        there is none."""
        if not self.checkpoint_path.exists():
            return None
        with self.checkpoint_path.open("rb") as f:
            ck = pickle.load(f)
        if "learner" not in ck:  # checkpoints written before the learners (SAC-P, SAC only)
            ck["learner"] = {k: ck[k] for k in ("agent", "buffer", "n_updates_due")}
        learner.load_state_dict(ck["learner"])
        torch.set_rng_state(ck["torch_rng"])
        return ck

    # -- logs -----------------------------------------------------------------------------

    def open_logs(self) -> None:
        """``progress.csv`` (appended to; the header where it is new) and TensorBoard."""
        self._csv = (self.out / "progress.csv").open("a", newline="")
        self._writer = csv.writer(self._csv)
        if self._csv.tell() == 0:
            self._writer.writerow(PROGRESS_COLUMNS)
        try:
            from torch.utils.tensorboard import SummaryWriter

            self.tb = SummaryWriter(str(self.out / "tb"))
        except ImportError:  # tensorboard missing: CSV only
            self.tb = None

    def log_eval(
        self,
        step: int,
        result: dict[str, float],
        validation: dict[str, dict[str, float]],
        actor: torch.nn.Module,
        episodes: int,
    ) -> None:
        """One periodic evaluation: ``actor_best.pt`` where this evaluation is the one
        :func:`select_evaluation` picks (``episodes``: per validation scenario, or of the
        training scenario without validation), a line of ``eval.jsonl`` (``selected``: whether
        it did), the ``[eval]`` console line and TensorBoard."""
        val = validation
        path = self.out / "eval.jsonl"
        evals = [json.loads(x) for x in path.read_text().splitlines()] if path.exists() else []
        record = {"step": step, "train": result, "validation": val}
        record["selected"] = select_evaluation([*evals, record], episodes) == len(evals)
        if record["selected"]:
            torch.save(actor.state_dict(), self.out / "actor_best.pt")
        with path.open("a") as f:
            f.write(json.dumps(record) + "\n")
        tqdm.write(
            f"[eval] step {step}: success {result['SR']:.2f} "
            f"collision {result['CR']:.2f} "
            f"return {result['return']:.1f} ATS {result['ATS']:.1f}"
            + (f" at bounds {result['at_bounds']:.2f}" if "at_bounds" in result else "")
            + "".join(f" | {n} {m['SR']:.2f}" for n, m in val.items())
        )
        if result.get("at_bounds", 0.0) >= SATURATION_WARNING:
            tqdm.write(
                f"[train] warning: {result['at_bounds']:.0%} of the evaluation's decisions have "
                "every action at its bound: the actor's tanh is saturated, where its gradient "
                "vanishes. Our TD3 seeds sat so for 50,000 transitions and more after the warm-up "
                "(two of three got out, docs/results.md); a run that stays there has collapsed."
            )
        if self.tb:
            for k, v in result.items():
                self.tb.add_scalar(f"eval/{k}", v, step)
            for n, m in val.items():
                self.tb.add_scalar(f"validation/{n}/SR", m["SR"], step)

    def log_progress(
        self,
        step: int,
        wall_s: float,
        stats: TrainStats,
        eval_result: dict[str, float],
        alpha: float,
        log_every: int,
    ) -> None:
        """One row of ``progress.csv`` and its TensorBoard scalars (the evaluation columns are
        empty unless an evaluation ran since the last row; reward terms per ``log_every``)."""
        sr, ret = stats.success_rate(), stats.mean_return()
        terms_mean = stats.terms_sum / max(1, log_every)
        self._writer.writerow(
            [
                step,
                f"{wall_s:.1f}",
                stats.episodes,
                f"{sr:.4f}",
                f"{ret:.2f}",
                eval_result.get("SR", ""),
                eval_result.get("CR", ""),
                eval_result.get("return", ""),
                eval_result.get("ATS", ""),
                f"{alpha:.5f}" if np.isfinite(alpha) else "",
                stats.metrics.get("loss/critic", ""),
                stats.metrics.get("loss/actor", ""),
                f"{step / max(stats.t_env, 1e-9):.0f}",
                f"{stats.updates / max(stats.t_upd, 1e-9):.1f}",
                *[f"{t:.4f}" for t in terms_mean],
            ]
        )
        self._csv.flush()
        if self.tb:
            self.tb.add_scalar("train/success_rate_100ep", sr, step)
            self.tb.add_scalar("train/return_100ep", ret, step)
            for k, v in stats.metrics.items():
                self.tb.add_scalar(k, v, step)
            for t, v in zip(REWARD_TERMS, terms_mean, strict=False):
                self.tb.add_scalar(f"reward_terms/{t}", v, step)

    def close_progress(self) -> None:
        """Closes ``progress.csv`` (TensorBoard stays open for the summary)."""
        if self._csv is not None:
            self._csv.close()

    # -- results --------------------------------------------------------------------------

    def save_actor(self, actor: torch.nn.Module) -> None:
        """``actor.pt``: the final actor's state dict (export.py turns it into TorchScript)."""
        torch.save(actor.state_dict(), self.out / "actor.pt")

    def write_summary(self, summary: dict[str, Any]) -> None:
        """``summary.json``."""
        (self.out / "summary.json").write_text(strict_json(summary, indent=2))

    def close(self) -> None:
        """Closes what is still open."""
        self.close_progress()
        if self.tb:
            self.tb.close()
