"""``uav-fusion-export``: a trained run -> TorchScript models + manifest that the nodelets load.

    uav-fusion-export --run runs/sacp_s0 --out models/sacp_fusion

Writes ``actor.pt`` (``forward(lidar [B,K*128], depth_features [B,128], state [B,5]) -> action
[B,2]`` in [-1, 1]; K is the run's ``observation.lidar_frames``, the K latest scans oldest first;
``clamp(g tanh(mean), -1, 1)`` with the run's ``agent.action_gain`` g, 1 if absent; scale by
``action_scaling``), ``depth_encoder.pt`` (``forward(depth [B,4,64,64]) -> [B,128]``
standardised features, the encoder's ``feature_mean``/``feature_std`` baked in, for fusion and
depth-only models) and ``manifest.json``: model kind,
inputs and outputs with shapes, the observation layout and normalisation ranges and the action
scaling (written by the C++ core from the run's own sim.yaml, overrides applied: the sections the
nodelets read back), versions and the hash of the training config.
Each file is scripted, frozen, saved, loaded back and compared with the eager module before the
export counts as done.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from pathlib import Path
from typing import Any

import torch

from .networks import (
    EXPORTED_METHODS,
    FEATURE_DIM,
    Actor,
    DepthEncoder,
    DeterministicActor,
    ExportableActor,
    ExportableDepthEncoder,
    PPOActor,
    require_memory_support,
    to_torchscript,
)
from .paths import default_sim_config
from .records import strict_json
from .runlog import validation_success

__all__ = ["MANIFEST_VERSION", "export_models", "main", "upgrade_actor"]

MANIFEST_VERSION = 1


def _check_roundtrip(
    module: torch.nn.Module, path: Path, inputs: tuple[torch.Tensor, ...]
) -> float:
    """Saves the frozen TorchScript of ``module`` to ``path``, reloads it, returns max |diff|."""
    scripted = to_torchscript(module, freeze=True)
    scripted.save(str(path))
    loaded = torch.jit.load(str(path))
    with torch.no_grad():
        out = loaded(*inputs)
        diff = (out - module.eval()(*inputs)).abs().max().item()
        if hasattr(loaded, "act_on_lidar_features"):  # an actor's split of forward: the same
            lidar, *rest = inputs
            split = loaded.act_on_lidar_features(loaded.lidar_features(lidar), *rest)
            if not torch.equal(split, out):
                raise RuntimeError(f"{path}: lidar_features + act_on_lidar_features != forward")
    if not diff <= 1e-5:
        raise RuntimeError(f"{path}: TorchScript output differs from eager by {diff}")
    return float(diff)


def manifest_sections(sim_config: Path) -> dict[str, Any]:
    """The manifest's ``observation`` and ``action_scaling`` sections for a run trained on
    ``sim_config``: written by the C++ core (``ModelManifest::sectionsJson``) from the config as
    the C++ parser reads it (defaults and validation included), i.e. what the nodelets' manifest
    reader reads back."""
    import uav_fusion_nav_sim as sim

    return json.loads(sim.load_sim_config(str(sim_config)).manifest_sections())


def _actor_state(run: Path, from_checkpoint: bool, best: bool = False) -> dict[str, Any]:
    """The final actor (``actor.pt``), the best by validation (``actor_best.pt``) or, mid-training,
    the latest checkpoint's."""
    if best:
        if not (run / "actor_best.pt").exists():
            raise FileNotFoundError(
                f"{run / 'actor_best.pt'}: the run has no validation-best actor"
            )
        return torch.load(run / "actor_best.pt")
    if from_checkpoint or not (run / "actor.pt").exists():
        import pickle

        with (run / "checkpoint.pkl").open("rb") as f:
            ck = pickle.load(f)
        agent = ck["learner"]["agent"] if "learner" in ck else ck["agent"]  # older format
        return agent["actor"]
    return torch.load(run / "actor.pt")


def _build_actor(cfg: dict[str, Any], lidar_frames: int, state_dim: int) -> torch.nn.Module:
    """The run's actor network (untrained) from its config.json: TD3 and DDPG have a
    deterministic actor; SAC-P, SAC and PPO the squashed Gaussian (with SAC-P's action gain;
    runs from before it, and PPO, have none: gain 1, plain tanh)."""
    sensors = cfg["sensors"]
    agent_cfg = cfg.get("agent", cfg.get("sac"))
    hidden = tuple(agent_cfg["hidden"])
    lidar = {
        "lidar_proximity": float(agent_cfg.get("lidar_proximity", 0.0)),
        "lidar_clearance": float(agent_cfg.get("lidar_clearance", 0.0)),
    }
    if cfg["algo"] in ("td3", "ddpg"):
        return DeterministicActor(sensors, depth_features=True, hidden=hidden, **lidar)
    if cfg["algo"] == "ppo":  # its log-std is one vector (no head); the same tanh(mean) export
        return PPOActor(sensors, True, hidden=hidden, state_dim=state_dim, **lidar)
    return Actor(
        sensors,
        depth_features=True,
        hidden=hidden,
        action_gain=float(agent_cfg.get("action_gain", 1.0)),
        **lidar,
        forward_only=bool(agent_cfg.get("forward_only", False)),
        lidar_frames=lidar_frames,
        state_dim=state_dim,
    )


def export_models(
    run: Path,
    out: Path,
    sim_config: Path | None = None,
    from_checkpoint: bool = False,
    best: bool = False,
) -> dict[str, Any]:
    """Exports the run's actor (``best``: the model-selection one, ``actor_best.pt``) and depth
    encoder into ``out``; returns the manifest."""
    run, out = Path(run), Path(out)
    cfg_text = (run / "config.json").read_text()
    cfg = json.loads(cfg_text)
    sensors = cfg["sensors"]
    # The run's own simulator config (overrides applied) unless one is given: its observation is
    # the one the model was trained on (the LiDAR history's frames included).
    if sim_config is None:
        sim_config = run / "sim.yaml" if (run / "sim.yaml").exists() else default_sim_config()
    sections = manifest_sections(sim_config)
    lidar_frames = int(sections["observation"]["lidar_frames"])
    state_dim = int(sections["observation"]["state"]["shape"][0])  # 5 + 2 per track lag
    require_memory_support(cfg["algo"], lidar_frames, state_dim, f"{run}: ")
    actor = _build_actor(cfg, lidar_frames, state_dim)
    actor.load_state_dict(_actor_state(run, from_checkpoint, best))
    out.mkdir(parents=True, exist_ok=True)
    bins = sections["observation"]["lidar"]["shape"][0]  # lidar_frames x bins of a scan
    depth_shape = sections["observation"]["depth"]["shape"]
    b = 2
    lidar, feats = torch.rand(b, bins), torch.rand(b, FEATURE_DIM)
    state = torch.rand(b, state_dim)
    files: dict[str, str] = {}
    diffs: dict[str, float] = {}
    diffs["actor"] = _check_roundtrip(
        ExportableActor(actor, "depth_features"), out / "actor.pt", (lidar, feats, state)
    )
    files["actor"] = "actor.pt"
    if sensors in ("fusion", "depth"):
        enc = DepthEncoder()
        enc.load_state_dict(torch.load(run / "encoder.pt"))
        diffs["depth_encoder"] = _check_roundtrip(
            ExportableDepthEncoder(enc), out / "depth_encoder.pt", (torch.rand(b, *depth_shape),)
        )
        files["depth_encoder"] = "depth_encoder.pt"
    summary = (
        json.loads((run / "summary.json").read_text()) if (run / "summary.json").exists() else {}
    )
    config_hash = hashlib.sha256(cfg_text.encode()).hexdigest()[:16]
    manifest = {
        "manifest_version": MANIFEST_VERSION,
        "model_id": f"{cfg['algo']}_{sensors}_s{cfg['seed']}_{config_hash}",
        "kind": f"{cfg['algo']}_actor",
        "algo": cfg["algo"],
        "sensors": sensors,
        "files": files,
        "inputs": {
            "actor": [
                {"name": "lidar", "shape": [-1, bins]},
                {"name": "depth_features", "shape": [-1, FEATURE_DIM]},
                {"name": "state", "shape": [-1, state_dim]},
            ],
            "depth_encoder": [{"name": "depth", "shape": [-1, *depth_shape]}],
        },
        "outputs": {
            "actor": {"name": "action", "shape": [-1, 2], "range": [-1.0, 1.0]},
            "depth_encoder": {"name": "depth_features", "shape": [-1, FEATURE_DIM]},
        },
        "unused_inputs": {"fusion": [], "depth": ["lidar"], "lidar": ["depth_features"]}[sensors],
        **sections,  # observation, action_scaling
        "training": {
            "config_sha256_16": config_hash,
            "seed": cfg["seed"],
            "steps": summary.get("steps"),
            "final_eval": summary.get("final_eval"),
            "wall_s": summary.get("wall_s"),
        },
        "torch_version": torch.__version__,
        "exported_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "roundtrip_max_abs_diff": diffs,
    }
    if best:  # which actor this is: the last evaluation that wrote actor_best.pt
        evals = [json.loads(x) for x in (run / "eval.jsonl").read_text().splitlines()]
        selected = [e for e in evals if e.get("selected")]
        # runs from before session 11 (no "selected" field) kept the argmax, latest on ties
        pick = selected[-1] if selected else max(reversed(evals), key=_legacy_score)
        manifest["training"]["actor"] = {
            "file": "actor_best.pt",
            "step": pick["step"],
            "validation_SR": {k: m["SR"] for k, m in pick["validation"].items()},
        }
    (out / "manifest.json").write_text(strict_json(manifest, indent=2) + "\n")
    return manifest


def upgrade_actor(model_dir: Path, run: Path, checks: int = 4096, seed: int = 0) -> dict[str, Any]:
    """Re-saves an exported model's ``actor.pt`` in the current export graph (forward and its
    split, ``lidar_features`` + ``act_on_lidar_features``, which the C++ decision runs as the
    inputs come), the weights read from the file itself and the architecture (LiDAR channels,
    action gain) from ``run``'s config.json. Writes nothing unless the new file's actions equal
    the old file's bit for bit on ``checks`` random inputs, as saved and as LibTorch runs it
    (``optimize_for_inference``, batch 1 and batched): the proof that the config was the
    model's. The manifest keeps its ``model_id`` (the same policy) and records the upgrade under
    ``actor_upgrade``. Returns the manifest; an actor that already has the split is left as it
    is."""
    model_dir, run = Path(model_dir), Path(run)
    manifest = json.loads((model_dir / "manifest.json").read_text())
    path = model_dir / manifest["files"]["actor"]
    old = torch.jit.load(str(path))
    if hasattr(old, "act_on_lidar_features"):
        return manifest
    cfg_text = (run / "config.json").read_text()
    obs = manifest["observation"]
    state_dim = int(obs["state"]["shape"][0])
    module = ExportableActor(
        _build_actor(json.loads(cfg_text), int(obs["lidar_frames"]), state_dim), "depth_features"
    )
    # the frozen graph's linear layers, in forward's order: the LiDAR branch, state, head
    saved = [
        (n.inputsAt(1).node().t("value"), n.inputsAt(2).node().t("value"))
        for n in old.graph.nodes()
        if n.kind() == "aten::linear"
    ]
    layers = [
        m
        for part in (module.lidar, module.state, module.head)
        if part is not None
        for m in part.modules()
        if isinstance(m, torch.nn.Linear)
    ]
    shapes = [tuple(w.shape) for w, _ in saved]
    if shapes != [tuple(m.weight.shape) for m in layers]:
        raise ValueError(
            f"{path}: its linear layers {shapes} are not those of {run}'s actor "
            f"{[tuple(m.weight.shape) for m in layers]}"
        )
    with torch.no_grad():
        for m, (w, b) in zip(layers, saved, strict=True):
            m.weight.copy_(w)
            m.bias.copy_(b)
    g = torch.Generator().manual_seed(seed)
    lidar = torch.rand(checks, int(obs["lidar"]["shape"][0]), generator=g)
    lidar[torch.rand(lidar.shape, generator=g) < 0.2] = 1.0  # no return
    inputs = (
        lidar,
        torch.randn(checks, FEATURE_DIM, generator=g),
        torch.rand(checks, state_dim, generator=g) * 2.0 - 1.0,
    )
    tmp = path.with_suffix(".pt.new")
    try:
        _check_roundtrip(module, tmp, inputs)
        new = torch.jit.load(str(tmp))
        methods = [m for m in EXPORTED_METHODS if hasattr(new, m)]
        runs = {
            "as saved": (old, new),
            "optimised": (
                torch.jit.optimize_for_inference(torch.jit.load(str(path))),
                torch.jit.optimize_for_inference(torch.jit.load(str(tmp)), other_methods=methods),
            ),
        }
        with torch.no_grad():
            for how, (a, b) in runs.items():
                for rows in (slice(None), *(slice(i, i + 1) for i in range(min(checks, 256)))):
                    x = tuple(t[rows] for t in inputs)
                    if not torch.equal(a(*x), b(*x)):
                        raise RuntimeError(
                            f"{path}: the upgraded actor's actions differ from the saved one's "
                            f"({how}, rows {rows}); nothing written"
                        )
        old_sha = hashlib.sha256(path.read_bytes()).hexdigest()
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)
    manifest["actor_upgrade"] = {
        "methods": methods,
        "from_sha256": old_sha,
        "checked_inputs": checks,  # actions equal bit for bit on each, or nothing was written
        "torch_version": torch.__version__,
        "upgraded_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    (model_dir / "manifest.json").write_text(strict_json(manifest, indent=2) + "\n")
    return manifest


def _legacy_score(e: dict) -> float:
    return validation_success(e["train"], e["validation"])


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``uav-fusion-export``."""
    p = argparse.ArgumentParser(prog="uav-fusion-export", description=__doc__.split("\n")[0])
    p.add_argument("--run", type=Path, required=True, help="run directory of uav-fusion-train")
    p.add_argument("--out", type=Path, required=True, help="model directory to write")
    p.add_argument(
        "--sim-config",
        type=Path,
        default=None,
        help="sim config the model was trained on (default: the run's sim.yaml)",
    )
    p.add_argument(
        "--from-checkpoint",
        action="store_true",
        help="export the latest checkpoint's actor (a run still training)",
    )
    p.add_argument(
        "--best",
        action="store_true",
        help="export actor_best.pt (model selection on train.validation: the latest evaluation "
        "within one standard error of the best) instead of actor.pt",
    )
    p.add_argument(
        "--upgrade",
        action="store_true",
        help="--out is an exported model: re-save its actor.pt in this version's graph (with the "
        "LiDAR branch as a method of its own, which the C++ decision runs ahead of the depth "
        "features), weights from the file, architecture from --run's config.json; written only "
        "if its actions are bit for bit the old file's",
    )
    args = p.parse_args(argv)
    if args.upgrade:
        m = upgrade_actor(args.out, args.run)
        how = "upgraded" if "actor_upgrade" in m else "already has its LiDAR branch as a method"
        print(f"[export] {m['model_id']}: {args.out / m['files']['actor']} {how}")
        return 0
    m = export_models(args.run, args.out, args.sim_config, args.from_checkpoint, args.best)
    print(
        f"[export] {m['model_id']} -> {args.out} ({', '.join(m['files'].values())}, manifest.json)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
