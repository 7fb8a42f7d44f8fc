"""SAC-P update (and its action gain), encoder pre-training and feature standardisation, the
training CLI end to end on a tiny budget, and the TorchScript export."""

import json
import math
import pickle
import subprocess
import sys

import numpy as np
import pytest
import torch

from uav_fusion_nav_trainer.networks import Actor, DepthEncoder, tanh_gaussian_log_prob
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


def _plain_tanh_forward(actor):
    """The actor's sample as it was before the action gain (plain tanh)."""

    def forward(obs):
        mean, log_std = actor.dist_params(obs)
        u = mean + torch.exp(log_std) * torch.randn_like(mean)
        return torch.tanh(u), tanh_gaussian_log_prob(u, mean, log_std), torch.tanh(mean)

    return forward


def test_action_gain_one_is_the_plain_tanh_update_bit_for_bit():
    cfg = SACPConfig(hidden=(32, 32))
    assert cfg.action_gain == 1.0 and cfg.to_dict()["action_gain"] == 1.0
    torch.manual_seed(6)
    a = SACP(cfg, "fusion", depth_features=True)
    b = SACP(cfg, "fusion", depth_features=True)
    b.load_state_dict(a.state_dict())
    b.actor.forward = _plain_tanh_forward(b.actor)
    for i in range(3):
        batch = _batch(seed=10 + i)
        torch.manual_seed(20 + i)
        td_a, m_a = a.update(batch, torch.ones(64))
        torch.manual_seed(20 + i)
        td_b, m_b = b.update(batch, torch.ones(64))
        assert np.array_equal(td_a, td_b) and m_a == m_b
    for net in ("actor", "critic", "critic_target"):
        for pa, pb in zip(getattr(a, net).parameters(), getattr(b, net).parameters(), strict=True):
            assert torch.equal(pa, pb), net
    assert torch.equal(a.log_alpha, b.log_alpha)


def test_action_gain_critics_only_see_clamped_actions():
    gain = 1.2
    torch.manual_seed(7)
    agent = SACP(SACPConfig(hidden=(32, 32), action_gain=gain), "fusion", depth_features=True)
    assert agent.actor.action_gain == gain
    with torch.no_grad():  # push the pre-clamp actions beyond +-1 for many samples
        agent.actor.mean_head.bias.copy_(torch.tensor([1.5, -1.5]))
    batch = _batch(seed=4)
    acted = agent.act(batch["obs"])
    assert np.all(np.abs(acted) <= 1) and np.any(acted == 1) and np.any(acted == -1)
    det = agent.act(batch["obs"], deterministic=True)
    assert np.all(det[:, 0] == 1) and np.all(det[:, 1] == -1)
    seen = []
    for critic in (agent.critic, agent.critic_target):
        critic.register_forward_hook(lambda m, args, out: seen.append(args[1].detach().clone()))
    torch.manual_seed(8)
    agent.update(batch, torch.ones(64))
    # target(a' ~ pi(s')), critic(stored action), critic(a ~ pi(s)) in the actor loss
    assert len(seen) == 3
    assert torch.equal(seen[1], batch["action"])
    for acts in seen:
        assert bool((acts.abs() <= 1).all())
    for acts in (seen[0], seen[2]):  # the actor's samples: clamped, many exactly at the bounds
        assert bool((acts.abs() == 1).any()) and bool((acts.abs() < 1).any())
    # the actor loss's log-prob is that of g tanh(u): -log(g) per dimension vs plain tanh
    plain = Actor("fusion", True, hidden=(32, 32))
    plain.load_state_dict(agent.actor.state_dict())
    torch.manual_seed(9)
    _, lp_gain, _ = agent.actor(batch["obs"])
    torch.manual_seed(9)
    _, lp_plain, _ = plain(batch["obs"])
    torch.testing.assert_close(lp_gain, lp_plain - 2 * math.log(gain), atol=1e-5, rtol=0)


def _lidar_run(tmp_path, cfg, agent, actor_file="actor.pt"):
    """A run directory as uav-fusion-train leaves it, of a LiDAR-only SAC-P (config.json and
    the actor's weights under ``actor_file``), for the exporter."""
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.json").write_text(
        json.dumps({"algo": "sacp", "sensors": "lidar", "seed": 0, "agent": cfg.to_dict()})
    )
    torch.save(agent.actor.state_dict(), run / actor_file)
    return run


def test_export_best_names_the_evaluation_that_wrote_actor_best(tmp_path):
    from uav_fusion_nav_trainer.export import export_models

    cfg = SACPConfig(hidden=(32, 32))
    agent = SACP(cfg, "lidar", depth_features=True)
    run = _lidar_run(tmp_path, cfg, agent, "actor_best.pt")

    def write(records):
        (run / "eval.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))

    def rec(step, sr, **kw):
        return {"step": step, "train": {"SR": 0.0}, "validation": {"v": {"SR": sr}}, **kw}

    # the run's own mark, not the argmax: 200 was selected (within one SE), 300 was not
    write(
        [rec(100, 0.9, selected=True), rec(200, 0.88, selected=True), rec(300, 0.5, selected=False)]
    )
    m = export_models(run, tmp_path / "model", best=True)
    assert m["training"]["actor"]["step"] == 200
    # a run from before the marks: the argmax, the latest on ties (what its actor_best.pt is)
    write([rec(100, 0.9), rec(200, 0.88), rec(300, 0.9)])
    m = export_models(run, tmp_path / "model2", best=True)
    assert m["training"]["actor"]["step"] == 300


def test_export_uses_the_runs_action_gain(tmp_path):
    from uav_fusion_nav_trainer.export import export_models

    gain = 1.2
    torch.manual_seed(10)
    cfg = SACPConfig(hidden=(32, 32), action_gain=gain)
    agent = SACP(cfg, "lidar", depth_features=True)
    with torch.no_grad():
        agent.actor.mean_head.bias.copy_(torch.tensor([1.5, 0.1]))  # dim 0 clamped, dim 1 not
    run = _lidar_run(tmp_path, cfg, agent)
    m = export_models(run, tmp_path / "model")
    assert set(m["files"]) == {"actor"}
    loaded = torch.jit.load(str(tmp_path / "model" / "actor.pt"))
    obs = {"lidar": torch.rand(5, 128), "state": torch.rand(5, 5)}
    with torch.no_grad():
        got = loaded(obs["lidar"], torch.zeros(5, 128), obs["state"])
        want = agent.actor.deterministic(obs)
        pre = agent.actor.policy_head()(agent.actor.encoder(obs))
    torch.testing.assert_close(got, want, atol=1e-6, rtol=0)
    torch.testing.assert_close(got, torch.clamp(gain * torch.tanh(pre), -1, 1), atol=1e-6, rtol=0)
    assert bool((got[:, 0] == 1).all()) and bool((got[:, 1].abs() < 1).all())


def test_pretrained_encoder_features_are_standardised(tmp_path):
    from uav_fusion_nav_trainer.encoder_pretrain import (
        PretrainConfig,
        collect_depth,
        pretrain_encoder,
    )
    from uav_fusion_nav_trainer.networks import ExportableDepthEncoder, to_torchscript

    cfg = PretrainConfig(samples=64, iterations=3, batch_size=8, num_envs=4)  # as TINY's
    data = collect_depth(cfg.samples, 5, cfg.num_envs, cfg.scenario)
    enc, metrics = pretrain_encoder(cfg, 5, tmp_path, show_progress=False, data=data)
    x = torch.from_numpy(data.astype(np.float32) / 255.0)
    with torch.no_grad():
        feats = enc(x).double()
        raw = enc.raw_features(x)
    assert metrics["feature_std_floored_units"] == 0
    assert metrics["feature_samples"] == 64 and metrics["val_mse"] > 0
    # per unit over the pre-training samples: mean 0, std 1
    np.testing.assert_allclose(feats.mean(0).numpy(), 0.0, atol=1e-4)
    np.testing.assert_allclose(feats.std(0, unbiased=False).numpy(), 1.0, atol=1e-3)
    # no ReLU at the output: the raw features take both signs, no unit is always zero
    assert bool((raw < 0).any()) and not bool((raw == 0).all(dim=0).any())
    # encoder.pt holds the statistics; the TorchScript export computes the same features
    again = DepthEncoder()
    again.load_state_dict(torch.load(tmp_path / "encoder.pt"))
    assert torch.equal(again.feature_mean, enc.feature_mean)
    assert torch.equal(again.feature_std, enc.feature_std)
    assert not torch.equal(again.feature_std, torch.ones(128))
    path = tmp_path / "depth_encoder.pt"
    to_torchscript(ExportableDepthEncoder(again)).save(str(path))
    with torch.no_grad():
        torch.testing.assert_close(
            torch.jit.load(str(path))(x).double(), feats, atol=1e-5, rtol=1e-5
        )
    stored = json.loads((tmp_path / "encoder_metrics.json").read_text())
    assert stored["feature_raw_std_min"] > 0


def _train_lidar(tmp_path, config: str, *args: str, name: str = "run"):
    """Runs the trainer CLI on ``config`` (YAML text), LiDAR-only; returns (process, run dir)."""
    cfg = tmp_path / f"{name}.yaml"
    cfg.write_text(config)
    out = tmp_path / name
    cmd = [sys.executable, "-m", "uav_fusion_nav_trainer.train", "--config", str(cfg)]
    cmd += ["--out", str(out), "--sensors", "lidar", "--quiet", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300), out


def _replay(run) -> dict:
    """The replay buffer's fields from a run's checkpoint."""
    with (run / "checkpoint.pkl").open("rb") as f:
        return pickle.load(f)["learner"]["buffer"]


def test_sac_baseline_trains_from_a_uniform_buffer(tmp_path):
    """``--algo sac`` on SAC-P's config: the run's buffer samples uniformly (lambda 0) and its
    priorities stay equal through the updates, where SAC-P's become unequal."""
    config = """
algo: sacp
sac: {batch_size: 16, buffer_size: 1000, hidden: [32, 32]}
train: {num_envs: 4, total_steps: 200, learning_starts: 64, updates_per_step: 0.5,
        eval_every: 100000, eval_episodes: 4, checkpoint_every: 200, log_every: 100}
"""
    probs = {}
    for algo in ("sac", "sacp"):
        proc, out = _train_lidar(tmp_path, config, "--algo", algo, name=algo)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        buf = PrioritizedReplayBuffer(1000, default_obs_spec())
        buf.__dict__.update(_replay(out))
        assert len(buf) == 200
        probs[algo] = buf.probabilities()
    assert buf.lam > 0  # SAC-P
    np.testing.assert_allclose(probs["sac"], 1 / 200)
    assert probs["sacp"].std() > 1e-4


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
    final = summary["final_eval"]  # every held-out episode ends in exactly one outcome
    assert summary["steps"] == 160
    assert final["SR"] + final["CR"] + final["OR"] + final["TR"] == pytest.approx(1.0)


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
    assert m["inputs"]["actor"][0] == {"name": "lidar", "shape": [-1, 128]}
    actor = torch.jit.load(str(tmp_path / "model" / "actor.pt"))
    enc = torch.jit.load(str(tmp_path / "model" / "depth_encoder.pt"))
    depth = torch.rand(3, 4, 64, 64)
    a = actor(torch.rand(3, 128), enc(depth), torch.rand(3, 5))
    assert a.shape == (3, 2) and bool((a.abs() <= 1).all())
    # The exported depth CNN is the run's encoder.pt, standardisation included.
    py_enc = DepthEncoder()
    py_enc.load_state_dict(torch.load(d / "run" / "encoder.pt"))
    assert not torch.equal(py_enc.feature_std, torch.ones(128))
    with torch.no_grad():
        torch.testing.assert_close(enc(depth), py_enc.eval()(depth), atol=1e-5, rtol=1e-5)
    # The exported actor is the trained one: same output as the Python actor's tanh(mean).
    py = Actor("fusion", depth_features=True, hidden=(32, 32))
    py.load_state_dict(torch.load(d / "run" / "actor.pt"))
    obs = {"lidar": torch.rand(3, 128), "depth_features": enc(depth), "state": torch.rand(3, 5)}
    torch.testing.assert_close(
        actor(obs["lidar"], obs["depth_features"], obs["state"]),
        py.deterministic(obs),
        atol=1e-5,
        rtol=1e-5,
    )


def test_oracle_warmup_demonstrates_successful_episodes():
    from uav_fusion_nav_trainer.envs import OUTCOMES, UavFusionNavVecEnv
    from uav_fusion_nav_trainer.learners import OracleWarmup

    env = UavFusionNavVecEnv(4, scenario="broad/clutter", sensors="lidar", seed=5)
    env.reset(seed=5)
    warm = OracleWarmup(env, noise=0.1)
    rng = np.random.default_rng(0)
    outcomes = []
    while len(outcomes) < 12:
        a = warm.act(rng)
        assert a.shape == (4, 2) and np.all(np.abs(a) <= 1.0)
        _, _, _, _, info = env.step(a)
        outcomes += [OUTCOMES[o] for o in info["outcome"][info["done"]]]
        warm.replan(info["done"])
    # the noisy oracle still reaches the goal almost always (uniform random actions: ~never)
    assert outcomes.count("success") >= 10, outcomes
    env.close()


def test_export_writes_the_runs_own_observation_through_the_cpp_writer(tiny_run, tmp_path):
    """The manifest's observation and action sections are the C++ writer's for the run's own
    sim.yaml (its overrides included), not the repository's config/sim.yaml."""
    import shutil

    import yaml

    from uav_fusion_nav_trainer.export import export_models, manifest_sections

    d, _, _ = tiny_run
    run = tmp_path / "run"
    shutil.copytree(d / "run", run)
    cfg = yaml.safe_load((run / "sim.yaml").read_text())
    cfg.setdefault("observation", {})["distance_max_m"] = 42.0  # as a sim_override would
    cfg["uav"]["steps_per_decision"] = 5
    (run / "sim.yaml").write_text(yaml.safe_dump(cfg))
    m = export_models(run, tmp_path / "model")
    want = manifest_sections(run / "sim.yaml")
    assert m["observation"] == want["observation"]
    assert m["action_scaling"] == want["action_scaling"]
    assert m["observation"]["state"]["distance_max_m"] == 42.0
    assert m["observation"]["decision_period_s"] == pytest.approx(0.5)
    on_disk = json.loads((tmp_path / "model" / "manifest.json").read_text())
    assert on_disk["observation"] == want["observation"]
    # an explicit --sim-config still wins
    m2 = export_models(run, tmp_path / "model2", sim_config=d / "run" / "sim.yaml")
    assert m2["observation"]["state"]["distance_max_m"] == 30.0


def test_oracle_warmup_for_a_forward_only_actor_never_reverses():
    from uav_fusion_nav_trainer.envs import UavFusionNavVecEnv
    from uav_fusion_nav_trainer.learners import OracleWarmup

    env = UavFusionNavVecEnv(4, scenario="broad/clutter", sensors="lidar", seed=5)
    env.reset(seed=5)
    rng = np.random.default_rng(0)
    both = OracleWarmup(env, noise=0.5)
    fwd = OracleWarmup(env, noise=0.5, v_min=0.0)
    a_both = np.concatenate([both.act(rng) for _ in range(20)])
    a_fwd = np.concatenate([fwd.act(rng) for _ in range(20)])
    # the noise pushes some speeds below 0; the forward-only demonstrations clip them to 0
    assert (a_both[:, 0] < 0).any() and (a_fwd[:, 0] >= 0).all() and (a_fwd[:, 0] == 0).any()
    assert (a_fwd[:, 1] < 0).any()  # turn rates keep their sign
    env.close()


def test_forward_only_export_through_the_run_config(tmp_path):
    from uav_fusion_nav_trainer.export import export_models

    torch.manual_seed(11)
    cfg = SACPConfig(hidden=(32, 32), action_gain=1.2, forward_only=True)
    assert cfg.to_dict()["forward_only"] is True
    agent = SACP(cfg, "lidar", depth_features=True)
    run = _lidar_run(tmp_path, cfg, agent)
    export_models(run, tmp_path / "model")
    loaded = torch.jit.load(str(tmp_path / "model" / "actor.pt"))
    obs = {"lidar": torch.rand(64, 128), "state": torch.rand(64, 5)}
    with torch.no_grad():
        got = loaded(obs["lidar"], torch.zeros(64, 128), obs["state"])
        want = agent.actor.deterministic(obs)
    torch.testing.assert_close(got, want, atol=1e-6, rtol=0)
    assert bool((got[:, 0] >= 0).all())
    # sampled actions for the replay buffer are in the forward range too
    acts = agent.act({k: v for k, v in obs.items()})
    assert (acts[:, 0] >= 0).all() and (acts[:, 0] <= 1).all()


def test_demo_envs_keep_flying_the_oracle_after_the_warm_up(tmp_path):
    """train.demo_envs: after the (uniform) warm-up, envs 0-1 of 4 are driven by the oracle, so
    their replay rows hold successful episodes while the untrained learner's rows hold none."""
    proc, out = _train_lidar(
        tmp_path,
        """
algo: sacp
sac: {batch_size: 16, buffer_size: 4000, hidden: [32, 32]}
train: {scenario: broad/open, num_envs: 4, total_steps: 1600, learning_starts: 64,
        updates_per_step: 0.05, eval_every: 100000, eval_episodes: 4, checkpoint_every: 1600,
        log_every: 800, warmup_noise: 0.0, demo_envs: 2}
""",
        "--seed",
        "1",
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    buf = _replay(out)
    rows = np.arange(64, 1600)  # after the warm-up; row r was written by env r % 4
    successes = buf["reward"][rows] > 100.0  # the +200 completion reward
    demo = successes[rows % 4 < 2].sum()
    learner = successes[rows % 4 >= 2].sum()
    assert demo >= 4 and learner < demo, (demo, learner)


def test_demo_envs_must_leave_the_learner_an_env(tmp_path):
    config = "algo: sacp\ntrain: {num_envs: 4, demo_envs: 4, total_steps: 8}\n"
    proc, _ = _train_lidar(tmp_path, config)
    assert proc.returncode != 0 and "train.demo_envs 4" in proc.stderr, proc.stderr


def test_lidar_clearance_run_caches_free_travel_in_the_replay_and_exports(tmp_path):
    from uav_fusion_nav_trainer.export import export_models
    from uav_fusion_nav_trainer.networks import bin_offsets, free_travel

    proc, out = _train_lidar(
        tmp_path,
        """
algo: sacp
sac: {batch_size: 16, buffer_size: 1000, hidden: [32, 32], lidar_proximity: 0.1,
      lidar_clearance: 0.1}
train: {scenario: broad/clutter, num_envs: 4, total_steps: 240, learning_starts: 64,
        updates_per_step: 0.25, eval_every: 100000, eval_episodes: 4, checkpoint_every: 240,
        log_every: 120}
""",
        "--seed",
        "2",
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    buf = _replay(out)
    for key in ("obs", "next_obs"):
        lidar = torch.from_numpy(buf[key]["lidar"][:240])
        cached = torch.from_numpy(buf[key]["lidar_free"][:240])
        assert (cached < 1.0).any()  # clutter: some rays are closed
        torch.testing.assert_close(cached, free_travel(lidar, 0.1, *bin_offsets(128)))
    m = export_models(out, tmp_path / "model")
    actor = torch.jit.load(str(tmp_path / "model" / "actor.pt"))
    lidar, state = torch.rand(1, 128), torch.rand(1, 5)
    assert m["sensors"] == "lidar" and actor(lidar, torch.rand(1, 128), state).shape == (1, 2)


def test_n_step_run_stores_n_step_transitions_and_resumes_with_the_waiting_ones(tmp_path):
    """``sac.n_step: 3``: the replay holds 3-step transitions (shorter only at episode ends),
    every collected step is in it once or still waiting (at most 2 per env), and the waiting
    steps are in the checkpoint."""
    config = """
algo: sacp
sac: {batch_size: 16, buffer_size: 1000, hidden: [32, 32], n_step: 3}
train: {num_envs: 4, total_steps: 200, learning_starts: 64, updates_per_step: 0.5,
        eval_every: 100000, eval_episodes: 4, checkpoint_every: 200, log_every: 100}
"""
    proc, out = _train_lidar(tmp_path, config)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with (out / "checkpoint.pkl").open("rb") as f:
        learner = pickle.load(f)["learner"]
    buf, waiting = learner["buffer"], learner["nstep"]["_count"]
    size = buf["_size"]
    assert size + waiting.sum() == 200 and waiting.max() <= 2
    k = buf["nsteps"][:size]
    assert set(np.unique(k)) <= {1, 2, 3} and (k == 3).mean() > 0.8


def test_lidar_history_run_trains_on_three_scans_and_exports_them(tmp_path):
    """sim_overrides' observation.lidar_frames reaches the networks, the replay buffer (free
    travel cached per scan) and the export (manifest written by the C++ writer; the actor takes
    [1, 3 x 128])."""
    from uav_fusion_nav_trainer.export import export_models
    from uav_fusion_nav_trainer.networks import bin_offsets, lidar_free_travel

    proc, out = _train_lidar(
        tmp_path,
        """
algo: sacp
sac: {batch_size: 16, buffer_size: 1000, hidden: [32, 32], lidar_proximity: 0.1,
      lidar_clearance: 0.1}
train: {scenario: broad/clutter, num_envs: 4, total_steps: 240, learning_starts: 64,
        updates_per_step: 0.25, eval_every: 100000, eval_episodes: 4, checkpoint_every: 240,
        log_every: 120, sim_overrides: {observation: {lidar_frames: 3}}}
""",
        "--seed",
        "3",
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    buf = _replay(out)
    lidar = torch.from_numpy(buf["obs"]["lidar"][:240])
    assert lidar.shape == (240, 384)
    # next_obs is the same episode's next observation (a finished episode's final one): the
    # newest scan of obs is the middle one of next_obs, in every transition
    nxt = torch.from_numpy(buf["next_obs"]["lidar"][:240])
    assert torch.equal(nxt[:, 128:256], lidar[:, 256:])
    assert not torch.equal(nxt[:, 256:], lidar[:, 256:])  # and a new scan came in
    cached = torch.from_numpy(buf["obs"]["lidar_free"][:240])
    torch.testing.assert_close(cached, lidar_free_travel(lidar, 0.1, 3, *bin_offsets(128)))
    m = export_models(out, tmp_path / "model")
    assert m["observation"]["lidar_frames"] == 3
    assert m["observation"]["lidar"]["shape"] == [384]
    assert m["inputs"]["actor"][0] == {"name": "lidar", "shape": [-1, 384]}
    actor = torch.jit.load(str(tmp_path / "model" / "actor.pt"))
    assert actor(torch.rand(1, 384), torch.rand(1, 128), torch.rand(1, 5)).shape == (1, 2)
    with pytest.raises(RuntimeError):
        actor(torch.rand(1, 128), torch.rand(1, 128), torch.rand(1, 5))


def test_track_memory_run_trains_on_the_longer_state_and_exports_it(tmp_path):
    """sim_overrides' observation.track_lags reaches the networks, the replay buffer and the
    export: the state is 5 + 2 x 2 floats, its track part is the past position in the body frame
    (still 0.5 at an episode's first decision, moving after it), and the exported model is what
    the C++ side loads and decides with on that observation."""
    import uav_fusion_nav_sim as sim

    from uav_fusion_nav_trainer.export import export_models
    from uav_fusion_nav_trainer.paths import default_sim_config

    proc, out = _train_lidar(
        tmp_path,
        """
algo: sacp
sac: {batch_size: 16, buffer_size: 1000, hidden: [32, 32]}
train: {scenario: broad/open, num_envs: 4, total_steps: 240, learning_starts: 64,
        updates_per_step: 0.25, eval_every: 100000, eval_episodes: 4, checkpoint_every: 240,
        log_every: 120, sim_overrides: {observation: {track_lags: [1, 4]}}}
""",
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    buf = _replay(out)
    state = buf["obs"]["state"][:240]
    assert state.shape == (240, 9)
    assert np.all((state >= 0) & (state <= 1))
    moved = np.abs(state[:, 5:] - 0.5).max(axis=1) > 1e-3
    assert 0.5 < moved.mean() < 1.0  # most decisions have a past; episodes' first ones do not
    m = export_models(out, tmp_path / "model")
    assert m["observation"]["state"]["shape"] == [9]
    assert m["observation"]["state"]["track_lags"] == [1, 4]
    assert m["inputs"]["actor"][2] == {"name": "state", "shape": [-1, 9]}
    config = sim.load_sim_config(str(out / "sim.yaml"))
    assert config.state_size == 9 and list(config.track_lags) == [1, 4]
    assert config.model_mismatches(str(tmp_path / "model" / "manifest.json")) == []
    # the track is the model's own: the paper's config (no lags) gives its vehicle, and the
    # memory comes from the manifest
    paper = sim.load_sim_config(str(default_sim_config()))
    assert paper.model_mismatches(str(tmp_path / "model" / "manifest.json")) == []
    memory = sim.model_observation(str(tmp_path / "model" / "manifest.json"))
    assert (memory["lidar_frames"], memory["track_lags"]) == (1, [1, 4])
    assert memory["guide"] == paper.guide and not memory["guide"]["enabled"]
    decider = sim.Decider("policy", config, model_dir=str(tmp_path / "model"))
    assert decider.state_size == 9
    lidar = np.random.default_rng(0).random((3, 128), dtype=np.float32)
    actions = decider.act(lidar, state[:3].copy())
    assert actions.shape == (3, 2) and np.all(np.isfinite(actions))
    with pytest.raises(ValueError, match="state"):
        decider.act(lidar, state[:3, :5].copy())


def test_lidar_history_is_refused_for_algorithms_without_it(tmp_path):
    from uav_fusion_nav_trainer.export import export_models
    from uav_fusion_nav_trainer.learners import build_learner, replay_spec
    from uav_fusion_nav_trainer.td3 import TD3Config
    from uav_fusion_nav_trainer.train import TrainConfig

    with pytest.raises(ValueError, match="lidar_frames 3, state of 5 floats"):
        build_learner(
            "td3",
            TD3Config(),
            TrainConfig(),
            "lidar",
            replay_spec("lidar", False, False, 384),
            0,
            3,
        )
    # and by the exporter, with the same message, for a run whose sim.yaml has a memory
    run = tmp_path / "td3_run"
    run.mkdir()
    (run / "config.json").write_text(
        json.dumps({"algo": "td3", "sensors": "fusion", "agent": {"hidden": [8, 8]}})
    )
    (run / "sim.yaml").write_text("observation: {track_lags: [2]}\n")
    with pytest.raises(ValueError, match="lidar_frames 1, state of 7 floats: .* not td3"):
        export_models(run, tmp_path / "model")


def test_free_travel_is_the_direct_form_bit_for_bit():
    """free_travel's in-place, [ray, return] form gives the direct form's numbers exactly (the
    graph every exported actor runs; the direct form is the one its docstring defines)."""
    from uav_fusion_nav_trainer.networks import bin_offsets, free_travel

    def direct(lidar, c):
        i = torch.arange(128, dtype=torch.float32)
        delta = (2.0 * math.pi / 128) * (i[None, :] - i[:, None])  # [return, ray]
        r = lidar[:, :, None]
        along, across2 = r * torch.cos(delta), (r * torch.sin(delta)) ** 2
        half = torch.sqrt(torch.clamp(c * c - across2, min=0.0))
        hit = (across2 < c * c) & (along + half > 0.0) & (r < 0.999)
        travel = torch.where(hit, torch.clamp(along - half, min=0.0), torch.ones_like(along))
        return torch.clamp(travel.min(dim=1).values, max=1.0)

    g = torch.Generator().manual_seed(3)
    x = torch.cat(
        [
            torch.rand(300, 128, generator=g),
            0.15 * torch.rand(300, 128, generator=g),  # returns within the disc's reach
            (torch.rand(100, 128, generator=g) < 0.5).float(),  # at 0 or no return
            torch.full((2, 128), 0.999),
            torch.full((2, 128), 0.1),
        ]
    )
    for c in (0.1, 0.05):
        got, want = free_travel(x, c, *bin_offsets(128)), direct(x, c)
        assert torch.equal(got, want), (got - want).abs().max()
        assert bool((got < 1.0).any()) and bool((got == 1.0).any())


@pytest.mark.parametrize("sensors", ["fusion", "lidar", "depth"])
def test_exported_actor_splits_its_lidar_branch_bit_for_bit(tmp_path, sensors):
    """lidar_features + act_on_lidar_features (what the C++ decision runs as the scan and then
    the depth features come) are forward exactly: as saved, and as LibTorch optimises it."""
    from uav_fusion_nav_trainer.networks import EXPORTED_METHODS, ExportableActor, to_torchscript

    torch.manual_seed(4)
    actor = Actor(sensors, True, action_gain=1.2, lidar_proximity=0.1, lidar_clearance=0.1)
    path = tmp_path / "actor.pt"
    to_torchscript(ExportableActor(actor, "depth_features")).save(str(path))
    saved = torch.jit.load(str(path))
    assert all(hasattr(saved, m) for m in EXPORTED_METHODS)
    optimised = torch.jit.optimize_for_inference(
        torch.jit.load(str(path)), other_methods=list(EXPORTED_METHODS)
    )
    lidar, feats, state = torch.rand(6, 128), torch.randn(6, 128), torch.rand(6, 5)
    with torch.no_grad():
        want = actor.deterministic({"lidar": lidar, "depth_features": feats, "state": state})
        for m in (saved, optimised):
            for rows in (slice(None), slice(2, 3)):
                x = (lidar[rows], feats[rows], state[rows])
                lf = m.lidar_features(x[0])
                assert lf.shape == (x[0].shape[0], 0 if sensors == "depth" else 128)
                assert torch.equal(m.act_on_lidar_features(lf, x[1], x[2]), m(*x))
        torch.testing.assert_close(saved(lidar, feats, state), want, atol=1e-6, rtol=0)


def test_upgrade_resaves_an_old_export_with_the_split_and_the_same_actions(tmp_path):
    """uav-fusion-export --upgrade: an actor.pt saved as forward alone (exports from before the
    split) gets the split, with the weights of the file and actions equal bit for bit; a run
    config that is not the model's (another action gain) is refused and nothing is written."""
    from uav_fusion_nav_trainer.export import main, upgrade_actor
    from uav_fusion_nav_trainer.networks import ExportableActor

    torch.manual_seed(8)
    cfg = SACPConfig(hidden=(32, 32), action_gain=1.2, lidar_proximity=0.1, lidar_clearance=0.1)
    actor = Actor(
        "fusion", True, hidden=(32, 32), action_gain=1.2, lidar_proximity=0.1, lidar_clearance=0.1
    )
    run, model = tmp_path / "run", tmp_path / "model"
    run.mkdir()
    model.mkdir()
    config = {"algo": "sacp", "sensors": "fusion", "seed": 0, "agent": cfg.to_dict()}
    (run / "config.json").write_text(json.dumps(config))
    old = torch.jit.freeze(torch.jit.script(ExportableActor(actor, "depth_features").eval()))
    old.save(str(model / "actor.pt"))  # forward alone: the methods are not preserved
    assert not hasattr(torch.jit.load(str(model / "actor.pt")), "lidar_features")
    manifest = {
        "model_id": "m",
        "files": {"actor": "actor.pt"},
        "observation": {"lidar_frames": 1, "lidar": {"shape": [128]}, "state": {"shape": [5]}},
    }
    (model / "manifest.json").write_text(json.dumps(manifest))
    before = (model / "actor.pt").read_bytes()

    wrong = tmp_path / "wrong"
    wrong.mkdir()
    config["agent"]["action_gain"] = 1.0
    (wrong / "config.json").write_text(json.dumps(config))
    with pytest.raises(RuntimeError, match="differ"):
        upgrade_actor(model, wrong, checks=64)
    assert (model / "actor.pt").read_bytes() == before
    assert sorted(p.name for p in model.iterdir()) == ["actor.pt", "manifest.json"]

    assert main(["--run", str(run), "--out", str(model), "--upgrade"]) == 0
    new = torch.jit.load(str(model / "actor.pt"))
    lidar, feats, state = torch.rand(9, 128), torch.randn(9, 128), torch.rand(9, 5)
    with torch.no_grad():
        assert torch.equal(new(lidar, feats, state), old(lidar, feats, state))
        split = new.act_on_lidar_features(new.lidar_features(lidar), feats, state)
        assert torch.equal(split, old(lidar, feats, state))
    record = json.loads((model / "manifest.json").read_text())["actor_upgrade"]
    assert record["methods"] == ["lidar_features", "act_on_lidar_features"]
    assert record["from_sha256"] == __import__("hashlib").sha256(before).hexdigest()
    upgraded = (model / "actor.pt").read_bytes()
    upgrade_actor(model, run)  # already split: left as it is
    assert (model / "actor.pt").read_bytes() == upgraded


def test_shipped_models_split_their_lidar_branch():
    """The shipped fusion models have the split, so the decision nodelet runs their LiDAR branch
    ahead of the depth features (models/*/manifest.json's actor_upgrade says from which file)."""
    from uav_fusion_nav_trainer.networks import EXPORTED_METHODS
    from uav_fusion_nav_trainer.paths import repo_root

    dirs = sorted((repo_root() / "models").glob("*/manifest.json"))
    assert len(dirs) >= 2
    for manifest in dirs:
        actor = torch.jit.load(str(manifest.parent / "actor.pt"))
        assert all(hasattr(actor, m) for m in EXPORTED_METHODS), manifest.parent
