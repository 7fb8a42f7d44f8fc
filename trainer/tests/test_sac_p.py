"""SAC-P update, the training CLI end to end on a tiny budget, and the TorchScript export."""

import json
import subprocess
import sys

import numpy as np
import pytest
import torch

from uav_fusion_nav_trainer.per import PrioritizedReplayBuffer, default_obs_spec
from uav_fusion_nav_trainer.sac_p import SACP, SACPConfig

torch.set_num_threads(1)


def _batch(n=64, seed=0):
    g = torch.Generator().manual_seed(seed)
    obs = {
        "lidar": torch.rand(n, 128, generator=g),
        "depth_features": torch.rand(n, 128, generator=g),
        "state": torch.rand(n, 5, generator=g),
    }
    nxt = {k: torch.rand(v.shape, generator=g) for k, v in obs.items()}
    return {
        "obs": obs,
        "next_obs": nxt,
        "action": torch.rand(n, 2, generator=g) * 2 - 1,
        "reward": torch.rand(n, generator=g) * 10,
        "done": (torch.rand(n, generator=g) < 0.1).float(),
    }


def test_update_fits_the_soft_bellman_target_and_moves_targets_by_tau():
    torch.manual_seed(0)
    agent = SACP(SACPConfig(hidden=(64, 64), critic_lr=1e-3), "fusion", depth_features=True)
    batch, w = _batch(), torch.ones(64)
    before = [p.clone() for p in agent.critic_target.parameters()]
    critic_before = [p.clone() for p in agent.critic.parameters()]
    td0, m0 = agent.update(batch, w)
    # EMA: target' = (1 - tau) target + tau critic_new
    tau = agent.cfg.tau
    for b, cb, p, c in zip(
        before,
        critic_before,
        agent.critic_target.parameters(),
        agent.critic.parameters(),
        strict=False,
    ):
        torch.testing.assert_close(p, (1 - tau) * b + tau * c)
        assert not torch.equal(cb, c)  # the critic did move
    for _ in range(150):
        td, m = agent.update(batch, w)
    assert td.shape == (64,) and np.all(np.isfinite(td))
    assert m["loss/critic"] < 0.5 * m0["loss/critic"]  # regression onto the soft target works
    assert agent.updates == 151


def test_importance_weights_scale_the_critic_loss():
    torch.manual_seed(1)
    a = SACP(SACPConfig(hidden=(32, 32)), "lidar", depth_features=True)
    b = SACP(SACPConfig(hidden=(32, 32)), "lidar", depth_features=True)
    b.load_state_dict(a.state_dict())
    batch = _batch(seed=3)
    batch["obs"].pop("depth_features")
    batch["next_obs"].pop("depth_features")
    torch.manual_seed(5)
    _, ma = a.update(batch, torch.ones(64))
    torch.manual_seed(5)
    _, mb = b.update(batch, torch.full((64,), 0.5))
    assert mb["loss/critic"] == pytest.approx(0.5 * ma["loss/critic"], rel=1e-5)


def test_temperature_falls_when_entropy_exceeds_target():
    torch.manual_seed(2)
    agent = SACP(SACPConfig(hidden=(32, 32), alpha_lr=1e-2), "fusion", depth_features=True)
    agent.target_entropy = -10.0  # far below the initial policy's entropy
    a0 = agent.alpha
    for _ in range(20):
        agent.update(_batch(), torch.ones(64))
    assert agent.alpha < a0


def test_uniform_buffer_when_not_prioritized():
    buf = PrioritizedReplayBuffer(100, default_obs_spec(depth_features=True), lam=0.0)
    obs = {
        "lidar": np.zeros((10, 128), np.float32),
        "depth_features": np.zeros((10, 128), np.float32),
        "state": np.zeros((10, 5), np.float32),
    }
    buf.add(obs, np.zeros((10, 2)), np.zeros(10), obs, np.zeros(10, bool))
    buf.update_priorities(np.arange(10), np.arange(10) * 5.0)
    np.testing.assert_allclose(buf.probabilities(), 0.1)


TINY = """
algo: sacp
sac: {batch_size: 16, buffer_size: 2000, hidden: [32, 32]}
encoder: {samples: 64, iterations: 3, batch_size: 8, num_envs: 4}
train: {num_envs: 4, total_steps: 160, learning_starts: 64, updates_per_step: 0.25,
        eval_every: 80, eval_episodes: 4, checkpoint_every: 80, log_every: 40}
"""


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("run")
    cfg = d / "tiny.yaml"
    cfg.write_text(TINY)
    cmd = [
        sys.executable,
        "-m",
        "uav_fusion_nav_trainer.train",
        "--config",
        str(cfg),
        "--out",
        str(d / "run"),
        "--seed",
        "3",
        "--quiet",
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return d, cmd, proc.stdout


def test_train_cli_writes_logs_checkpoint_and_summary(tiny_run):
    d, _, stdout = tiny_run
    run = d / "run"
    assert "[train] done: sacp fusion seed 3" in stdout
    for f in (
        "config.json",
        "encoder.pt",
        "actor.pt",
        "checkpoint.pkl",
        "summary.json",
        "progress.csv",
    ):
        assert (run / f).exists(), f
    rows = (run / "progress.csv").read_text().strip().splitlines()
    assert rows[0].startswith("step,wall_s,episodes") and len(rows) >= 4
    assert "term_collision" in rows[0]
    summary = json.loads((run / "summary.json").read_text())
    assert summary["steps"] == 160 and 0.0 <= summary["final_eval"]["SR"] <= 1.0


def test_resume_continues_from_the_checkpoint(tiny_run):
    d, cmd, _ = tiny_run
    proc = subprocess.run(
        cmd + ["--resume", "--steps", "240"], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "resumed from" in proc.stdout and "at step 160" in proc.stdout
    assert json.loads((d / "run" / "summary.json").read_text())["steps"] == 240


def test_export_roundtrip_and_manifest(tiny_run, tmp_path):
    d, _, _ = tiny_run
    from uav_fusion_nav_trainer.export import export_models

    m = export_models(d / "run", tmp_path / "model")
    assert m["sensors"] == "fusion" and set(m["files"]) == {"actor", "depth_encoder"}
    assert m["observation"]["lidar"]["shape"] == [128]
    assert m["observation"]["depth"]["shape"] == [4, 64, 64]
    actor = torch.jit.load(str(tmp_path / "model" / "actor.pt"))
    enc = torch.jit.load(str(tmp_path / "model" / "depth_encoder.pt"))
    depth = torch.rand(3, 4, 64, 64)
    a = actor(torch.rand(3, 128), enc(depth), torch.rand(3, 5))
    assert a.shape == (3, 2) and bool((a.abs() <= 1).all())
    # The exported actor is the trained one: same output as the Python actor's tanh(mean).
    from uav_fusion_nav_trainer.networks import Actor

    py = Actor("fusion", depth_features=True, hidden=(32, 32))
    py.load_state_dict(torch.load(d / "run" / "actor.pt"))
    obs = {"lidar": torch.rand(3, 128), "depth_features": enc(depth), "state": torch.rand(3, 5)}
    torch.testing.assert_close(
        actor(obs["lidar"], obs["depth_features"], obs["state"]),
        py.deterministic(obs),
        atol=1e-5,
        rtol=1e-5,
    )
