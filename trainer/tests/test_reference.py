"""uav-fusion-reference: the trainer's algorithms on a standard task (Pendulum-v1), short runs."""

import numpy as np
import pytest
import torch

from uav_fusion_nav_trainer.reference import SETTINGS, _table, evaluate_policy, main, train_ours

torch.set_num_threads(1)


@pytest.mark.parametrize("algo", list(SETTINGS))
def test_our_learners_train_on_a_gym_task_through_the_uav_training_path(algo):
    policy, info = train_ours(algo, seed=0, steps=300)
    assert info["steps"] >= 300
    # Pendulum's action is one torque in [-2, 2] N m: the normalised action scaled to its bounds
    a = policy(np.zeros(3, np.float32))
    assert a.shape == (1,) and -2.0 <= float(a[0]) <= 2.0
    rets = evaluate_policy(policy, episodes=1)
    assert len(rets) == 1 and -2000.0 < rets[0] <= 0.0  # 200 steps of Pendulum's cost


def test_the_table_compares_each_algorithm_in_sb3_sds():
    rows = [
        {"algo": "sac", "impl": impl, "seed": s, "steps": 20000, "return_mean": r}
        for impl, rs in (("ours", (-150.0, -170.0, -160.0)), ("sb3", (-140.0, -160.0, -150.0)))
        for s, r in enumerate(rs)
    ]
    line = [row for row in _table(rows).splitlines() if row.startswith("| sac")][0]
    # ours -160 +- 10 against SB3's -150 +- 10: one SB3 SD below
    assert "-160.0 +- 10.0" in line and "-150.0 +- 10.0" in line and "-1.00" in line


def test_a_rerun_skips_what_the_results_hold(tmp_path, capsys):
    args = ["--algos", "sac", "--impls", "ours", "--seeds", "0", "--steps", "150"]
    args += ["--eval-episodes", "1", "--out", str(tmp_path)]
    assert main(args) == 0
    first = (tmp_path / "results.json").read_text()
    assert main(args) == 0  # nothing left to run: the file is unchanged
    assert (tmp_path / "results.json").read_text() == first
    assert (tmp_path / "reference.md").exists()
