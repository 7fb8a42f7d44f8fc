"""The evaluation harness: metrics on hand-made logs, reproducible episodes on both paths, and the
report (tables, figures) from a tiny real run; --sim-set, --tag, the least clearance and the
robustness curves (and sweeps/robustness.yaml, which runs them)."""

import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import uav_fusion_nav_sim as sim
import yaml

from uav_fusion_nav_trainer.envs import UavFusionNavEnv
from uav_fusion_nav_trainer.harness import (
    main,
    make_decider,
    make_policy,
    merged_sim_config,
    parse_assignments,
    parse_method,
    run_in_process,
    run_ros,
    sim_config_for,
    sim_navigation_command,
)
from uav_fusion_nav_trainer.paths import repo_root, resolve_scenario
from uav_fusion_nav_trainer.records import EpisodeRecord, aggregate, episode_metrics, load_records
from uav_fusion_nav_trainer.report import (
    robustness_rows,
    summarise,
    tables_markdown,
    training_seed_markdown,
    training_seed_rows,
    wilson_interval,
)
from uav_fusion_nav_trainer.sweep import load_grid


def _rec(outcome, steps, path=10.0, ret=1.0, seed=0, safety=None, method="M"):
    return EpisodeRecord(
        method, "s", seed, 0, outcome, steps, path, ret, safety_interventions=safety
    )


def test_metrics_count_every_outcome_and_average_successes_only():
    recs = [
        _rec("success", 50, 20.0),
        _rec("success", 60, 22.0),
        _rec("collision", 10, 3.0),
        _rec("out_of_bounds", 30, 9.0),
        _rec("timeout", 70, 25.0),
    ]
    m = episode_metrics(recs)
    assert (m["SR"], m["CR"], m["OR"], m["TR"]) == (0.4, 0.2, 0.2, 0.2)
    assert m["ATS"] == 55.0 and m["path_m"] == 21.0 and m["n"] == 5
    assert math.isnan(m["safety"])  # in-process: no safety filter
    m = episode_metrics([_rec("success", 10, safety=2), _rec("collision", 30, safety=2)])
    assert m["safety"] == pytest.approx(4 / 40)


def test_metrics_of_empty_and_all_failed_logs():
    m = episode_metrics([])
    assert m["n"] == 0 and all(math.isnan(m[k]) for k in ("SR", "ATS", "path_m"))
    m = episode_metrics([_rec("collision", 5), _rec("timeout", 70)])
    assert m["SR"] == 0.0 and math.isnan(m["ATS"]) and math.isnan(m["path_m"])
    # written for readers other than Python's, the NaN of no success is null, not NaN
    from uav_fusion_nav_trainer.records import strict_json

    text = strict_json({"m": m, "seeds": [m["ATS"], 1.5, float("inf")]})
    assert "NaN" not in text and "Infinity" not in text
    back = json.loads(text)
    assert (
        back["m"]["ATS"] is None and back["m"]["SR"] == 0.0 and back["seeds"] == [None, 1.5, None]
    )


def test_aggregate_is_mean_and_sd_over_seeds_ignoring_nan():
    agg = aggregate([{"SR": 0.5, "ATS": 40.0}, {"SR": 1.0, "ATS": float("nan")}])
    assert agg["SR"] == (0.75, 0.25) and agg["ATS"] == (40.0, 0.0)


def test_summary_rows_group_by_path_method_scenario_and_seed():
    recs = [_rec("success", 50, seed=0), _rec("collision", 9, seed=0), _rec("success", 40, seed=1)]
    recs.append(_rec("timeout", 70, seed=0, method="N"))
    rows = summarise(recs, {("in-process", "M", "s"): [1.0, 3.0]})
    m = next(r for r in rows if r["method"] == "M")
    assert m["seeds"] == 2 and m["episodes"] == 3
    assert m["SR_mean"] == pytest.approx(0.75) and m["SR_sd"] == pytest.approx(0.25)
    assert m["ASDT_ms_mean"] == 2.0
    md = tables_markdown(rows)
    assert "| M | 75.0 ± 25.0 |" in md and "| N | 0.0 ± 0.0 |" in md


def test_training_seed_rows_are_mean_and_sample_sd_over_the_models_of_a_group(tmp_path, capsys):
    from uav_fusion_nav_trainer.report import main

    # three training seeds: 2/2, 1/2 (over two evaluation seeds, pooled) and 0/2 successes
    recs = [_rec("success", 5, method="A0"), _rec("success", 5, method="A0", seed=1)]
    recs += [_rec("success", 5, method="A1"), _rec("collision", 5, method="A1", seed=1)]
    recs += [_rec("timeout", 5, method="A2"), _rec("timeout", 5, method="A2", seed=1)]
    recs.append(_rec("success", 5, method="B0"))  # a one-seed group: SD n/a
    rows = training_seed_rows(recs, {"A": ["A0", "A1", "A2"], "B": ["B0"], "C": ["A0", "X"]})
    a = next(r for r in rows if r["label"] == "A")
    assert a["per_seed_SR"] == [1.0, 0.5, 0.0] and a["SR_mean"] == pytest.approx(0.5)
    assert a["SR_sd"] == pytest.approx(0.5)  # sample SD of (1, 0.5, 0): n - 1 = 2
    assert a["CR_mean"] == pytest.approx(1 / 6) and a["TR_mean"] == pytest.approx(1 / 3)
    assert [r["label"] for r in rows] == ["A", "B"]  # C names a model without episodes
    md = training_seed_markdown(rows)
    assert "| A | s | 100.0 | 50.0 | 0.0 | 50.0 +- 50.0 |" in md and "| 100.0 +- n/a |" in md
    log = tmp_path / "episodes.jsonl"
    log.write_text("".join(r.to_json() + "\n" for r in recs))
    assert main([str(log), "--group", "A=A0,A1,A2"]) == 0
    assert "50.0 +- 50.0" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        main([str(log), "--group", "A=A0,NOPE"])  # a method the logs do not hold
    assert "NOPE" in capsys.readouterr().err


def test_parse_method():
    assert parse_method("dwa").kind == "planner"
    m = parse_method(f"Mine={repo_root() / 'models/sacp_fusion'}")
    assert m.name == "Mine" and m.kind == "model" and m.sensors == "fusion"
    assert parse_method(str(repo_root() / "models/sacp_fusion")).name == "SAC-P"
    with pytest.raises(FileNotFoundError, match="manifest"):
        parse_method("/nonexistent/model")


def test_oracle_is_a_method_that_flies_every_feasible_episode():
    oracle = parse_method("oracle")
    assert oracle.kind == "oracle" and oracle.name == "Oracle"
    recs = run_in_process(oracle, "validation/baffles", 0, 6, num_envs=3, trajectories=1)
    assert [r.episode for r in recs] == list(range(6))
    assert all(r.outcome == "success" for r in recs), [r.outcome for r in recs]
    # it reaches the goal, so its path is at least the straight line
    for r in recs:
        assert r.path_length_m >= math.dist(r.start[:2], r.goal) - 0.5
    with pytest.raises(ValueError, match="in-process only"):
        run_ros(oracle, "mission_1", 0, 1)


def test_oracle_stands_still_where_no_path_exists(tmp_path):
    closed = tmp_path / "closed.yaml"
    closed.write_text(
        "obstacles: [{shape: box, x_m: 0, y_m: 0, size_x_m: 0.3, size_y_m: 20, height_m: 5}]\n"
        "start_goal: {pairs: [{start: [-8, 0], goal: [8, 0]}]}\n"
    )
    (r,) = run_in_process(parse_method("oracle"), str(closed), 0, 1, num_envs=1)
    assert r.outcome == "timeout" and r.path_length_m == 0.0


def test_episodes_are_the_same_whatever_the_batching():
    apf = parse_method("apf")
    a = run_in_process(apf, "mission_1", 5, 5, num_envs=1, trajectories=1)
    b = run_in_process(apf, "mission_1", 5, 5, num_envs=3, trajectories=0)
    key = [(r.episode, r.outcome, r.steps, round(r.path_length_m, 6)) for r in a]
    assert key == [(r.episode, r.outcome, r.steps, round(r.path_length_m, 6)) for r in b]
    scenario = sim.load_scenario(str(resolve_scenario("mission_1")))
    for r in a:  # each record is episode (seed, index) of the C++ generator
        ep = sim.generate_episode(scenario, 5, r.episode)
        assert r.start == list(ep["start"]) and r.goal == list(ep["goal"])
    assert a[0].trajectory and len(a[0].trajectory) == a[0].steps + 1
    assert a[0].obstacles and a[1].trajectory is None


def test_the_bound_decider_gives_the_harness_commands_one_observation_at_a_time():
    # The harness's batch path (planners: the bound core Decider; models: the TorchScript files in
    # PyTorch, batched) against the bound Decider on one observation at a time, in m/s, as a
    # nodelet decides: the same commands (the planners bit for bit).
    env = UavFusionNavEnv(scenario="mission_1", sensors="fusion")
    obs, _ = env.reset(seed=2, options={"episode_index": 0})
    seen = []
    for t in range(12):
        seen.append(obs)
        obs, *_ = env.step(np.array([0.9, 0.4 * math.sin(t)], np.float32))
    env.close()
    batch = {k: np.stack([o[k] for o in seen]) for k in seen[0]}
    scale = np.array([env.sim_config.v_max_mps, env.sim_config.w_max_radps])
    for spec in ("apf", "dwa", str(repo_root() / "models/sacp_fusion")):
        method = parse_method(spec)
        decider = make_decider(method, env.sim_config)
        want = make_policy(method, env.sim_config)(batch)
        got = np.array([decider.decide(o["lidar"], o["state"], depth=o["depth"]) for o in seen])
        assert np.abs(got).max() > 0.05, spec  # the commands are not trivially zero
        if method.kind == "planner":
            np.testing.assert_array_equal((got / scale).astype(np.float32), want, err_msg=spec)
        else:
            np.testing.assert_allclose(got / scale, want, atol=1e-5, err_msg=spec)
            assert decider.kind == "policy" and decider.uses_depth
            # core_decider: the nodelets' decider on each row, whatever the batch
            core = make_policy(method, env.sim_config, core_decider=True)(batch)
            np.testing.assert_array_equal(core, (got / scale).astype(np.float32), err_msg=spec)


def test_cli_writes_jsonl_tables_and_figures_and_redraws(tmp_path):
    out = tmp_path / "run"
    argv = [
        "--methods",
        "apf",
        "dwa",
        "--scenarios",
        "mission_1",
        "generalization_1",
        "--seeds",
        "0",
        "1",
        "--episodes",
        "3",
        "--out",
        str(out),
        "--timing-decisions",
        "5",
    ]
    assert main(argv) == 0
    for f in (
        "episodes.jsonl",
        "summary.csv",
        "tables.md",
        "sr_bars.png",
        "trajectories_mission_1.png",
        "trajectories_generalization_1.png",
    ):
        assert (out / f).stat().st_size > 0, f
    recs = load_records(out / "episodes.jsonl")
    assert len(recs) == 2 * 2 * 2 * 3
    assert {r.method for r in recs} == {"APF", "DWA"}
    tables = (out / "tables.md").read_text()
    assert "## mission_1 (in-process, 2 seeds x 3 episodes)" in tables and "| DWA |" in tables
    (out / "tables.md").unlink()
    assert main(["--report-only", "--out", str(out)]) == 0
    assert (out / "tables.md").read_text().count("| APF |") == 2
    merged = tmp_path / "merged"  # runs made separately combine into one report
    assert main(["--report-only", "--merge", str(out), str(out), "--out", str(merged)]) == 0
    assert len(load_records(merged / "episodes.jsonl")) == 2 * len(recs)
    assert (merged / "sr_bars.png").exists() and (merged / "timings.json").exists()


@pytest.mark.skipif(
    shutil.which("roslaunch") is None and os.environ.get("UFN_REQUIRE_ROS") != "1",
    reason="needs the catkin workspace",
)
@pytest.mark.parametrize(
    "launch_args", [(), ("sim_in_stack:=true",)], ids=["sim_alone", "sim_in_stack"]
)
def test_ros_path_flies_the_same_episodes_through_the_stack(tmp_path, launch_args):
    """Also with the sim loaded into the stack's nodelet manager (its messages by pointer)."""
    # the suite (scripts/run_tests.sh) sets UFN_REQUIRE_ROS=1: there a missing ROS is a failure
    assert shutil.which("roslaunch"), "roslaunch is not on PATH: source the catkin workspace"
    scenario = str(repo_root() / "test/data/easy.yaml")
    apf = parse_method("apf")
    # safety filter as a pass-through, so that the commands are the planner's own on both paths
    ros = run_ros(
        apf,
        scenario,
        3,
        2,
        safety=False,
        timeout_s=120,
        log=tmp_path / "launch.log",
        launch_args=launch_args,
    )
    local = run_in_process(apf, scenario, 3, 2)
    assert [r.episode for r in ros] == [0, 1] and all(r.path == "ros" for r in ros)
    assert [r.outcome for r in ros] == [r.outcome for r in local] == ["success", "success"]
    for r, q in zip(ros, local, strict=True):
        # the pass-through filter's statuses are counted, not assumed: it changed nothing
        assert r.safety_interventions == 0
        # lockstep: the same episode, planner and sensors give the same decisions
        assert r.steps == q.steps
        assert r.path_length_m == pytest.approx(q.path_length_m, abs=1e-4)  # logs' rounding
        assert r.episode_return == pytest.approx(q.episode_return, abs=1e-3)
    json.dumps([r.to_json() for r in ros])
    if not launch_args:
        # every decision's DecisionStats reached the listener (with the sim in the stack's manager
        # the decisions can come before the listener's connection is up: not checked there)
        assert [len(r.decision_ms) for r in ros] == [r.steps for r in ros]
        assert np.isfinite([t for r in ros for t in r.decision_ms]).all()


@pytest.mark.skipif(
    shutil.which("roslaunch") is None and os.environ.get("UFN_REQUIRE_ROS") != "1",
    reason="needs the catkin workspace",
)
def test_ros_path_with_the_policy_and_the_filter_flies_the_in_process_episodes(
    tmp_path, monkeypatch
):
    """The shipped policy (depth stack, TorchScript) through the whole stack with the safety
    filter on: the same episodes as in-process, from the first (the filter's first map) to the
    later ones (each episode's first depth image on a new stack, episode_sync). Traced
    (UFN_TRACE_DIR, ros/trace.h): every decision's callbacks are in bench/pipeline_trace.py's
    timeline, in the order the pipeline runs them."""
    assert shutil.which("roslaunch"), "roslaunch is not on PATH: source the catkin workspace"
    trace_dir = tmp_path / "trace"
    trace_dir.mkdir()
    monkeypatch.setenv("UFN_TRACE_DIR", str(trace_dir))  # the launch's environment
    policy = parse_method(str(repo_root() / "models/sacp_fusion"))
    ros = run_ros(policy, "mission_3", 0, 3, safety=True, timeout_s=180, log=tmp_path / "l.log")
    # the commands of the nodelets' own decider (batched PyTorch differs by about 1e-6, which the
    # closed loop can grow into other paths on some CPUs: 24.4 against 24.5 m on an AVX-512 EPYC)
    local = run_in_process(policy, "mission_3", 0, 3, core_decider=True)
    # where the filter changed nothing the paths must agree exactly (an intervention may differ)
    same = [(r, q) for r, q in zip(ros, local, strict=True) if r.safety_interventions == 0]
    assert len(same) >= 2, [r.safety_interventions for r in ros]
    for r, q in same:
        assert (r.outcome, r.steps) == (q.outcome, q.steps), (r, q)
        assert r.path_length_m == pytest.approx(q.path_length_m, abs=1e-4)

    sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))
    from pipeline_trace import chain, decisions, read_events, report

    assert len(list(trace_dir.glob("trace.*"))) == 2  # the sim's process and the manager's
    windows = decisions(read_events(trace_dir))
    # each command of the run closes a window but the last (the sim shuts down on it)
    assert len(windows) == sum(r.steps for r in ros) - 1, len(windows)
    for w in windows:
        first = {}
        for who, topic, start, end in w["calls"]:
            assert end >= start
            first.setdefault((who.rsplit("/", 1)[-1], topic.rsplit("/", 1)[-1]), start)
        # the CNN's features reach the policy after the image reached the encoder, and the
        # filter's command goes out after the policy's command reached it
        assert first[("depth_encoder", "image_rect_raw")] < first[("policy", "depth_features")]
        assert first[("policy", "depth_features")] < first[("safety_filter", "cmd_vel_raw")]
        assert w["published"] < first[("safety_filter", "cmd_vel_raw")] < w["sent"] < w["cmd"]
    lines = report(trace_dir)
    assert any(line.startswith("  safety filter's cmd_vel out at") for line in lines)
    # each command's own chain: the decision it came from, on one of the policy's inputs, and
    # for the features or the scan the nodelet that produced them, each link started in order
    chains = [c for c in map(chain, windows) if c is not None]
    assert len(chains) >= 0.9 * len(windows), (len(chains), len(windows))
    for c in chains:
        assert c["decided on"] in ("depth_features", "scan_128", "odom", "episode", "goal"), c
        assert c["input's producer takes"] >= 0 and c["the decision takes"] >= 0, c
        assert c["the filter's check and send"] >= 0, c
    assert any(line.startswith("the command's own chain where the policy") for line in lines)


@pytest.mark.skipif(
    shutil.which("roslaunch") is None and os.environ.get("UFN_REQUIRE_ROS") != "1",
    reason="needs the catkin workspace",
)
def test_ros_path_flies_the_compact_model_as_in_process(tmp_path):
    """models/sacp_fusion_compact (the distilled depth CNN) is a model like any other to the stack:
    the depth_encoder nodelet runs its CNN, and each episode is the one the core's decider flies
    in-process, to the last bit. The harness's default, the frozen files batched in PyTorch,
    differs from the nodelets' LibTorch at batch 1 by about 1e-6 in the features, which the
    closed loop turned into paths 0.1-0.2 m apart on mission_2: same outcomes and decisions."""
    assert shutil.which("roslaunch"), "roslaunch is not on PATH: source the catkin workspace"
    compact = parse_method(str(repo_root() / "models/sacp_fusion_compact"))
    ros = run_ros(compact, "mission_2", 0, 3, safety=True, timeout_s=120, log=tmp_path / "l.log")
    local = run_in_process(compact, "mission_2", 0, 3, core_decider=True)
    batched = run_in_process(compact, "mission_2", 0, 3)
    assert [r.outcome for r in local] == ["success"] * 3
    for r, q, b in zip(ros, local, batched, strict=True):
        assert r.safety_interventions == 0  # mission_2's walls leave the filter nothing to change
        assert (r.outcome, r.steps) == (q.outcome, q.steps) == (b.outcome, b.steps), (r, q, b)
        assert r.path_length_m == pytest.approx(q.path_length_m, abs=1e-4)
        assert b.path_length_m == pytest.approx(q.path_length_m, abs=0.5)


@pytest.mark.skipif(
    shutil.which("roslaunch") is None and os.environ.get("UFN_REQUIRE_ROS") != "1",
    reason="needs the catkin workspace",
)
@pytest.mark.parametrize(
    ("memory", "scenario"),
    [
        ("{track_lags: [1, 3]}", "test/data/easy.yaml"),
        # walls across the route: the guide's bearing leaves the straight line from the first scan
        ("{guide: {enabled: true}}", "scenarios/validation/baffles.yaml"),
    ],
    ids=["track_memory", "goal_guide"],
)
def test_ros_path_with_a_memory_model_flies_the_in_process_episodes(tmp_path, memory, scenario):
    """A fusion model with an observation memory of its own (a tiny run of sim_overrides
    observation.track_lags, or observation.guide), through the stack with config/sim.yaml
    unchanged (neither in it): the policy nodelet builds the track from odometry, or the goal
    guide's map from the scan inside the episode's arena, as its manifest says, and flies what
    the simulator's own observation flies in-process, decision for decision."""
    assert shutil.which("roslaunch"), "roslaunch is not on PATH: source the catkin workspace"
    from uav_fusion_nav_trainer.export import export_models

    cfg = tmp_path / "memory.yaml"
    cfg.write_text(
        f"""
algo: sacp
sac: {{batch_size: 16, buffer_size: 1000, hidden: [32, 32]}}
encoder: {{samples: 64, iterations: 3, batch_size: 8, num_envs: 4}}
train: {{num_envs: 4, total_steps: 96, learning_starts: 64, updates_per_step: 0.25,
        eval_every: 100000, eval_episodes: 4, checkpoint_every: 96, log_every: 48,
        sim_overrides: {{observation: {memory}}}}}
"""
    )
    run = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, "-m", "uav_fusion_nav_trainer.train", "--config", str(cfg)]
        + ["--out", str(run), "--seed", "5", "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    export_models(run, tmp_path / "model")
    model = parse_method(str(tmp_path / "model"))
    observation = sim.model_observation(str(tmp_path / "model" / "manifest.json"))
    assert observation["track_lags"] == ([1, 3] if "track" in memory else [])
    assert observation["guide"]["enabled"] == ("guide" in memory)
    path = str(repo_root() / scenario)
    ros = run_ros(model, path, 3, 2, safety=False, timeout_s=120, log=tmp_path / "l.log")
    local = run_in_process(model, path, 3, 2, core_decider=True)
    assert [r.episode for r in ros] == [0, 1]
    for r, q in zip(ros, local, strict=True):
        assert (r.outcome, r.steps) == (q.outcome, q.steps), (r, q)
        assert r.steps > 3  # past the longest lag: the track has moved
        assert r.path_length_m == pytest.approx(q.path_length_m, abs=1e-4)  # logs' rounding
    if "guide" in memory:  # the guide bent these episodes' bearing: the test can tell
        guided = sim.Simulator(
            sim.load_sim_config(sim_config_for(model, None)), sim.load_scenario(path)
        )
        straight = sim.Simulator(
            sim.load_sim_config(sim_config_for(parse_method("dwa"), None)), sim.load_scenario(path)
        )
        bent = []
        for episode in (0, 1):
            guided.reset(3, episode)
            straight.reset(3, episode)
            a, b = guided.observation()["state"], straight.observation()["state"]
            bent.append(float(np.abs(a[:3] - b[:3]).max()))
        assert max(bent) > 0.02, bent


def test_a_model_on_another_vehicle_is_refused_and_its_memory_comes_from_its_manifest(tmp_path):
    # the shipped model was trained on one LiDAR scan per observation, no track memory, and LiDAR
    # bins of 10 m range
    cfg = (repo_root() / "config/sim.yaml").read_text()
    assert "  lidar_frames: 1 " in cfg and "  track_lags: [] " in cfg
    model = parse_method(str(repo_root() / "models/sacp_fusion"))
    # another observation memory in the file: the model's own is used (as the nodelets do)
    memory = tmp_path / "memory.yaml"
    memory.write_text(
        cfg.replace("  lidar_frames: 1 ", "  lidar_frames: 3 ", 1).replace(
            "  track_lags: [] ", "  track_lags: [2, 4] ", 1
        )
    )
    used = sim.load_sim_config(sim_config_for(model, str(memory)))
    assert used.lidar_frames == 1 and list(used.track_lags) == [] and used.state_size == 5
    assert sim_config_for(parse_method("dwa"), str(memory)) == str(memory)  # planners: the file's
    recs = run_in_process(model, "mission_1", 0, 1, num_envs=1, sim_config=str(memory))
    want = run_in_process(model, "mission_1", 0, 1, num_envs=1)
    assert [r.to_json() for r in recs] == [r.to_json() for r in want]
    # another sensor: refused, naming the field
    other = tmp_path / "sim.yaml"
    other.write_text(cfg.replace("  max_range_m: 10.0", "  max_range_m: 12.0"))
    assert other.read_text() != cfg
    for core in (False, True):  # either decider
        with pytest.raises(ValueError, match=r"max_range_m: model 10, running 12.*--sim-config"):
            run_in_process(
                model, "mission_1", 0, 1, num_envs=1, sim_config=str(other), core_decider=core
            )
    # the config it was trained on passes the check
    assert (
        sim.load_sim_config(str(repo_root() / "config/sim.yaml")).model_mismatches(
            str(repo_root() / "models/sacp_fusion/manifest.json")
        )
        == []
    )


def test_the_episode_log_is_read_through_the_core_schema():
    line = json.dumps(
        {
            "scenario": "mission_1",
            "seed": 0,
            "episode_index": 4,
            "outcome": "success",
            "steps": 57,
            "return": 790.5,
            "path_length_m": 22.5,
            "final_distance_m": 0.41,
            "sim_time_s": 23.2,
            "terms": dict.fromkeys(sim.REWARD_TERMS, 1.0),
            "end_stamp_s": 123.4,  # the sim nodelet's own field: not part of the schema
        }
    )
    got = sim.read_episode_summary(line, "log line 1")
    assert got["episode_index"] == 4 and got["outcome"] == "success" and got["return"] == 790.5
    assert "end_stamp_s" not in got
    with pytest.raises(ValueError, match="log line 2: path_length_m: missing"):
        sim.read_episode_summary(line.replace('"path_length_m"', '"path_m"'), "log line 2")
    with pytest.raises(ValueError, match="log line 3: not JSON"):
        sim.read_episode_summary(line[:-2], "log line 3")


# -- --sim-set, --tag, min_clearance_m, robustness curves ----------------------------------------

EASY = str(repo_root() / "test/data/easy.yaml")


def _eval(out, *extra, methods=("apf",), episodes=2, seeds=("0",)):
    argv = ["--methods", *methods, "--scenarios", EASY, "--seeds", *seeds]
    argv += ["--episodes", str(episodes), "--timing-decisions", "0", "--trajectories", "3"]
    assert main([*argv, "--out", str(out), *extra]) == 0
    return load_records(out / "episodes.jsonl")


def _key(recs):
    return [(r.method, r.episode, r.outcome, r.steps, round(r.path_length_m, 6)) for r in recs]


def test_sim_set_reaches_the_simulator_of_every_method(tmp_path):
    methods = ("apf", "dwa", "oracle")
    plain = _eval(tmp_path / "plain", methods=methods)
    delayed = _eval(tmp_path / "delay", "--sim-set", "uav.command_delay_s=0.4", methods=methods)
    windy = _eval(
        tmp_path / "wind",
        "--sim-set",
        "wind.mean_mps=3",
        "--sim-set",  # repeatable as well as several items at once
        "wind.gust_std_mps=1",
        methods=methods,
    )
    for a, b in ((plain, delayed), (plain, windy)):
        assert [(r.method, r.episode) for r in a] == [(r.method, r.episode) for r in b]
        for method in ("APF", "DWA", "Oracle"):  # each method's episodes changed
            mine = [(p, q) for p, q in zip(a, b, strict=True) if p.method == method]
            assert any(_key([p]) != _key([q]) for p, q in mine), method
            assert any(p.trajectory != q.trajectory for p, q in mine), method
    # the start and goal are the episode's: only the flight differs
    assert [r.start for r in plain] == [r.start for r in windy]
    # the merged file the episodes flew is kept beside them, and the C++ parser reads it back
    merged = tmp_path / "wind" / "sim_config.yaml"
    cfg = yaml.safe_load(merged.read_text())
    assert cfg["wind"]["mean_mps"] == 3 and cfg["wind"]["gust_std_mps"] == 1
    assert cfg["uav"] == yaml.safe_load((repo_root() / "config/sim.yaml").read_text())["uav"]
    sim.load_sim_config(str(merged))
    assert not (tmp_path / "plain" / "sim_config.yaml").exists()
    # --sim-set on --sim-config: the two merge, and the same keys give the same episodes
    assert _key(_eval(tmp_path / "again", "--sim-set", "uav.command_delay_s=0.4")) == _key(
        [r for r in delayed if r.method == "APF"]
    )
    base = tmp_path / "base.yaml"
    base.write_text(merged.read_text())
    both = _eval(tmp_path / "both", "--sim-config", str(base), "--sim-set", "wind.gust_std_mps=1")
    assert _key(both) == _key([r for r in windy if r.method == "APF"])


def test_sim_set_comes_before_the_models_own_observation_memory(tmp_path):
    model = parse_method(str(repo_root() / "models/sacp_fusion"))
    merged = merged_sim_config(None, {"observation.lidar_frames": 3, "wind.mean_mps": 3})
    used = yaml.safe_load(Path(sim_config_for(model, merged)).read_text())
    # the model's memory (one scan) replaces the file's, the disturbance stays
    assert used["observation"]["lidar_frames"] == 1 and used["wind"]["mean_mps"] == 3
    assert sim.load_sim_config(merged).lidar_frames == 3  # the merged file had three
    windy = run_in_process(model, EASY, 0, 1, num_envs=1, trajectories=1, sim_config=merged)
    calm = run_in_process(model, EASY, 0, 1, num_envs=1, trajectories=1)
    assert windy[0].trajectory != calm[0].trajectory


def test_assignments_are_read_as_yaml_and_a_bad_sim_set_key_is_refused_before_any_episode(
    tmp_path, capsys
):
    got = parse_assignments(
        ["a.b=2", "a.c=1e-3", "a.d=[1, 3]", "a.e=true", "a.f=text", "a.b=4"], "--sim-set", True
    )
    assert got == {"a.b": 4, "a.c": 0.001, "a.d": [1, 3], "a.e": True, "a.f": "text"}
    assert parse_assignments(["level=0.10"], "--tag", False) == {"level": "0.10"}
    for bad in ("wind.mean_mps", "=2", "wind..mean_mps=2"):
        with pytest.raises(ValueError, match="expected NAME=VALUE"):
            parse_assignments([bad], "--sim-set", True)
    out = tmp_path / "bad"
    cases = {
        "wind.mean_mpss=1": r"wind\.mean_mpss.*unknown key",  # misspelt: the C++ parser's words
        "lidar.noise_std_m=-1": r"lidar\.noise_std_m.*outside the allowed range",
        "uav.command_delay_s=soon": r"uav\.command_delay_s.*cannot read",
        "windy.mean_mps=1": r"windy.*unknown key",
        "wind.mean_mps.x=1": r"wind\.mean_mps is a value in the sim config, not a section",
        "wind.mean_mps": r"expected NAME=VALUE",
    }
    for item, message in cases.items():
        with pytest.raises(SystemExit) as e:
            main(["--methods", "apf", "--scenarios", EASY, "--episodes", "1", "--out", str(out)]
                 + ["--sim-set", "wind.gust_std_mps=0.5", item])  # fmt: skip
        assert re.search(message, str(e.value)), (item, e.value)
        if "section" not in message and "NAME" not in message:
            assert "refused by the sim config parser" in str(e.value)
            assert item in str(e.value) and "gust_std_mps" not in str(e.value)  # the culprit
        assert not out.exists()  # refused before anything ran or was written


def test_tags_and_the_least_clearance_land_in_episodes_jsonl(tmp_path):
    out = tmp_path / "tagged"
    recs = _eval(out, "--tag", "axis=wind", "level=2", "--tag", "unit=m/s", episodes=3)
    lines = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert all(j["tags"] == {"axis": "wind", "level": "2", "unit": "m/s"} for j in lines)
    assert [r.tags for r in recs] == [{"axis": "wind", "level": "2", "unit": "m/s"}] * 3
    # the least true clearance: to the one cylinder (x 0, y 0.4, r 0.5) of easy.yaml from the
    # body centre, at the 0.1 s physics steps; the trace is per 0.4 s decision (<= 0.4 m apart)
    for r in recs:
        traced = min(math.dist(p, (0.0, 0.4)) - 0.5 for p in r.trajectory)
        assert traced - 0.4 <= r.min_clearance_m <= traced + 1e-6, (r.min_clearance_m, traced)
        assert 0.5 < r.min_clearance_m < 3.0
    rows = list(csv.DictReader((out / "summary.csv").open()))
    assert rows[0]["tags"] == "axis=wind level=2 unit=m/s"
    want = [r.min_clearance_m for r in recs]
    assert float(rows[0]["clearance_min_m"]) == pytest.approx(min(want))
    assert float(rows[0]["clearance_m_mean"]) == pytest.approx(np.mean(want))
    assert "## easy (in-process, 1 seeds x 3 episodes) [axis=wind level=2 unit=m/s]" in (
        (out / "tables.md").read_text()
    )
    # no obstacle: +inf, written as JSON null; untagged runs carry no tags
    empty = tmp_path / "empty.yaml"
    empty.write_text(
        "arena: {x_min: -7.0, x_max: 7.0, y_min: -5.0, y_max: 5.0}\nobstacles: []\n"
        "start_goal: {pairs: [{start: [-3, 0], goal: [3, 0]}]}\n"
    )
    assert main(["--methods", "apf", "--scenarios", str(empty), "--episodes", "1",
                 "--timing-decisions", "0", "--out", str(tmp_path / "e")]) == 0  # fmt: skip
    (line,) = (tmp_path / "e" / "episodes.jsonl").read_text().splitlines()
    assert '"min_clearance_m": null' in line and "tags" not in json.loads(line)
    assert "tags" not in next(csv.DictReader((tmp_path / "e" / "summary.csv").open()))


def _tagged(method, outcome, axis, level, seed=0, episode=0, clearance=1.5, unit="m/s"):
    tags = {"axis": axis, "level": str(level), "unit": unit}
    return EpisodeRecord(method, "s", seed, episode, outcome, 10, 5.0, 1.0,
                         min_clearance_m=clearance, tags=tags)  # fmt: skip


def _table(md):
    """robustness.md's table rows (every table's, under its own header) as dicts of their cells."""
    rows, head = [], None
    for line in md.splitlines():
        if not line.startswith("| "):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[0] == "axis":
            head = cells
        else:
            rows.append(dict(zip(head, cells, strict=True)))
    return rows


def test_robustness_curves_are_the_records_rates(tmp_path, capsys):
    recs = []
    # wind: one seed; APF 8 of 10 successes at level 0, 3/10 (5 collisions) at 2; DWA all fail
    strong = ["success"] * 3 + ["collision"] * 5 + ["timeout"] * 2
    for k in range(10):
        recs.append(_tagged("APF", "success" if k < 8 else "timeout", "wind", 0, episode=k))
        recs.append(_tagged("APF", strong[k], "wind", 2, episode=k, clearance=1.0 + 0.02 * k))
        recs.append(_tagged("DWA", "collision", "wind", 0, episode=k))
    # delay: two seeds at each level (SD over seeds)
    for seed, outcomes in ((0, ["success", "success"]), (1, ["success", "collision"])):
        for k, o in enumerate(outcomes):
            recs.append(_tagged("APF", o, "delay", 0.1, seed=seed, episode=k, unit="s"))
            recs.append(_tagged("APF", "out_of_bounds", "delay", 0.4, seed, k, unit="s"))
    a, b = tmp_path / "a", tmp_path / "b"
    for d, part in ((a, recs[::2]), (b, recs[1::2])):
        d.mkdir()
        (d / "episodes.jsonl").write_text("".join(r.to_json() + "\n" for r in part))
    out = tmp_path / "curves"
    assert main(["--report-only", "--merge", str(a), str(b), "--out", str(out), "--curves",
                 "wind"]) == 0  # fmt: skip
    assert (out / "robustness_wind.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not (out / "robustness_delay.png").exists()  # not asked for
    rows = _table((out / "robustness.md").read_text())
    assert {r["axis"] for r in rows} == {"wind"} and len(rows) == 3
    by = {(r["method"], r["level (m/s)"]): r for r in rows}
    lo, hi = wilson_interval(8, 10)
    assert (round(100 * lo, 1), round(100 * hi, 1)) == (49.0, 94.3)  # the textbook's 8 of 10
    assert by[("APF", "0")]["SR %"] == "80.0 [49.0, 94.3]" and by[("APF", "0")]["n"] == "10"
    assert by[("APF", "0")]["TR %"] == "20.0" and by[("APF", "0")]["CR %"].startswith("0.0 [")
    apf2 = by[("APF", "2")]
    assert apf2["SR %"].startswith("30.0 [") and apf2["CR %"].startswith("50.0 [")
    assert (apf2["TR %"], apf2["least m"], apf2["clearance m"]) == ("20.0", "1.00", "1.09")
    assert by[("DWA", "0")]["CR %"].startswith("100.0 [") and by[("DWA", "0")]["SR %"] == (
        "0.0 [0.0, 27.8]"
    )
    # every axis by default; several seeds: mean +- SD over them
    assert main(["--report-only", "--merge", str(a), str(b), "--out", str(out)]) == 0
    assert (out / "robustness_delay.png").exists()
    delay = {r["level (s)"]: r for r in _table((out / "robustness.md").read_text())
             if r["axis"] == "delay"}  # fmt: skip
    # seeds 1.0 and 0.5: mean 75 %, SD 25 %
    assert delay["0.1"]["SR %"] == "75.0 ± 25.0" and delay["0.1"]["CR %"] == "25.0 ± 25.0"
    assert delay["0.4"]["OR %"] == "100.0 ± 0.0" and delay["0.4"]["seeds"] == "2"
    rows = robustness_rows(load_records(out / "episodes.jsonl"), ["delay"])
    assert [(r["level"], r["bar"]) for r in rows] == [(0.1, "sd"), (0.4, "sd")]
    assert rows[0]["SR_lo"] == pytest.approx(0.5) and rows[0]["SR_hi"] == pytest.approx(1.0)
    with pytest.raises(SystemExit, match="no records tagged axis=gusts.*axes: wind, delay"):
        main(["--report-only", "--out", str(out), "--curves", "gusts"])
    # untagged records: no curves, and no robustness files
    plain = tmp_path / "plain"
    plain.mkdir()
    (plain / "episodes.jsonl").write_text(_rec("success", 5).to_json() + "\n")
    assert main(["--report-only", "--out", str(plain)]) == 0
    assert not list(plain.glob("robustness*"))


def test_robustness_curves_of_real_runs_at_three_wind_levels(tmp_path):
    cells = []
    for level in (0, 2, 4):
        out = tmp_path / f"wind_{level}"
        _eval(out, "--sim-set", f"wind.mean_mps={level}", f"wind.gust_std_mps={level / 3}",
              "--tag", "axis=wind", f"level={level}", "unit=m/s", methods=("apf", "dwa"),
              episodes=3, seeds=("0", "1"))  # fmt: skip
        cells.append(str(out))
    merged = tmp_path / "merged"
    assert main(["--report-only", "--merge", *cells, "--out", str(merged)]) == 0
    recs = load_records(merged / "episodes.jsonl")
    assert len(recs) == 3 * 2 * 2 * 3 and (merged / "robustness_wind.png").stat().st_size > 0
    rows = _table((merged / "robustness.md").read_text())
    assert len(rows) == 3 * 2
    for row in rows:
        mine = [
            r for r in recs if r.method == row["method"] and r.tags["level"] == row["level (m/s)"]
        ]
        per_seed = [[r for r in mine if r.seed == s] for s in (0, 1)]
        for col, outcome in (("SR %", "success"), ("CR %", "collision")):
            rates = [np.mean([r.outcome == outcome for r in v]) for v in per_seed]
            assert row[col] == f"{100 * np.mean(rates):.1f} ± {100 * np.std(rates):.1f}", row
        assert row["least m"] == f"{min(r.min_clearance_m for r in mine):.2f}"
    # the wind made a difference the curves show (DWA fails in the strong wind on easy.yaml)
    dwa = {r["level (m/s)"]: r["SR %"] for r in rows if r["method"] == "DWA"}
    assert dwa["0"] != dwa["4"], dwa


def test_the_robustness_sweep_is_every_axis_and_level_and_its_report_merges_them():
    path = repo_root() / "sweeps/robustness.yaml"
    cells = load_grid(path, {"walkers": [], "walker_speeds": []})  # the static world's axes
    evals, report = cells[:-1], cells[-1]
    axes = {
        "wind": ([0, 1, 2, 3, 4], "wind.mean_mps"),
        "delay": ([0, 0.1, 0.2, 0.4], "uav.command_delay_s"),
        "drift": ([0, 0.05, 0.1, 0.2], "odometry.position_walk_m_sqrt_s"),
        "lidar_noise": ([0.03, 0.06, 0.1, 0.15], "lidar.noise_std_m"),
        "depth_noise": ([0.002, 0.01, 0.02, 0.04], "camera.noise_std_at_1m_m"),
        "all": ([0, 1], None),
    }
    assert len(evals) == sum(len(v) for v, _ in axes.values())
    seen = {}
    for c in evals:
        argv = c.argv
        assert c.kind == "eval" and c.done_file == "timings.json" and not c.ros
        assert argv[:12] == ["--methods", "models/sacp_fusion", "apf", "dwa", "oracle",
                             "--scenarios", "generalization_2", "--seeds", "0", "--episodes",
                             "50", "--path"] and argv[12] == "in-process"  # fmt: skip
        tags = parse_assignments(_values(argv, "--tag"), "--tag", False)
        sets = parse_assignments(_values(argv, "--sim-set"), "--sim-set", True)
        merged_sim_config(None, sets)  # every level is a config the C++ parser takes
        level = float(tags["level"])
        seen.setdefault(tags["axis"], []).append(level)
        assert c.out.endswith(f"results/robustness/cells/{tags['axis']}_{tags['level']}")
        assert tags["unit"]
        key = axes[tags["axis"]][1]
        if key:  # each axis alone: its level is its key's value, the others untouched
            assert sets[key] == level and all(k.split(".")[0] == key.split(".")[0] for k in sets)
        if tags["axis"] == "wind":
            assert sets["wind.gust_std_mps"] == pytest.approx(level / 3, abs=1e-4)
        if tags["axis"] == "drift":
            assert sets["odometry.yaw_walk_rad_sqrt_s"] == pytest.approx(0.1 * level)
        if tags["axis"] == "lidar_noise":
            assert sets["lidar.noise_std_per_m"] == (0.002 if level >= 0.1 else 0)
        if tags["axis"] == "all" and level == 1:
            assert sets == {"wind.mean_mps": 2, "wind.gust_std_mps": 0.7,
                            "uav.command_delay_s": 0.1, "odometry.position_walk_m_sqrt_s": 0.05,
                            "odometry.yaw_walk_rad_sqrt_s": 0.005, "lidar.noise_std_m": 0.05,
                            "camera.noise_std_at_1m_m": 0.01, "lidar.latency_s": 0.05,
                            "camera.latency_s": 0.05}  # fmt: skip
        if tags["axis"] == "all" and level == 0:  # off: the default config, set explicitly
            default = yaml.safe_load((repo_root() / "config/sim.yaml").read_text())
            for k, v in sets.items():
                section, field = k.split(".")
                assert default[section][field] == v, k
    assert {a: sorted(v) for a, v in seen.items()} == {a: v for a, (v, _) in axes.items()}
    assert report.argv[:2] == ["--report-only", "--merge"] and report.done_file == ""
    assert report.argv[2:-2] == [str(Path(c.out).relative_to(c.workdir)) for c in evals]
    assert report.after == [c.name for c in evals] and report.argv[-2:] == [
        "--out",
        "results/robustness",
    ]
    # the moving-obstacle axes: a scenario file per level (every one of them exists), T_max 140
    default = load_grid(path)
    moving = [c for c in default if "/walker" in c.name]
    assert len(moving) == 6 + 4
    for c in moving:
        assert (repo_root() / _values(c.argv, "--scenarios")[0]).exists(), c.name
        assert _values(c.argv, "--sim-set") == ["episode.max_decisions=140"]
    more = load_grid(path, {"walkers": [0, 4], "walker_speeds": [0.5], "methods": ["apf"]})
    walkers = [c for c in more if "/walker" in c.name]
    assert [c.name for c in walkers] == ["robustness/walkers/0", "robustness/walkers/4",
                                         "robustness/walker_speed/0.5"]  # fmt: skip
    assert _values(walkers[1].argv, "--scenarios") == ["scenarios/dynamic/levels/walkers_n4.yaml"]
    assert _values(walkers[1].argv, "--tag")[:2] == ["axis=walkers", "level=4"]
    assert more[-1].argv[-4:-2] == ["results/robustness/cells/walkers_4",
                                    "results/robustness/cells/walker_speed_0.5"]  # fmt: skip
    assert more[-1].after[-3:] == [c.name for c in walkers]


def _values(argv, flag):
    """The values after ``flag`` up to the next option."""
    i = argv.index(flag) + 1
    out = []
    while i < len(argv) and not argv[i].startswith("--"):
        out.append(argv[i])
        i += 1
    return out


def test_grid_fields_read_mapping_levels(tmp_path):
    grid = tmp_path / "g.yaml"
    grid.write_text(
        "workdir: .\nvars:\n  lv: [{level: 1, sets: [a.b=1, a.c=2]}, {level: 2, sets: [a.b=3]}]\n"
        "cells:\n"
        "  - {name: 'e/{p.level}', kind: eval, grid: {p: lv},\n"
        "     args: {sim_set: '{p.sets}', tag: ['level={p.level}'], out: 'o/{p.level}'}}\n"
        "  - {name: r, kind: eval, after: ['e/*'],\n"
        "     args: {report_only: true, merge: ['o/{lv.level}'], out: o}}\n"
    )
    cells = load_grid(grid)
    assert cells[0].argv == ["--sim-set", "a.b=1", "a.c=2", "--tag", "level=1", "--out", "o/1"]
    assert cells[1].argv[:3] == ["--sim-set", "a.b=3", "--tag"] and cells[1].name == "e/2"
    assert cells[2].argv == ["--report-only", "--merge", "o/1", "o/2", "--out", "o"]
    grid.write_text(grid.read_text().replace("{p.sets}", "{p.set}"))
    with pytest.raises(ValueError, match=r"\{p.set\}.*not a mapping.*'set'"):
        load_grid(grid)


def test_ros_command_passes_a_scenario_file_as_an_absolute_path(tmp_path, monkeypatch):
    """The sim node runs in ROS_HOME: a scenario file given relative to here must reach it
    absolute; a name (mission_1) stays a name for the node to find in scenarios/."""
    monkeypatch.chdir(repo_root())
    cmd = sim_navigation_command(11999, "scenarios/dynamic/crossing.yaml", 0, 1, tmp_path, True)
    assert f"scenario:={repo_root() / 'scenarios/dynamic/crossing.yaml'}" in cmd
    assert "scenario:=mission_1" in sim_navigation_command(11999, "mission_1", 0, 1, tmp_path, True)


@pytest.mark.skipif(
    shutil.which("roslaunch") is None and os.environ.get("UFN_REQUIRE_ROS") != "1",
    reason="needs the catkin workspace",
)
def test_ros_path_flies_the_sim_set_config(tmp_path):
    """--sim-set on the ROS path: the merged file is the launch file's config:= (the sim and the
    stack), so the stack flies the in-process episodes of the same config, not the default's."""
    assert shutil.which("roslaunch"), "roslaunch is not on PATH: source the catkin workspace"
    merged = merged_sim_config(None, {"uav.command_delay_s": 0.4})
    apf = parse_method("apf")
    cmd = sim_navigation_command(11999, EASY, 3, 2, tmp_path, False, "apf", None, Path(merged))
    assert f"config:={Path(merged).resolve()}" in cmd
    ros = run_ros(apf, EASY, 3, 2, safety=False, timeout_s=120, log=tmp_path / "l.log",
                  config=merged)  # fmt: skip
    local = run_in_process(apf, EASY, 3, 2, sim_config=merged)
    plain = run_in_process(apf, EASY, 3, 2)
    assert _key(local) != _key(plain)  # the delay changes these episodes
    for r, q in zip(ros, local, strict=True):
        assert (r.outcome, r.steps) == (q.outcome, q.steps), (r, q)
        assert r.path_length_m == pytest.approx(q.path_length_m, abs=1e-4)
        # the sim's episode log carries the least clearance (rounded there)
        assert r.min_clearance_m == pytest.approx(q.min_clearance_m, abs=1e-3)
