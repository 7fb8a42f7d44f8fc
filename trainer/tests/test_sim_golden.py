"""Episodes with every disturbance off and nothing moving are the simulator's of before the
disturbances, to the last bit (test/data/golden_episodes.json, written by
test/data/make_golden_episodes.py on the simulator of 7cafdac, under the paper's LiDAR-minimum
collision rule, then the only rule)."""

import importlib.util
import json

import pytest
import uav_fusion_nav_sim as sim
import yaml

from uav_fusion_nav_trainer.paths import repo_root

DATA = repo_root() / "test/data"
_spec = importlib.util.spec_from_file_location("golden", DATA / "make_golden_episodes.py")
golden = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(golden)
RECORDS = json.loads((DATA / "golden_episodes.json").read_text())


def _simulator(config: str, scenario: str, **episode) -> sim.Simulator:
    base = yaml.safe_load((repo_root() / "config/sim.yaml").read_text())
    overlay = golden.merged(
        RECORDS["configs"][config], {"episode": {"collision_rule": "lidar_min", **episode}}
    )
    cfg = sim.parse_sim_config(yaml.safe_dump(golden.merged(base, overlay)))
    path = repo_root() / "scenarios" / f"{scenario}.yaml"
    return sim.Simulator(cfg, sim.load_scenario(str(path))), cfg


@pytest.mark.parametrize("config", sorted(RECORDS["configs"]))
def test_default_off_episodes_are_bit_identical(config):
    recs = [r for r in RECORDS["episodes"] if r["config"] == config]
    assert len(recs) == 48
    for scenario in sorted({r["scenario"] for r in recs}):
        s, cfg = _simulator(config, scenario)
        oracle = sim.Oracle(cfg)
        for r in (r for r in recs if r["scenario"] == scenario):
            got = golden.episode_digest(
                s, r["seed"], r["index"], oracle if r["driver"] == "oracle" else None
            )
            assert (got["steps"], got["outcome"]) == (r["steps"], r["outcome"]), r
            assert got["sha256"] == r["sha256"], r


@pytest.mark.parametrize("scenario", ["generalization_2", "validation/forest"])
def test_truth_rule_judges_the_true_clearance(scenario):
    """Under collision_rule truth an episode is a collision exactly when the true clearance came
    below d_coll (1 m), whatever the noisy LiDAR said; the LiDAR rule calls collisions the
    truth does not (noise 0.10 m: the oracle, flying the true layout with 1.15 m clearance,
    never collides under the truth)."""
    truth, cfg = _simulator("default", scenario, collision_rule="truth")
    noisy = {"lidar": {"noise_std_m": 0.10}}
    base = yaml.safe_load((repo_root() / "config/sim.yaml").read_text())
    for index in range(8):
        d = golden.episode_digest(truth, 0, index)
        assert (d["outcome"] == 2) == (truth.min_clearance_m < 1.0), (index, truth.min_clearance_m)
    lidar_cfg = sim.parse_sim_config(
        yaml.safe_dump(golden.merged(base, {**noisy, "episode": {"collision_rule": "lidar_min"}}))
    )
    truth_cfg = sim.parse_sim_config(
        yaml.safe_dump(golden.merged(base, {**noisy, "episode": {"collision_rule": "truth"}}))
    )
    layout = sim.load_scenario(str(repo_root() / "scenarios" / f"{scenario}.yaml"))
    outcomes = {}
    for name, c in (("lidar_min", lidar_cfg), ("truth", truth_cfg)):
        s, oracle = sim.Simulator(c, layout), sim.Oracle(c)
        outcomes[name] = [golden.episode_digest(s, 0, i, oracle)["outcome"] for i in range(8)]
    assert 2 not in outcomes["truth"], outcomes
    assert outcomes["lidar_min"].count(2) >= 2, outcomes
