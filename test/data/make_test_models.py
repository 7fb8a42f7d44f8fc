#!/usr/bin/python3
"""Builds small exported models for the C++ tests, through the trainer's real export path.

Usage: make_test_models.py OUT_DIR   (run by CMake with the trainer venv's Python)

For each of fusion and lidar: an untrained Actor (hidden 16 x 16) and, for fusion, an untrained
DepthEncoder, saved like a uav-fusion-train run and exported with uav-fusion-export's
export_models. Also writes reference.json: random inputs and the Python actor's deterministic
action for them, so the C++ side can check that LibTorch reproduces Python. lidar_history is a
fusion model on three LiDAR frames (the run's sim.yaml: config/sim.yaml with
observation.lidar_frames 3), LiDAR input [1, 384]. fusion_unsplit is the fusion model with its
actor saved as exports were before the actor's LiDAR branch became a method of its own (forward
alone): the C++ policy's fallback, and the input of `uav-fusion-export --upgrade`.
"""

import json
import shutil
import sys
from pathlib import Path

import torch
import yaml

from uav_fusion_nav_trainer.export import export_models
from uav_fusion_nav_trainer.networks import Actor, DepthEncoder, ExportableActor


def make(
    out: Path, sensors: str, seed: int, name: str | None = None, lidar_frames: int = 1
) -> Actor:
    name = name or sensors
    torch.manual_seed(seed)
    run = out / f"run_{name}"
    run.mkdir(parents=True, exist_ok=True)
    cfg = {"algo": "sacp", "sensors": sensors, "seed": seed, "sac": {"hidden": [16, 16]}}
    (run / "config.json").write_text(json.dumps(cfg))
    if lidar_frames != 1:  # as a run with sim_overrides: {observation: {lidar_frames: K}}
        sim = yaml.safe_load((Path(__file__).resolve().parents[2] / "config/sim.yaml").read_text())
        sim["observation"]["lidar_frames"] = lidar_frames
        (run / "sim.yaml").write_text(yaml.safe_dump(sim))
    actor = Actor(sensors, depth_features=True, hidden=(16, 16), lidar_frames=lidar_frames)
    torch.save(actor.state_dict(), run / "actor.pt")
    enc = DepthEncoder()
    torch.save(enc.state_dict(), run / "encoder.pt")
    export_models(run, out / name)
    g = torch.Generator().manual_seed(seed + 1)
    lidar, depth, state = (
        torch.rand(1, lidar_frames * 128, generator=g),
        torch.rand(1, 4, 64, 64, generator=g),
        torch.rand(1, 5, generator=g),
    )
    with torch.no_grad():
        feats = enc(depth)
        obs = {"lidar": lidar, "depth_features": feats, "state": state}
        action = actor.deterministic(obs)
    ref = {
        "lidar": lidar.flatten().tolist(),
        "depth": depth.flatten().tolist(),
        "depth_features": feats.flatten().tolist(),
        "state": state.flatten().tolist(),
        "action": action.flatten().tolist(),
    }
    (out / name / "reference.json").write_text(json.dumps(ref))
    return actor


def make_unsplit(out: Path, actor: Actor) -> None:
    """out/fusion_unsplit: out/fusion with the actor frozen as forward alone."""
    shutil.copytree(out / "fusion", out / "fusion_unsplit", dirs_exist_ok=True)
    scripted = torch.jit.script(ExportableActor(actor, "depth_features").eval())
    torch.jit.freeze(scripted).save(str(out / "fusion_unsplit" / "actor.pt"))


def main() -> int:
    out = Path(sys.argv[1])
    make_unsplit(out, make(out, "fusion", 11))
    make(out, "lidar", 12)
    make(out, "fusion", 13, name="lidar_history", lidar_frames=3)
    (out / "stamp").write_text("ok\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
