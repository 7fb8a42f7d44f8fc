"""Tests of the Gymnasium layer over the C++ simulator (uav_fusion_nav_trainer.envs, .paths).

Needs the catkin workspace sourced (``source .catkin_ws/devel/setup.bash``) so that
``uav_fusion_nav_sim`` imports.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium
import numpy as np
import pytest
import uav_fusion_nav_sim as sim
import yaml
from gymnasium.utils.env_checker import check_env

from uav_fusion_nav_trainer import paths
from uav_fusion_nav_trainer.envs import (
    ENV_ID,
    OUTCOMES,
    REWARD_TERMS,
    SENSOR_KEYS,
    UavFusionNavEnv,
    UavFusionNavVecEnv,
)
from uav_fusion_nav_trainer.registration import register_envs

TESTS_DIR = Path(__file__).resolve().parent
SHIPPED_SCENARIOS = [
    "broad/clutter",
    "broad/left_right",
    "broad/open",
    "broad/rows",
    "broad/walls",
    "dynamic/crossing",
    "dynamic/head_on",
    *(f"dynamic/levels/walkers_n{n}" for n in (0, 10, 2, 4, 6, 8)),
    *(f"dynamic/levels/walkers_v{v}" for v in ("0.2", "0.5", "1.0", "1.5")),
    "dynamic/overtaking",
    "dynamic/walkers",
    "generalization_1",
    "generalization_2",
    "mission_1",
    "mission_2",
    "mission_3",
    "training",
    "training_broad",
    "training_structured",
    "training_walls_clutter",
    "validation/baffles",
    "validation/forest",
    "validation/warehouse",
]
INFO_KEYS = {
    "outcome",
    "terms",
    "step",
    "seed",
    "episode_index",
    "episode_return",
    "distance_to_goal_m",
    "min_obstacle_range_m",
    "path_length_m",
    "uav_state",
}


def rollout_digest(seed: int, steps: int = 30, sensors: str = "fusion") -> str:
    """sha256 over every observation, reward and flag of a fixed rollout (resets on done).

    Imported by the subprocess in :func:`test_rollout_is_deterministic_across_processes`.
    """
    env = UavFusionNavEnv(sensors=sensors)
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, size=(steps, 2)).astype(np.float32)
    actions[:, 0] = np.abs(actions[:, 0])  # mostly forward, so the rollout meets obstacles
    digest = hashlib.sha256()

    def add(obs: dict[str, np.ndarray]) -> None:
        for key in sorted(obs):
            digest.update(key.encode())
            digest.update(np.ascontiguousarray(obs[key], dtype=np.float32).tobytes())

    obs, _ = env.reset(seed=seed)
    add(obs)
    for action in actions:
        obs, reward, terminated, truncated, _ = env.step(action)
        add(obs)
        digest.update(np.float64(reward).tobytes())
        digest.update(bytes([terminated, truncated]))
        if terminated or truncated:
            obs, _ = env.reset()
            add(obs)
    return digest.hexdigest()


@pytest.fixture(scope="module")
def custom_config(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A sim config with limits and sensor shapes that differ from the shipped ones."""
    data = yaml.safe_load(paths.default_sim_config().read_text())
    data["uav"]["v_max_mps"] = 0.5
    data["uav"]["w_max_radps"] = 0.8
    data["lidar_bins"]["num_bins"] = 64
    data["depth"]["frames"] = 2
    data["depth"]["out_height"] = 24
    data["depth"]["out_width"] = 32
    path = tmp_path_factory.mktemp("config") / "sim_custom.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


# -- (a) Gymnasium's checker ------------------------------------------------------------------
@pytest.mark.parametrize("sensors", ["fusion", "depth", "lidar"])
def test_check_env_passes(sensors: str) -> None:
    env = gymnasium.make(ENV_ID, sensors=sensors)
    assert env.unwrapped.spec is not None  # so check_env runs its determinism checks too
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any checker warning (dtype, bounds, seeding) fails
        check_env(env.unwrapped)
    env.close()


def test_registration_is_idempotent() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        register_envs()
        register_envs()
    spec = gymnasium.spec(ENV_ID)
    assert spec.entry_point == "uav_fusion_nav_trainer.envs:UavFusionNavEnv"
    env = gymnasium.make(ENV_ID, scenario="mission_1", sensors="lidar")
    assert isinstance(env.unwrapped, UavFusionNavEnv)
    assert set(env.observation_space.spaces) == {"lidar", "state"}


# -- (b) ablation flags -----------------------------------------------------------------------
@pytest.mark.parametrize(
    ("sensors", "keys"),
    [
        ("fusion", {"depth", "lidar", "state"}),
        ("depth", {"depth", "state"}),
        ("lidar", {"lidar", "state"}),
    ],
)
def test_sensor_flags_give_expected_keys_and_shapes(sensors: str, keys: set[str]) -> None:
    expected = {"depth": (4, 64, 64), "lidar": (128,), "state": (5,)}
    env = UavFusionNavEnv(sensors=sensors)
    assert set(env.observation_space.spaces) == keys
    obs, _ = env.reset(seed=1)
    assert set(obs) == keys
    for key in keys:
        space = env.observation_space[key]
        assert space.shape == expected[key] and space.dtype == np.float32
        assert np.all(space.low == 0.0) and np.all(space.high == 1.0)
        assert obs[key].shape == expected[key] and obs[key].dtype == np.float32
    obs, *_ = env.step(np.array([0.5, 0.0], dtype=np.float32))
    assert set(obs) == keys

    vec = UavFusionNavVecEnv(3, sensors=sensors)
    assert set(vec.single_observation_space.spaces) == keys
    obs, _ = vec.reset(seed=1)
    assert set(obs) == keys
    assert {k: v.shape for k, v in obs.items()} == {k: (3, *expected[k]) for k in keys}
    assert vec.observation_space.contains(obs)
    obs, _, _, _, info = vec.step(np.zeros((3, 2), np.float32))
    assert set(obs) == keys and set(info["final_obs"]) == keys


def test_observation_shapes_follow_the_config(custom_config: Path) -> None:
    env = UavFusionNavEnv(config=custom_config)
    assert env.observation_space["depth"].shape == (2, 24, 32)
    assert env.observation_space["lidar"].shape == (64,)
    obs, _ = env.reset(seed=2)
    assert env.observation_space.contains(obs)
    vec = UavFusionNavVecEnv(2, config=custom_config, sensors="depth")
    obs, _ = vec.reset(seed=2)
    assert obs["depth"].shape == (2, 2, 24, 32)


@pytest.fixture(scope="module")
def history_config(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The shipped sim config with a LiDAR history of three scans."""
    data = yaml.safe_load(paths.default_sim_config().read_text())
    data["observation"]["lidar_frames"] = 3
    path = tmp_path_factory.mktemp("config") / "sim_history.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_lidar_history_widens_the_lidar_observation_oldest_scan_first(
    history_config: Path,
) -> None:
    cfg = sim.load_sim_config(str(history_config))
    assert (cfg.lidar_frames, cfg.lidar_bins, cfg.lidar_size) == (3, 128, 384)
    env3, env1 = UavFusionNavEnv(config=history_config), UavFusionNavEnv()
    assert env3.observation_space["lidar"].shape == (384,)
    assert env1.observation_space["lidar"].shape == (128,)  # the default: one scan
    o3, _ = env3.reset(seed=5)
    o1, _ = env1.reset(seed=5)
    assert env3.observation_space.contains(o3)
    scans = [o1["lidar"]]  # the one-scan env's observations are the history's frames
    for t in range(5):
        want = np.concatenate([scans[max(0, len(scans) - 3 + k)] for k in range(3)])
        assert np.array_equal(o3["lidar"], want), f"decision {t}"
        assert np.array_equal(o3["depth"], o1["depth"]) and np.array_equal(o3["state"], o1["state"])
        a = np.array([0.8, 0.3 * (-1) ** t], np.float32)
        o3, *_ = env3.step(a)
        o1, *_ = env1.step(a)
        scans.append(o1["lidar"])
    assert not np.array_equal(o3["lidar"][:128], o3["lidar"][256:])  # the UAV moved
    vec = UavFusionNavVecEnv(2, config=history_config, sensors="lidar")
    obs, _ = vec.reset(seed=5)
    assert obs["lidar"].shape == (2, 384) and vec.batch.final_lidar.shape == (2, 384)
    assert vec.observation_space.contains(obs)


def test_planners_plan_on_the_newest_scan_of_a_lidar_history(history_config: Path) -> None:
    planners = str(paths.repo_root() / "config/planners.yaml")
    one = sim.load_sim_config(str(paths.default_sim_config()))
    three = sim.load_sim_config(str(history_config))
    rng = np.random.default_rng(0)
    scans = rng.uniform(0.05, 1.0, (4, 3, 128)).astype(np.float32)
    state = rng.uniform(0, 1, (4, 5)).astype(np.float32)
    for kind in ("apf", "dwa"):
        want = sim.Decider(kind, one, planners=planners).act(scans[:, 2], state)
        got = sim.Decider(kind, three, planners=planners).act(scans.reshape(4, 384), state)
        np.testing.assert_array_equal(got, want, err_msg=kind)
        with pytest.raises(ValueError, match="384"):
            sim.Decider(kind, three, planners=planners).act(scans[:, 2], state)


@pytest.mark.parametrize("bad", ["camera", "FUSION", "", None])
def test_invalid_sensors_raise(bad: object) -> None:
    for make in (lambda: UavFusionNavEnv(sensors=bad), lambda: UavFusionNavVecEnv(2, sensors=bad)):
        with pytest.raises(ValueError, match="sensors") as err:
            make()
        for allowed in SENSOR_KEYS:
            assert repr(allowed) in str(err.value)


# -- (c), (d) determinism ---------------------------------------------------------------------
def test_rollout_is_deterministic_across_processes() -> None:
    code = (
        "import sys\n"
        f"sys.path.insert(0, {str(TESTS_DIR)!r})\n"
        "from test_envs import rollout_digest\n"
        "print(rollout_digest(1234))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code],
        env=dict(os.environ),
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    child = proc.stdout.strip().splitlines()[-1]
    assert len(child) == 64
    assert child == rollout_digest(1234)


def test_different_seed_gives_different_rollout() -> None:
    assert rollout_digest(1234) != rollout_digest(1235)


def test_reset_seed_and_episode_index() -> None:
    scenario = sim.load_scenario(str(paths.resolve_scenario("training")))
    env = UavFusionNavEnv(seed=77)

    def start(info: dict) -> tuple[float, float, float]:
        u = info["uav_state"]
        return (u["x_m"], u["y_m"], u["yaw_rad"])

    def expected_start(seed: int, index: int) -> tuple[float, float, float]:
        return tuple(sim.generate_episode(scenario, seed, index)["start"])

    _, info = env.reset()  # constructor seed, index 0
    assert (info["seed"], info["episode_index"]) == (77, 0)
    assert start(info) == pytest.approx(expected_start(77, 0))
    _, info = env.reset()
    assert (info["seed"], info["episode_index"]) == (77, 1)
    assert start(info) == pytest.approx(expected_start(77, 1))
    obs_a, info = env.reset(seed=5)
    assert (info["seed"], info["episode_index"]) == (5, 0)
    _, info = env.reset(options={"episode_index": 40})
    assert (info["seed"], info["episode_index"]) == (5, 40)
    assert start(info) == pytest.approx(expected_start(5, 40))
    _, info = env.reset()
    assert info["episode_index"] == 41
    obs_b, info = env.reset(seed=5)
    assert info["episode_index"] == 0
    for key in obs_a:
        assert np.array_equal(obs_a[key], obs_b[key])
    assert set(info) == INFO_KEYS and info["outcome"] == "running" and info["step"] == 0
    assert list(info["terms"]) == list(REWARD_TERMS)
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"index": 3})
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=-1)


def test_step_info_and_episode_end() -> None:
    env = UavFusionNavEnv(scenario="training")
    with pytest.raises(RuntimeError, match="reset"):
        env.step([0.0, 0.0])
    env.reset(seed=3)
    total = 0.0
    for _ in range(env.sim_config.max_decisions + 1):
        _, reward, terminated, truncated, info = env.step([1.0, 0.0])
        total += reward
        assert set(info) == INFO_KEYS
        assert reward == pytest.approx(sum(info["terms"].values()), abs=1e-9)
        if terminated or truncated:
            break
    assert terminated or truncated
    assert info["outcome"] in OUTCOMES[1:]
    assert truncated == (info["outcome"] == "timeout")
    assert info["episode_return"] == pytest.approx(total)
    with pytest.raises(RuntimeError, match="reset"):
        env.step([0.0, 0.0])


# -- (e) the vector env equals N single envs --------------------------------------------------
def test_vector_env_matches_single_envs() -> None:
    n, seed = 3, 11
    vec = UavFusionNavVecEnv(n, seed=seed, num_threads=1)
    singles = [UavFusionNavEnv() for _ in range(n)]
    obs, info = vec.reset()
    assert info["seed"] == seed and info["episode_index"].tolist() == [0, 1, 2]
    single_obs = [
        e.reset(seed=seed, options={"episode_index": i})[0] for i, e in enumerate(singles)
    ]
    for i in range(n):
        for key in obs:
            assert np.array_equal(obs[key][i], single_obs[i][key])

    rng = np.random.default_rng(0)
    finished = np.zeros(n, dtype=int)
    kept: dict[str, np.ndarray] = {}
    kept_view: dict[str, np.ndarray] = {}
    for t in range(60):
        actions = np.column_stack([rng.uniform(0.3, 1.5, n), rng.uniform(-1.5, 1.5, n)])
        obs, reward, terminated, truncated, info = vec.step(actions)
        assert vec.observation_space.contains(obs)
        assert reward.dtype == np.float32 and terminated.dtype == np.bool_
        assert np.array_equal(info["done"], terminated | truncated)
        assert not np.shares_memory(obs["depth"], vec.batch.depth)
        if t == 0:
            kept = {k: v.copy() for k, v in obs.items()}
            kept_view = obs
        for i, env in enumerate(singles):
            o, r, te, tr, inf = env.step(actions[i])
            assert np.float32(r) == reward[i]
            assert (te, tr) == (terminated[i], truncated[i])
            assert np.array_equal(np.float32(list(inf["terms"].values())), info["terms"][i])
            assert inf["step"] == info["episode_steps"][i]
            assert np.float32(inf["episode_return"]) == info["episode_return"][i]
            assert inf["episode_index"] == info["episode_index"][i]
            assert OUTCOMES[info["outcome"][i]] == inf["outcome"]
            for key in o:  # the transition's next observation, done or not
                assert np.array_equal(info["final_obs"][key][i], o[key])
            if te or tr:
                finished[i] += 1
                next_index = inf["episode_index"] + n
                assert info["next_episode_index"][i] == next_index
                o, _ = env.reset(options={"episode_index": next_index})
            else:
                assert info["next_episode_index"][i] == inf["episode_index"]
            for key in o:
                assert np.array_equal(obs[key][i], o[key]), (t, i, key)
    assert finished.min() >= 1 and finished.sum() >= n + 2  # autoreset really happened
    for key in kept:  # arrays returned at t = 0 were not overwritten by later steps
        assert np.array_equal(kept[key], kept_view[key])


THREADED_ROLLOUT = """
import hashlib
import numpy as np
from uav_fusion_nav_trainer.envs import UavFusionNavVecEnv

def run(num_threads):
    vec = UavFusionNavVecEnv(4, seed=5, num_threads=num_threads)
    vec.reset()
    rng = np.random.default_rng(0)
    digest = hashlib.sha256()
    for _ in range(200):
        actions = np.column_stack([rng.uniform(0.3, 1.0, 4), rng.uniform(-1.0, 1.0, 4)])
        obs, reward, terminated, truncated, info = vec.step(actions)
        for key in sorted(obs):
            digest.update(obs[key].tobytes())
        digest.update(reward.tobytes() + terminated.tobytes() + truncated.tobytes())
    return digest.hexdigest()

print("same" if run(1) == run(2) else "different")
"""


def test_threaded_batch_matches_single_thread() -> None:
    # In a subprocess: a thread-safety bug in the simulator (ODE) crashes the process, and must
    # fail this test rather than take pytest down.
    proc = subprocess.run(
        [sys.executable, "-c", THREADED_ROLLOUT],
        env=dict(os.environ),
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.strip() == "same"


def test_vector_env_unseeded_resets_are_fresh_and_reproducible() -> None:
    a = UavFusionNavVecEnv(2, seed=9)
    b = UavFusionNavVecEnv(2, seed=9)
    obs_a1, info_a1 = a.reset()
    obs_a2, info_a2 = a.reset()
    _, info_b1 = b.reset()
    _, info_b2 = b.reset()
    assert info_a1["seed"] == 9 and info_a2["seed"] != 9
    assert info_a2["seed"] == info_b2["seed"]
    assert not np.array_equal(obs_a1["state"], obs_a2["state"])
    with pytest.raises(RuntimeError, match="reset"):
        UavFusionNavVecEnv(2).step(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="options"):
        a.reset(options={"episode_index": 1})


# -- (f) action clipping and validation -------------------------------------------------------
def test_actions_are_scaled_by_the_config_and_clipped(custom_config: Path) -> None:
    env = UavFusionNavEnv(config=custom_config)
    np.testing.assert_array_equal(env.action_scale, np.float32([0.5, 0.8]))
    np.testing.assert_array_equal(env.action_to_command([3.0, -7.0]), np.float32([0.5, -0.8]))
    np.testing.assert_array_equal(env.action_to_command([-2.0, 1.5]), np.float32([-0.5, 0.8]))
    np.testing.assert_array_equal(env.action_to_command([0.5, -0.25]), np.float32([0.25, -0.2]))
    env.reset(seed=4)
    for _ in range(3):
        _, _, _, _, info = env.step([1.0, 0.0])
    assert info["uav_state"]["v_mps"] == pytest.approx(0.5, abs=1e-6)  # v_max of this config

    vec = UavFusionNavVecEnv(2, config=custom_config)
    np.testing.assert_array_equal(
        vec.actions_to_commands([[9.0, -9.0], [0.5, 0.5]]), np.float32([[0.5, -0.8], [0.25, 0.4]])
    )


def test_out_of_range_actions_step_like_clipped_ones() -> None:
    big, clipped = UavFusionNavEnv(), UavFusionNavEnv()
    big.reset(seed=8)
    clipped.reset(seed=8)
    for action in ([4.0, -3.0], [2.0, 2.5], [-5.0, 0.5]):
        ob, rb, *_ = big.step(action)
        oc, rc, *_ = clipped.step(np.clip(action, -1, 1))
        assert rb == rc
        for key in ob:
            assert np.array_equal(ob[key], oc[key])

    vec_big, vec_clipped = UavFusionNavVecEnv(2, seed=8), UavFusionNavVecEnv(2, seed=8)
    vec_big.reset()
    vec_clipped.reset()
    actions = np.array([[3.0, -2.0], [-1.5, 9.0]])
    ob, rb, *_ = vec_big.step(actions)
    oc, rc, *_ = vec_clipped.step(np.clip(actions, -1, 1))
    assert np.array_equal(rb, rc) and np.array_equal(ob["depth"], oc["depth"])


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_actions_raise(bad: float) -> None:
    env = UavFusionNavEnv()
    env.reset(seed=1)
    with pytest.raises(ValueError, match=r"^action contains NaN or inf"):
        env.step([0.5, bad])
    assert env.simulator.step_count == 0
    env.step([0.5, 0.0])  # the env still works

    vec = UavFusionNavVecEnv(3)
    vec.reset(seed=1)
    actions = np.zeros((3, 2), np.float32)
    actions[2, 0] = bad
    with pytest.raises(ValueError, match=r"^action contains NaN or inf"):
        vec.step(actions)
    assert vec.batch.steps.tolist() == [0, 0, 0]  # nothing was stepped


def test_bad_action_shapes_raise() -> None:
    env = UavFusionNavEnv()
    env.reset(seed=1)
    with pytest.raises(ValueError, match="shape"):
        env.step([1.0, 0.0, 0.0])
    vec = UavFusionNavVecEnv(2)
    vec.reset(seed=1)
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros((3, 2)))


# -- (g) files --------------------------------------------------------------------------------
def test_scenario_lookup_by_name_and_path() -> None:
    root = paths.repo_root()
    assert (root / "package.xml").is_file()
    assert paths.available_scenarios() == SHIPPED_SCENARIOS
    for name in SHIPPED_SCENARIOS:
        path = paths.resolve_scenario(name)
        assert path == root / "scenarios" / f"{name}.yaml"
        assert paths.resolve_scenario(f"{name}.yaml") == path
        assert paths.resolve_scenario(path) == path
        assert paths.resolve_scenario(str(path)) == path
    assert paths.resolve_config(None) == root / "config" / "sim.yaml"
    env = UavFusionNavEnv(scenario="mission_2")
    assert env.scenario_path == root / "scenarios" / "mission_2.yaml"
    assert env.sim_scenario.name == "mission_2"


def test_unknown_scenario_lists_the_available_ones() -> None:
    with pytest.raises(FileNotFoundError, match="mission_9") as err:
        paths.resolve_scenario("mission_9")
    for name in SHIPPED_SCENARIOS:
        assert name in str(err.value)
    with pytest.raises(FileNotFoundError, match="available scenarios"):
        UavFusionNavEnv(scenario="no_such_scenario")
    with pytest.raises(FileNotFoundError, match="available scenarios"):
        UavFusionNavVecEnv(2, scenario="/tmp/definitely/not/here.yaml")
    with pytest.raises(FileNotFoundError, match="config"):
        UavFusionNavEnv(config="/tmp/definitely/not/sim.yaml")


def test_repo_root_honours_ufn_root(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    fake = tmp_path / "repo"
    (fake / "scenarios").mkdir(parents=True)
    (fake / "package.xml").write_text("<package><name>uav_fusion_nav</name></package>")
    (fake / "scenarios" / "only_one.yaml").write_text("description: x\n")
    monkeypatch.setenv(paths.ROOT_ENV_VAR, str(fake))
    assert paths.repo_root() == fake.resolve()
    assert paths.available_scenarios() == ["only_one"]
    assert paths.resolve_scenario("only_one") == (fake / "scenarios" / "only_one.yaml").resolve()
    monkeypatch.setenv(paths.ROOT_ENV_VAR, str(tmp_path / "nowhere"))
    with pytest.raises(FileNotFoundError, match=paths.ROOT_ENV_VAR):
        paths.repo_root()
