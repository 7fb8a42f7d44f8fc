"""The run directory (runlog.py): checkpoints round-trip and read the pre-learner format, the
progress row's episode statistics leave demonstrations out."""

import pickle

import numpy as np
import torch

from uav_fusion_nav_trainer.envs import OUTCOMES, REWARD_TERMS
from uav_fusion_nav_trainer.runlog import (
    PROGRESS_COLUMNS,
    RunLog,
    TrainStats,
    select_evaluation,
)


class FakeLearner:
    """Holds whatever state it is given (the learners' state_dict protocol)."""

    def __init__(self, state=None):
        self.state = state

    def state_dict(self):
        return self.state

    def load_state_dict(self, state):
        self.state = state


def test_checkpoint_round_trip_restores_counters_and_random_states(tmp_path):
    run = RunLog(tmp_path)
    assert run.load_checkpoint(FakeLearner()) is None  # nothing to resume
    stats = TrainStats(episodes=7, history=[(1, 2.0), (0, -1.0)])
    rng = np.random.default_rng(5)
    rng.random(3)
    torch.manual_seed(9)
    run.save_checkpoint(FakeLearner({"agent": {"w": 1}}), 96, stats, rng)
    want_torch = torch.get_rng_state()
    want_rng = rng.random()
    torch.rand(10)  # move the generator on: loading must put it back

    again = RunLog(tmp_path)
    learner = FakeLearner()
    ck = again.load_checkpoint(learner)
    assert learner.state == {"agent": {"w": 1}}
    assert (ck["step"], ck["episodes"], ck["history"]) == (96, 7, [(1, 2.0), (0, -1.0)])
    assert ck["rng"].random() == want_rng
    assert torch.equal(torch.get_rng_state(), want_torch)
    assert not (tmp_path / "checkpoint.tmp").exists()  # written beside, then renamed


def test_checkpoint_of_the_format_before_the_learners_resumes(tmp_path):
    old = {
        "agent": {"actor": 1},
        "buffer": {"size": 3},
        "n_updates_due": 0.5,
        "step": 40,
        "episodes": 2,
        "history": [],
        "rng": np.random.default_rng(0),
        "torch_rng": torch.get_rng_state(),
    }  # no "learner", no "best_val_sr"
    with (tmp_path / "checkpoint.pkl").open("wb") as f:
        pickle.dump(old, f)
    run, learner = RunLog(tmp_path), FakeLearner()
    assert run.load_checkpoint(learner)["step"] == 40
    assert learner.state == {"agent": {"actor": 1}, "buffer": {"size": 3}, "n_updates_due": 0.5}


def test_stats_count_demonstrations_as_episodes_but_not_as_the_learner_success():
    stats = TrainStats()
    success, collision = OUTCOMES.index("success"), OUTCOMES.index("collision")
    info = {
        "done": np.array([True, True, False, True]),
        "outcome": np.array([success, success, 0, collision]),
        "episode_return": np.array([200.0, 150.0, 0.0, -50.0]),
        "terms": np.ones((4, len(REWARD_TERMS))),
    }
    stats.record_step(info, demo_envs=1)  # env 0 is the oracle's
    assert stats.episodes == 3
    assert list(stats.history) == [(1, 150.0), (0, -50.0)]
    assert stats.success_rate() == 0.5 and stats.mean_return() == 50.0
    np.testing.assert_array_equal(stats.terms_sum, 4.0)


def test_progress_csv_header_written_once_across_resumes(tmp_path):
    for step in (40, 80):
        run = RunLog(tmp_path)
        run.open_logs()
        run.log_progress(step, 1.0, TrainStats(), {}, float("nan"), 40)
        run.close()
    lines = (tmp_path / "progress.csv").read_text().splitlines()
    assert lines[0] == ",".join(PROGRESS_COLUMNS)
    assert [line.split(",")[0] for line in lines[1:]] == ["40", "80"]
    assert lines[1].split(",")[PROGRESS_COLUMNS.index("alpha")] == ""  # no temperature: empty


def _evals(*rates):
    return [
        {"step": 25_000 * (i + 1), "train": {"SR": 0.5}, "validation": {"a": {"SR": r}}}
        for i, r in enumerate(rates)
    ]


def test_model_selection_takes_the_latest_evaluation_within_one_se_of_the_best():
    # seed 1 of sacp_guide.yaml's curve (means of three families, 48 episodes each): the best,
    # 0.965 at 100k, has an SE of sqrt(0.965 x 0.035 / 144) = 0.0153, so 0.951 at 300k is a tie
    curve = [0.0, 0.792, 0.958, 0.965, 0.924, 0.924, 0.958, 0.944, 0.917, 0.944, 0.958, 0.951]
    evals = [
        {
            "step": 25_000 * (i + 1),
            "train": {"SR": 0.0},
            "validation": {f"v{k}": {"SR": r} for k in range(3)},
        }
        for i, r in enumerate(curve)
    ]
    assert evals[select_evaluation(evals, 48)]["step"] == 300_000
    # the argmax where nothing later is within one SE; more episodes: a smaller SE
    assert select_evaluation(_evals(0.5, 0.9, 0.8), 48) == 1
    assert select_evaluation(_evals(0.5, 0.9, 0.87), 48) == 2
    assert select_evaluation(_evals(0.5, 0.9, 0.87), 1000) == 1
    assert select_evaluation([], 48) is None
    # no validation scenarios: the training scenario's held-out success
    no_val = [
        {"step": 1, "train": {"SR": 0.9}, "validation": {}},
        {"step": 2, "train": {"SR": 0.5}, "validation": {}},
    ]
    assert select_evaluation(no_val, 64) == 0


def test_log_eval_writes_actor_best_where_the_rule_selects_and_marks_the_record(tmp_path):
    import json

    run = RunLog(tmp_path)
    actor = torch.nn.Linear(2, 1)
    for i, rate in enumerate((0.5, 0.9, 0.6, 0.88)):
        with torch.no_grad():
            actor.weight.fill_(float(i))
        run.log_eval(i, {"SR": 0.5, "CR": 0, "return": 0, "ATS": 0}, {"v": {"SR": rate}}, actor, 48)
    marks = [json.loads(x)["selected"] for x in (tmp_path / "eval.jsonl").read_text().splitlines()]
    assert marks == [True, True, False, True]  # 0.88 is within 0.9's SE (0.043) of 48 episodes
    assert float(torch.load(tmp_path / "actor_best.pt")["weight"][0, 0]) == 3.0


def test_log_eval_warns_of_a_saturated_actor_only_past_the_threshold(tmp_path, capsys):
    from uav_fusion_nav_trainer.runlog import SATURATION_WARNING

    run = RunLog(tmp_path)
    actor = torch.nn.Linear(2, 1)
    for step, at_bounds in enumerate((SATURATION_WARNING - 0.01, SATURATION_WARNING)):
        result = {
            "SR": 0.0,
            "CR": 0.5,
            "return": -30.0,
            "ATS": float("nan"),
            "at_bounds": at_bounds,
        }
        run.log_eval(step, result, {}, actor, 48)
    lines = capsys.readouterr().out.splitlines()
    assert [line.startswith("[train] warning") for line in lines] == [False, False, True]
    assert f"at bounds {SATURATION_WARNING - 0.01:.2f}" in lines[0]
