"""n-step returns (uav_fusion_nav_trainer.nstep, sac.n_step): the transitions the accumulator
hands to the replay buffer, the discount of the soft target, and a trainer run with n = 3."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from uav_fusion_nav_trainer.nstep import NStepAccumulator
from uav_fusion_nav_trainer.per import PrioritizedReplayBuffer
from uav_fusion_nav_trainer.sac_p import SACP, SACPConfig


def _collect(n: int, gamma: float, rewards, ends):
    """Runs the accumulator over scripted steps of 2 envs. ``rewards[t][i]``; ``ends[t][i]`` is
    '' (flying), 'term' or 'trunc'. Observation = (env, step within the episode), next obs the
    same for the step after. Returns the transitions as tuples."""
    acc = NStepAccumulator(n, gamma, 2)
    out = []

    def add(obs, action, reward, next_obs, done, nsteps):
        for j in range(len(reward)):
            out.append(
                (
                    tuple(obs["id"][j]),
                    float(action[j, 0]),
                    float(reward[j]),
                    tuple(next_obs["id"][j]),
                    bool(done[j]),
                    int(nsteps[j]),
                )
            )

    step = [0, 0]
    for t, (r, e) in enumerate(zip(rewards, ends, strict=True)):
        obs = {"id": np.array([[i, step[i]] for i in range(2)], np.float32)}
        nxt = {"id": np.array([[i, step[i] + 1] for i in range(2)], np.float32)}
        action = np.array([[t, 0.0], [t, 0.0]], np.float32)
        term = np.array([x == "term" for x in e])
        trunc = np.array([x == "trunc" for x in e])
        acc.push(obs, action, np.array(r, np.float32), nxt, term, trunc, add)
        for i in range(2):
            step[i] = 0 if e[i] else step[i] + 1
    return out


def test_each_step_leaves_once_with_its_discounted_n_step_return():
    g = 0.5
    # env 0: 5 steps, terminated at the 5th; env 1: 3 steps truncated, then 2 flying.
    rewards = [[1, 10], [2, 20], [3, 30], [4, 40], [5, 50]]
    ends = [["", ""], ["", ""], ["", "trunc"], ["", ""], ["term", ""]]
    got = _collect(3, g, rewards, ends)
    env0 = sorted(x for x in got if x[0][0] == 0)
    assert env0 == [
        ((0, 0), 0.0, 1 + g * 2 + g * g * 3, (0, 3), False, 3),
        ((0, 1), 1.0, 2 + g * 3 + g * g * 4, (0, 4), False, 3),
        ((0, 2), 2.0, 3 + g * 4 + g * g * 5, (0, 5), True, 3),
        ((0, 3), 3.0, 4 + g * 5, (0, 5), True, 2),
        ((0, 4), 4.0, 5.0, (0, 5), True, 1),
    ]
    env1 = sorted(x for x in got if x[0][0] == 1)
    # the truncated episode bootstraps (done False) from its final observation (1, 3)
    assert env1 == [
        ((1, 0), 0.0, 10 + g * 20 + g * g * 30, (1, 3), False, 3),
        ((1, 1), 1.0, 20 + g * 30, (1, 3), False, 2),
        ((1, 2), 2.0, 30.0, (1, 3), False, 1),
    ]  # its next two steps still wait for a third


def test_one_step_is_the_plain_transition():
    rewards = [[1, 2], [3, 4], [5, 6]]
    ends = [["", ""], ["term", ""], ["", "trunc"]]
    got = sorted(_collect(1, 0.9, rewards, ends))
    assert got == [
        ((0, 0), 0.0, 1.0, (0, 1), False, 1),
        ((0, 0), 2.0, 5.0, (0, 1), False, 1),
        ((0, 1), 1.0, 3.0, (0, 2), True, 1),
        ((1, 0), 0.0, 2.0, (1, 1), False, 1),
        ((1, 1), 1.0, 4.0, (1, 2), False, 1),
        ((1, 2), 2.0, 6.0, (1, 3), False, 1),
    ]


def test_invalid_n_is_refused():
    with pytest.raises(ValueError, match="n_step"):
        NStepAccumulator(0, 0.99, 2)


def test_the_buffer_keeps_nsteps_and_refuses_out_of_range():
    buf = PrioritizedReplayBuffer(8, {"x": ((1,), np.float32)})
    obs = {"x": np.zeros((2, 1), np.float32)}
    buf.add(obs, np.zeros((2, 2)), np.zeros(2), obs, np.zeros(2, bool), np.array([3, 1]))
    buf.add(obs, np.zeros((2, 2)), np.zeros(2), obs, np.zeros(2, bool))  # default 1
    assert buf.nsteps[:4].tolist() == [3, 1, 1, 1]
    batch, idx, _ = buf.sample(4, 1.0, as_tensors=False)
    np.testing.assert_array_equal(batch["nsteps"], buf.nsteps[idx])
    with pytest.raises(ValueError, match="nsteps"):
        buf.add(obs, np.zeros((2, 2)), np.zeros(2), obs, np.zeros(2, bool), np.array([0, 1]))


def test_the_soft_target_discounts_by_gamma_to_the_k():
    agent = SACP(SACPConfig(hidden=(16, 16), gamma=0.9), sensors="lidar")
    b = 6
    next_obs = {"lidar": torch.rand(b, 128), "state": torch.rand(b, 5)}
    reward, done, alpha = torch.rand(b), torch.tensor([0, 0, 0, 0, 1, 1.0]), torch.tensor(0.1)

    def target(k):
        torch.manual_seed(0)  # the same a' ~ pi(.|s') for every k
        return agent.soft_target(next_obs, reward, done, k, alpha)

    one = target(None)
    torch.testing.assert_close(target(torch.ones(b)), one)
    three = target(torch.full((b,), 3.0))
    torch.testing.assert_close(three - reward, 0.81 * (one - reward))  # 0.9**3 / 0.9
    torch.testing.assert_close(three[4:], reward[4:])  # terminated: no bootstrap
