"""TD3, DDPG and PPO: their updates, and a short training run of each through the CLI."""

import json
import subprocess
import sys

import numpy as np
import pytest
import torch

from uav_fusion_nav_trainer.ppo import PPO, PPOConfig, RolloutBuffer, gae
from uav_fusion_nav_trainer.td3 import TD3, TD3Config
from uav_fusion_nav_trainer.train import (
    FeatureObs,
    check_sensors,
    default_config,
    evaluate,
    load_config,
    merged_sim_config,
)

torch.set_num_threads(1)


def _obs(n, g):
    return {
        "lidar": torch.rand(n, 128, generator=g),
        "depth_features": torch.rand(n, 128, generator=g),
        "state": torch.rand(n, 5, generator=g),
    }


def _batch(n=64, seed=0):
    g = torch.Generator().manual_seed(seed)
    return {
        "obs": _obs(n, g),
        "next_obs": _obs(n, g),
        "action": torch.rand(n, 2, generator=g) * 2 - 1,
        "reward": torch.rand(n, generator=g) * 10,
        "done": (torch.rand(n, generator=g) < 0.1).float(),
    }


def _params(m):
    return [p.detach().clone() for p in m.parameters()]


def _changed(before, module):
    return any(not torch.equal(b, p) for b, p in zip(before, module.parameters(), strict=True))


def test_evaluation_counts_the_decisions_a_saturated_actor_makes_at_its_bounds():
    """TD3's collapse (docs/results.md): an actor whose tanh is saturated answers every state with
    the same bounds; the periodic evaluation reports it as ``at_bounds`` (and the log warns)."""
    torch.manual_seed(0)
    agent = TD3(TD3Config(hidden=(32, 32)), sensors="lidar", depth_features=False)
    features = FeatureObs(None, "lidar")

    def run():
        return evaluate(agent, features, "training_broad", "lidar", 0, 4, num_envs=4)

    with torch.no_grad():
        agent.actor.out.weight.zero_()
        agent.actor.out.bias.fill_(0.3)  # inside the bounds whatever the state
    assert run()["at_bounds"] == 0.0
    with torch.no_grad():
        agent.actor.out.bias.copy_(torch.tensor([20.0, -20.0]))  # tanh = (+1, -1)
    assert run()["at_bounds"] == 1.0
    with torch.no_grad():
        agent.actor.out.bias.copy_(torch.tensor([20.0, 0.0]))  # one component only
    assert run()["at_bounds"] == 0.0


def test_preactivation_penalty_pulls_a_saturated_actor_back_where_tanh_gives_no_gradient():
    """An actor stuck at a corner (pre-tanh bias 20: tanh's gradient about 1e-17): the critic's
    gradient cannot move it, the opt-in penalty on the squared pre-tanh action does; 0, the
    default (SB3's TD3), leaves the loss as it was."""
    biases = {}
    for penalty in (0.0, 0.05):
        torch.manual_seed(0)
        agent = TD3(TD3Config(hidden=(32, 32), policy_delay=1, preactivation_penalty=penalty))
        with torch.no_grad():
            agent.actor.out.bias.fill_(20.0)
        for _ in range(5):
            agent.update(_batch(), torch.ones(64))
        biases[penalty] = agent.actor.out.bias.detach().clone()
    assert torch.allclose(biases[0.0], torch.full((2,), 20.0), atol=1e-6)  # stuck
    assert (biases[0.05] < 20.0 - 1e-3).all()  # Adam steps it back, 3e-4 per update
    with pytest.raises(ValueError, match="preactivation_penalty"):
        TD3(TD3Config(preactivation_penalty=-1.0))


def test_td3_delays_actor_and_target_updates():
    torch.manual_seed(0)
    agent = TD3(TD3Config(hidden=(32, 32), policy_delay=2))
    batch, w = _batch(), torch.ones(64)
    actor0, target0 = _params(agent.actor), _params(agent.critic_target)
    agent.update(batch, w)  # update 1: critic only
    assert not _changed(actor0, agent.actor) and not _changed(target0, agent.critic_target)
    agent.update(batch, w)  # update 2: actor and targets too
    assert _changed(actor0, agent.actor) and _changed(target0, agent.critic_target)


def test_td3_target_is_the_clipped_double_q_and_the_critic_fits_it():
    torch.manual_seed(1)
    cfg = TD3Config(hidden=(64, 64), critic_lr=1e-3, target_noise=0.0, policy_delay=10**9)
    agent = TD3(cfg)
    batch, w = _batch(seed=2), torch.ones(64)
    with torch.no_grad():
        q1, q2 = agent.critic_target(batch["next_obs"], agent.actor_target(batch["next_obs"]))
        y = batch["reward"] * cfg.reward_scale + cfg.gamma * (1 - batch["done"]) * torch.min(q1, q2)
        qa, qb = agent.critic(batch["obs"], batch["action"])
    td, m0 = agent.update(batch, w)
    np.testing.assert_allclose(td, (0.5 * ((y - qa).abs() + (y - qb).abs())).numpy(), rtol=1e-5)
    for _ in range(150):
        _, m = agent.update(batch, w)
    assert m["loss/critic"] < 0.5 * m0["loss/critic"]


def test_ddpg_config_is_single_critic_without_smoothing_or_delay(tmp_path):
    algo, cfg, _, _ = load_config(default_config("ddpg"))
    assert algo == "ddpg" and not cfg.twin and cfg.policy_delay == 1 and cfg.target_noise == 0
    # --algo ddpg on TD3's file enforces DDPG's definition
    algo, cfg, _, _ = load_config(default_config("td3"), "ddpg")
    assert not cfg.twin and cfg.policy_delay == 1 and cfg.target_noise == 0
    agent = TD3(cfg)
    actor0 = _params(agent.actor)
    td, _ = agent.update(_batch(), torch.ones(64))
    assert td.shape == (64,) and _changed(actor0, agent.actor)  # actor moves every update


def test_load_config_rejects_a_foreign_section():
    with pytest.raises(ValueError, match="without a 'ppo' section"):
        load_config(default_config("sacp"), "ppo")


@pytest.mark.parametrize(
    "config", sorted(default_config("sacp").parent.glob("*.yaml")), ids=lambda p: p.name
)
def test_every_shipped_config_loads_and_its_sim_overrides_parse_in_the_simulator(config):
    import uav_fusion_nav_sim as sim
    import yaml

    _, _, _, tcfg = load_config(config)
    merged = merged_sim_config(tcfg)
    parsed = sim.parse_sim_config(yaml.safe_dump(merged))  # the C++ parser refuses unknown keys
    assert parsed.max_decisions == merged["episode"]["max_decisions"]
    assert parsed.lidar_frames == merged["observation"].get("lidar_frames", 1)


@pytest.mark.parametrize("algo", ["sac", "td3", "ddpg", "ppo"])
def test_the_baselines_train_on_sacp_guides_task_with_its_lidar_inputs(algo):
    # the comparison is fair only if each baseline sees SAC-P's task: the same train section
    # (distribution, validation, budget, warm-up, reward and guide overrides), encoder and LiDAR
    # channels; a drift in either file fails here
    configs = default_config("sacp").parent
    _, sacp_cfg, sacp_enc, sacp_train = load_config(configs / "sacp_guide.yaml")
    got, cfg, enc, tcfg = load_config(configs / "baselines_guide.yaml", algo)
    assert got == algo and tcfg == sacp_train and enc == sacp_enc
    assert (cfg.lidar_proximity, cfg.lidar_clearance) == (
        sacp_cfg.lidar_proximity,
        sacp_cfg.lidar_clearance,
    )
    if algo == "sac":  # SAC-P's hyper-parameters but uniform replay
        assert cfg.prioritized is False and {**cfg.to_dict(), "prioritized": True} == (
            sacp_cfg.to_dict()
        )


def test_the_depth_only_ablation_is_sacp_guides_task_without_the_lidar_guide():
    # Table 9's depth row differs from the fusion row in its sensors only, and the guide (which
    # plans on LiDAR returns) is the one part of the observation a depth-only agent cannot have
    configs = default_config("sacp").parent
    _, fusion_cfg, fusion_enc, fusion_train = load_config(configs / "sacp_guide.yaml")
    algo, cfg, enc, tcfg = load_config(configs / "sacp_depth.yaml")
    assert algo == "sacp" and cfg == fusion_cfg and enc == fusion_enc
    guide = tcfg.sim_overrides["observation"]["guide"]
    assert guide["enabled"] is False
    fusion_train.sim_overrides["observation"]["guide"]["enabled"] = False
    assert tcfg == fusion_train
    check_sensors("depth", merged_sim_config(tcfg))
    with pytest.raises(ValueError, match="observation.guide.enabled"):
        check_sensors("depth", merged_sim_config(load_config(configs / "sacp_guide.yaml")[3]))
    for sensors in ("fusion", "lidar"):  # the guide reads what these agents read
        check_sensors(sensors, merged_sim_config(fusion_train))


def test_merged_sim_config_refuses_a_misspelt_override():
    import uav_fusion_nav_sim as sim
    import yaml

    _, _, _, tcfg = load_config(default_config("sacp"))
    tcfg.sim_overrides = {"reward": {"progres": "geodesic"}}
    with pytest.raises(Exception, match="reward.progres"):
        sim.parse_sim_config(yaml.safe_dump(merged_sim_config(tcfg)))


def test_exploration_noise_only_when_not_deterministic():
    torch.manual_seed(3)
    agent = TD3(TD3Config(hidden=(32, 32), explore_noise=0.3))
    obs = _obs(16, torch.Generator().manual_seed(4))
    det = agent.act(obs, deterministic=True)
    np.testing.assert_array_equal(det, agent.act(obs, deterministic=True))
    noisy = agent.act(obs)
    assert np.abs(noisy - det).max() > 0.05 and np.abs(noisy).max() <= 1.0


def test_gae_matches_a_hand_computed_rollout():
    gamma, lam = 0.9, 0.8
    r = np.array([[1.0], [2.0], [3.0]], np.float32)
    v = np.array([[0.5], [0.4], [0.3]], np.float32)
    nv = np.array([[0.4], [0.3], [9.0]], np.float32)
    done = np.array([[False], [True], [False]])  # the episode ends after step 1
    adv, ret = gae(r, v, nv, done, gamma, lam)
    d2 = 3 + gamma * 9.0 - 0.3
    d1 = 2 - 0.4  # terminal: no bootstrap, and the trace is cut
    d0 = 1 + gamma * 0.4 - 0.5
    np.testing.assert_allclose(adv[:, 0], [d0 + gamma * lam * d1, d1, d2], rtol=1e-6)
    np.testing.assert_allclose(ret, adv + v, rtol=1e-6)


def test_ppo_update_raises_the_likelihood_of_advantaged_actions():
    torch.manual_seed(5)
    agent = PPO(PPOConfig(hidden=(32, 32), n_steps=32, minibatch_size=64, epochs=4))
    g = torch.Generator().manual_seed(6)
    ro = RolloutBuffer(32, 4, {"lidar": (128,), "depth_features": (128,), "state": (5,)})
    for _ in range(32):
        obs = _obs(4, g)
        _, u, logp, value = agent.explore(obs)
        # reward: +1 when the first action component is positive, -1 otherwise
        reward = np.where(np.tanh(u[:, 0]) > 0, 1.0, -1.0).astype(np.float32)
        ro.add(
            {k: v.numpy() for k, v in obs.items()}, u, logp, value, reward, value, np.ones(4, bool)
        )
    u_all = torch.from_numpy(ro.u.reshape(-1, 2))
    flat = {k: torch.from_numpy(v.reshape(128, -1)) for k, v in ro.obs.items()}
    good = torch.from_numpy((np.tanh(ro.u[..., 0]) > 0).reshape(-1))
    from uav_fusion_nav_trainer.networks import tanh_gaussian_log_prob

    def mean_logp_good():
        with torch.no_grad():
            mean, log_std = agent.actor.dist_params(flat)
            return float(tanh_gaussian_log_prob(u_all, mean, log_std)[good].mean())

    before = mean_logp_good()
    m = agent.update(ro, np.random.default_rng(0))
    assert mean_logp_good() > before and np.isfinite(m["approx_kl"]) and ro.t == 0


def _full_rollout(agent, n_steps=32, envs=4, seed=6):
    g = torch.Generator().manual_seed(seed)
    ro = RolloutBuffer(n_steps, envs, {"lidar": (128,), "depth_features": (128,), "state": (5,)})
    for _ in range(n_steps):
        obs = _obs(envs, g)
        _, u, logp, value = agent.explore(obs)
        reward = np.where(np.tanh(u[:, 0]) > 0, 1.0, -1.0).astype(np.float32)
        done = np.ones(envs, bool)
        ro.add({k: v.numpy() for k, v in obs.items()}, u, logp, value, reward, value, done)
    return ro


def test_ppo_policy_has_one_log_std_for_every_state_and_starts_near_zero_mean():
    torch.manual_seed(1)
    agent = PPO(PPOConfig(hidden=(32, 32)))
    g = torch.Generator().manual_seed(2)
    mean, log_std = agent.actor.dist_params(_obs(16, g))
    # SB3's on-policy choices: a state-independent log-std (0 at the start: SD 1) and the mean
    # head's orthogonal init of gain 0.01 (means near 0, where SAC's default init gives ~0.1-1)
    assert torch.equal(log_std, torch.zeros_like(log_std))
    assert set(dict(agent.actor.named_parameters())) >= {"log_std"}
    assert "log_std_head.weight" not in dict(agent.actor.named_parameters())
    assert float(mean.abs().max()) < 0.05
    agent.update(_full_rollout(agent), np.random.default_rng(0))
    _, log_std = agent.actor.dist_params(_obs(16, g))
    assert (
        torch.allclose(log_std, log_std[:1].expand_as(log_std)) and float(log_std.abs().max()) > 0
    )
    # still the deterministic tanh(mean) every method exports
    scripted = torch.jit.script(agent.actor)
    obs = _obs(3, g)
    assert torch.allclose(scripted.deterministic(obs), torch.tanh(agent.actor.dist_params(obs)[0]))


def test_ppo_stops_at_the_first_minibatch_over_the_kl_limit():
    # 32 x 4 = 128 transitions, minibatch 32: 4 per epoch, 2 epochs = 8 steps without a limit;
    # with a tiny limit the first minibatch steps (its KL is 0: the rollout's own policy) and the
    # second is over it: 1 step (a per-epoch check would have finished the epoch: 4)
    for target_kl, steps in ((None, 8), (1e-12, 1)):
        torch.manual_seed(3)
        agent = PPO(PPOConfig(hidden=(32, 32), minibatch_size=32, epochs=2, target_kl=target_kl))
        ro = _full_rollout(agent)
        agent.update(ro, np.random.default_rng(0))
        assert agent.updates == steps and ro.t == 0


TINY = {
    "td3": "td3: {batch_size: 16, buffer_size: 2000, hidden: [32, 32]}",
    "ddpg": "td3: {batch_size: 16, buffer_size: 2000, hidden: [32, 32]}",
    "ppo": "ppo: {n_steps: 16, minibatch_size: 32, epochs: 2, hidden: [32, 32]}",
}


@pytest.mark.parametrize("algo", ["td3", "ddpg", "ppo"])
def test_short_training_run_resume_and_export(algo, tmp_path):
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(
        f"algo: {algo}\n{TINY[algo]}\n"
        "train: {num_envs: 4, total_steps: 128, learning_starts: 32, updates_per_step: 0.25,\n"
        "        eval_every: 64, eval_episodes: 4, checkpoint_every: 64, log_every: 32}\n"
    )
    cmd = [sys.executable, "-m", "uav_fusion_nav_trainer.train", "--config", str(cfg)]
    cmd += ["--out", str(tmp_path / "run"), "--sensors", "lidar", "--quiet"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert f"[train] done: {algo} lidar seed 0" in proc.stdout
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["steps"] == 128 and summary["updates"] > 0
    proc = subprocess.run(cmd + ["--resume", "--steps", "192"], capture_output=True, text=True)
    assert proc.returncode == 0 and "at step 128" in proc.stdout, proc.stdout + proc.stderr
    from uav_fusion_nav_trainer.export import export_models

    m = export_models(tmp_path / "run", tmp_path / "model")
    assert m["algo"] == algo and set(m["files"]) == {"actor"}
    actor = torch.jit.load(str(tmp_path / "model" / "actor.pt"))
    a = actor(torch.rand(3, 128), torch.zeros(3, 128), torch.rand(3, 5))
    assert a.shape == (3, 2) and bool((a.abs() <= 1).all())
