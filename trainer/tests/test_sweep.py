"""uav-fusion-sweep: the grid files expand to the serial scripts' commands; a two-cell grid on a
local Ray writes what the serial commands of the same argv write; finished cells are skipped, a
training cell with fewer steps resumes from its checkpoint before the cells waiting for it run, a
failed cell stops only those; ROS cells hold the master port that run_ros uses."""

import json
import os
import shutil
import socket
import subprocess
import sys

import pytest
import torch

from uav_fusion_nav_trainer import harness
from uav_fusion_nav_trainer.paths import repo_root
from uav_fusion_nav_trainer.sweep import (
    PortBusy,
    hold_ros_port,
    load_grid,
    main,
    ros_environment,
    ros_port,
    run_sweep,
)

# SAC-P on LiDAR for 160 transitions, evaluations and checkpoints every 80 (test_sac_p's TINY),
# episodes of at most 10 decisions (the final evaluation flies 100)
TINY = """
algo: sacp
sac: {batch_size: 16, buffer_size: 2000, hidden: [32, 32]}
train: {num_envs: 4, total_steps: 160, learning_starts: 64, updates_per_step: 0.25,
        eval_every: 80, eval_episodes: 4, checkpoint_every: 80, log_every: 40,
        sim_overrides: {episode: {max_decisions: 10}}}
"""


@pytest.fixture(scope="module")
def local_ray():
    """A local Ray of two CPUs for the module; run_sweep joins it instead of starting one."""
    try:
        import ray
    except ImportError:
        # the suite (scripts/run_tests.sh) sets UFN_REQUIRE_ROS=1: there a missing ray fails
        if os.environ.get("UFN_REQUIRE_ROS", "") not in ("", "0"):
            pytest.fail("ray is not installed in this Python: run catkin_ws_setup.sh")
        pytest.skip("ray is not installed")
    ray.init(
        num_cpus=2,
        include_dashboard=False,
        log_to_driver=False,
        object_store_memory=80 * 1024**2,
        logging_level="WARNING",
    )
    yield ray
    ray.shutdown()


def _grid(path, cells, variables=None):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"workdir": ".", "vars": variables or {}, "cells": cells}))
    return path


def _serial(commands, cwd):
    """The cells' serial commands (console script, the same argv) in cwd; two at a time here,
    like the grid, to keep the test short."""
    cwd.mkdir(parents=True, exist_ok=True)
    bindir = os.path.dirname(sys.executable)  # the venv's console scripts
    procs = [
        subprocess.Popen([os.path.join(bindir, c[0]), *c[1:]], cwd=cwd, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True)
        for c in commands
    ]  # fmt: skip
    for p in procs:
        out, _ = p.communicate(timeout=300)
        assert p.returncode == 0, out


def _deterministic(summary):
    """summary.json without its wall-clock fields (NaN compares equal through JSON text)."""
    keep = ("algo", "sensors", "seed", "steps", "episodes", "updates", "final_eval")
    return json.dumps({k: summary[k] for k in keep}, sort_keys=True)


def test_grid_files_are_the_serial_scripts_commands():
    root = repo_root()
    enc = "runs/sacp_guide_s0/encoder.pt"
    cfg = "trainer/configs/baselines_guide.yaml"
    cells = load_grid(root / "sweeps/baselines.yaml")
    algos = ["sac", "td3", "ddpg", "ppo"]
    assert [c.name for c in cells] == [f"train/{a}_guide_s0" for a in algos]
    for c, algo in zip(cells, algos, strict=True):
        # scripts/train_baselines.sh: the same options in the same order, from the repo root
        out = f"runs/{algo}_guide_s0"
        assert c.argv == ["--algo", algo, "--config", cfg, "--seed", "0",
                          "--out", out, "--quiet", "--encoder", enc]  # fmt: skip
        assert c.workdir == str(root) and c.log == str(root / f"runs/{algo}_guide_s0.log")
        assert c.nice == 10 and c.num_cpus == 1
        has_enc = (root / enc).exists()
        assert ("--encoder" in c.argv_now("todo")) == has_enc  # only when it is there
        assert c.argv_now("resume")[-1] == "--resume"
    cells = load_grid(root / "sweeps/baselines.yaml", {"seeds": [1, 2], "algos": "sac"})
    assert [c.name for c in cells] == ["train/sac_guide_s1", "train/sac_guide_s2"]
    assert cells[1].argv[-1] == "runs/sacp_guide_s2/encoder.pt"  # the seed's own encoder

    cells = load_grid(root / "sweeps/protocol.yaml", {"method": "apf", "out": "results/p"})
    scen = ["mission_1", "mission_2", "mission_3", "generalization_1", "generalization_2"]
    for c, s in zip(cells, scen, strict=False):  # scripts/run_protocol.sh, one scenario a cell
        head = ["--methods", "apf", "--out", f"results/p/cells/{s}", "--seeds", "0", "1", "2"]
        assert c.argv == [*head, "--episodes", "100", "--scenarios", s, "--path", "in-process"]
        assert not c.after and not c.ros
    report = cells[-1]
    assert report.after == [f"protocol/{s}" for s in scen]
    assert report.argv == ["--report-only", "--merge", *[f"results/p/cells/{s}" for s in scen],
                           "--out", "results/p"]  # fmt: skip
    assert all(c.ros for c in load_grid(root / "sweeps/protocol.yaml", {"path": "ros"})[:5])


def test_grid_errors_name_the_problem(tmp_path):
    cell = {"name": "a", "kind": "train", "args": {"out": "x"}}
    with pytest.raises(ValueError, match="unknown keys"):
        load_grid(_grid(tmp_path / "g.yaml", [{**cell, "cpus": 2}]))
    with pytest.raises(ValueError, match="no --out"):
        load_grid(_grid(tmp_path / "g.yaml", [{"kind": "eval", "args": {"episodes": 2}}]))
    with pytest.raises(ValueError, match="must be unique"):
        load_grid(_grid(tmp_path / "g.yaml", [cell, cell]))
    with pytest.raises(ValueError, match="matches no cell"):
        load_grid(_grid(tmp_path / "g.yaml", [{**cell, "after": ["b"]}]))
    loop = [{**cell, "after": ["b"]}, {**cell, "name": "b", "after": ["a"]}]
    with pytest.raises(ValueError, match="cycle"):
        load_grid(_grid(tmp_path / "g.yaml", loop))
    with pytest.raises(ValueError, match="no variable 'seed'"):
        load_grid(_grid(tmp_path / "g.yaml", [cell]), {"seed": 1})


def test_two_cell_grid_equals_the_serial_commands_and_is_skipped_when_done(local_ray, tmp_path):
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(TINY)
    train = [
        "--config",
        str(cfg),
        "--sensors",
        "lidar",
        "--seed",
        "3",
        "--out",
        "runs/t",
        "--quiet",
    ]
    ev = ["--methods", "apf", "--scenarios", "mission_1", "--seeds", "1", "--episodes", "2",
          "--timing-decisions", "0", "--out", "results/apf"]  # fmt: skip
    grid = _grid(
        tmp_path / "sweep" / "grid.yaml",
        [{"name": "train", "kind": "train", "args": train}, {"name": "eval", "kind": "eval",
         "args": ev}],
    )  # fmt: skip
    results = run_sweep(load_grid(grid), progress=False)
    assert [r["status"] for r in results] == ["done", "done"], results
    # (whether both ran at once depends on the load: timed in docs/sweeps.md, not asserted)
    serial = tmp_path / "serial"
    _serial([["uav-fusion-train", *train], ["uav-fusion-eval", *ev]], serial)
    a, b = tmp_path / "sweep", serial
    for f in ("runs/t/eval.jsonl", "results/apf/episodes.jsonl", "results/apf/summary.csv"):
        assert (a / f).read_text() == (b / f).read_text(), f
    sa, sb = (json.loads((d / "runs/t/summary.json").read_text()) for d in (a, b))
    assert sa["steps"] == 160 and _deterministic(sa) == _deterministic(sb)
    for k, v in torch.load(a / "runs/t/actor.pt").items():  # the same weights, bit for bit
        assert torch.equal(v, torch.load(b / "runs/t/actor.pt")[k]), k
    assert "[train] done: sacp lidar seed 3" in (a / "runs/t.log").read_text()

    mtime = (a / "runs/t/summary.json").stat().st_mtime_ns
    again = run_sweep(load_grid(grid), progress=False)
    assert [r["status"] for r in again] == ["skipped", "skipped"]
    assert (a / "runs/t/summary.json").stat().st_mtime_ns == mtime


def test_short_training_resumes_then_its_export_runs_after_it(local_ray, tmp_path):
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(TINY)
    cells = [
        {"name": "train", "kind": "train", "args": {"config": str(cfg), "sensors": "lidar",
         "steps": "{steps}", "out": "runs/t", "quiet": True}},
        {"name": "export", "kind": "export", "after": ["train"], "args": {"run": "runs/t",
         "out": "models/t"}},
    ]  # fmt: skip
    grid = _grid(tmp_path / "grid.yaml", cells, {"steps": 160})
    # a run stopped at its checkpoint of step 80 (a killed cell, or a grid that asked for fewer)
    first = run_sweep(load_grid(grid, {"steps": 80})[:1], progress=False)
    assert first[0]["status"] == "done" and not first[0]["resumed"]
    assert json.loads((tmp_path / "runs/t/summary.json").read_text())["steps"] == 80
    results = run_sweep(load_grid(grid), progress=False)
    assert [r["status"] for r in results] == ["done"] * 2, results
    assert results[0]["resumed"]
    log = (tmp_path / "runs/t.log").read_text()
    assert "resumed from" in log and "at step 80" in log
    assert json.loads((tmp_path / "runs/t/summary.json").read_text())["steps"] == 160
    manifest = json.loads((tmp_path / "models/t/manifest.json").read_text())
    assert manifest["training"]["steps"] == 160  # exported after the training finished
    assert results[0]["end"] <= results[1]["start"]


def test_a_failed_cell_stops_only_the_cells_that_wait_for_it(local_ray, tmp_path, capsys):
    def ev(name, method, after=()):
        args = {"methods": method, "scenarios": "mission_1", "episodes": 1, "trajectories": 0,
                "timing_decisions": 0, "out": f"results/{name}"}  # fmt: skip
        return {"name": name, "kind": "eval", "args": args, "after": list(after)}

    cells = [ev("bad", "no/such/model"), ev("after_bad", "apf", ["bad"]), ev("good", "apf")]
    grid = _grid(tmp_path / "grid.yaml", cells)
    assert main([str(grid), "--no-progress"]) == 1
    text = capsys.readouterr().out
    assert "3 cells: 1 done, 0 skipped, 1 failed, 1 not run" in text
    assert (
        "FileNotFoundError" in text
        and "no/such/model" in (tmp_path / "results/bad.log").read_text()
    )
    assert (tmp_path / "results/good/timings.json").exists()
    assert not (tmp_path / "results/after_bad").exists()


@pytest.mark.skipif(
    shutil.which("roslaunch") is None and os.environ.get("UFN_REQUIRE_ROS") != "1",
    reason="needs the catkin workspace",
)
def test_ros_cells_hold_the_master_port_that_run_ros_uses(tmp_path, monkeypatch):
    assert shutil.which("roslaunch"), "roslaunch is not on PATH: source the catkin workspace"
    seen = {}

    def fake_popen(args, env=None, **_):
        seen.update(args=args, env=env)
        raise RuntimeError("stop before rosmaster starts")

    monkeypatch.setattr(harness.subprocess, "Popen", fake_popen)
    monkeypatch.setattr(harness.tempfile, "mkdtemp", lambda prefix: str(tmp_path / "ros_tmp"))
    with pytest.raises(RuntimeError, match="stop before"):
        harness.run_ros(harness.parse_method("apf"), "mission_1", 0, 1)
    port = ros_port()
    assert seen["args"][:2] == ["rosmaster", "--core"] and seen["args"][-1] == str(port)
    cell = load_grid(
        _grid(tmp_path / "g.yaml", [{"kind": "eval", "args": {"path": "ros", "out": "r"}}])
    )[0]
    env = ros_environment(cell, port)
    assert env["ROS_MASTER_URI"] == seen["env"]["ROS_MASTER_URI"]  # the harness's own choice
    assert env["ROS_LOG_DIR"].startswith(str(tmp_path / "r")) and cell.ros

    held, lock = hold_ros_port(tmp_path / "locks")
    assert held == port
    with pytest.raises(PortBusy, match="held by another"):  # a second cell with this port
        hold_ros_port(tmp_path / "locks")
    lock.close()
    with socket.socket() as s:  # anything else listening there (a master, a Ray worker)
        s.bind(("", port))
        s.listen()
        with pytest.raises(PortBusy, match="in use"):
            hold_ros_port(tmp_path / "locks")
    hold_ros_port(tmp_path / "locks")[1].close()
