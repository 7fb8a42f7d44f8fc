"""The run directory (runlog.py): checkpoints round-trip and read the pre-learner format, the
progress row's episode statistics leave demonstrations out."""

import pickle

import numpy as np
import torch

from uav_fusion_nav_trainer.envs import OUTCOMES, REWARD_TERMS
from uav_fusion_nav_trainer.runlog import PROGRESS_COLUMNS, RunLog, TrainStats


class FakeLearner:
    """Holds whatever state it is given (the learners' state_dict protocol)."""

    def __init__(self, state=None):
        self.state = state

    def state_dict(self):
        return self.state

    def load_state_dict(self, state):
        self.state = state


def test_checkpoint_round_trip_restores_counters_random_states_and_best(tmp_path):
    run = RunLog(tmp_path)
    assert run.load_checkpoint(FakeLearner()) is None  # nothing to resume
    stats = TrainStats(episodes=7, history=[(1, 2.0), (0, -1.0)])
    rng = np.random.default_rng(5)
    rng.random(3)
    torch.manual_seed(9)
    run.best_val_sr = 0.25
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
    assert again.best_val_sr == 0.25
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
    assert run.best_val_sr == -1.0  # any evaluation will write actor_best.pt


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
