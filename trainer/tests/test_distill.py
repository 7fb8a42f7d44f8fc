"""Distilling a model's depth CNN into a CompactDepthEncoder (uav_fusion_nav_trainer.distill):
the student learns the teacher's features, the written model directory keeps the teacher's actor,
and the C++ core loads and runs it."""

import json

import numpy as np
import pytest
import torch
import uav_fusion_nav_sim as sim

from uav_fusion_nav_trainer.distill import DistillConfig, distill_encoder
from uav_fusion_nav_trainer.evaluate import torchscript_policy
from uav_fusion_nav_trainer.harness import parse_method, sim_config_for
from uav_fusion_nav_trainer.networks import CompactDepthEncoder, DepthEncoder, conv_macs
from uav_fusion_nav_trainer.paths import repo_root

TEACHER = repo_root() / "models/sacp_fusion"


def test_conv_macs_counts_each_layer_by_hand():
    # the paper's CNN: conv1 32 x 33 x 32 outputs of 4 x 4 x 3 taps, conv2 64 x 17 x 16 of
    # 32 x 4 x 3, the residual block's two 64 x 8 x 8 of 64 x 3 x 3, the FC 4096 x 128
    paper = 32 * 33 * 32 * 48 + 64 * 17 * 16 * 384 + 2 * 64 * 64 * 64 * 9 + 4096 * 128
    assert conv_macs(DepthEncoder()) == paper == 13_549_568
    student = CompactDepthEncoder((16, 16))
    assert conv_macs(student) == 16 * 33 * 32 * 48 + 16 * 17 * 16 * 192 + 1024 * 128
    assert student(torch.rand(3, 4, 64, 64)).shape == (3, 128)
    with pytest.raises(ValueError, match="channels"):
        CompactDepthEncoder((0, 16))


def test_invalid_settings_are_named():
    with pytest.raises(ValueError, match="policy_fraction"):
        DistillConfig(policy_fraction=1.5).validate()
    with pytest.raises(ValueError, match="samples"):
        DistillConfig(samples=3).validate()


def test_distilled_model_learns_the_teachers_features_and_keeps_its_actor(tmp_path):
    out = tmp_path / "student"
    cfg = DistillConfig(samples=480, iterations=150, batch_size=64, num_envs=4, threads=1)
    record = distill_encoder(TEACHER, out, cfg, show_progress=False)
    m = record["metrics"]
    # the held-out features are standardised (variance near 1 per unit): a student that had not
    # learned them would leave an R^2 near 0 or below
    assert m["held_out_stacks"] == 48 and m["feature_r2"] > 0.3
    assert 0 < m["feature_mse"] < 0.7
    assert record["macs"] < record["teacher_macs"] / 5
    teacher_manifest = json.loads((TEACHER / "manifest.json").read_text())
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["model_id"] != teacher_manifest["model_id"]
    assert manifest["depth_encoder"]["distilled_from"] == teacher_manifest["model_id"]
    assert manifest["observation"] == teacher_manifest["observation"]
    assert (out / "actor.pt").read_bytes() == (TEACHER / "actor.pt").read_bytes()
    # the exported student computes what the training saw; the teacher's file differs from it
    x = torch.rand(2, 4, 64, 64)
    with torch.no_grad():
        s = torch.jit.load(str(out / "depth_encoder.pt"))(x)
        t = torch.jit.load(str(TEACHER / "depth_encoder.pt"))(x)
    assert s.shape == t.shape == (2, 128) and not torch.allclose(s, t, atol=1e-3)
    # the C++ core (the nodelets' and the harness's Decider) loads and flies it
    cfg_path = sim_config_for(parse_method(str(out)), None)
    decider = sim.Decider("policy", sim.load_sim_config(cfg_path), model_dir=str(out))
    rng = np.random.default_rng(0)
    obs = {
        "lidar": rng.uniform(0, 1, (1, 128)).astype(np.float32),
        "depth": rng.uniform(0, 1, (1, 4, 64, 64)).astype(np.float32),
        "state": rng.uniform(-1, 1, (1, 5)).astype(np.float32),
    }
    a = np.asarray(decider.act(obs["lidar"], obs["state"], obs["depth"]))
    assert a.shape == (1, 2) and np.isfinite(a).all() and (np.abs(a) <= 1).all()
    # and decides as the Python harness's batch policy of the same files does
    np.testing.assert_allclose(a, torchscript_policy(out)(obs), atol=1e-4)


def test_a_model_without_a_depth_camera_is_refused(tmp_path):
    lidar_only = tmp_path / "lidar_only"
    lidar_only.mkdir()
    manifest = json.loads((TEACHER / "manifest.json").read_text())
    manifest["sensors"] = "lidar"
    (lidar_only / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(ValueError, match="fusion model"):
        distill_encoder(lidar_only, tmp_path / "out", DistillConfig(), show_progress=False)
    with pytest.raises(ValueError, match="teacher's own"):
        distill_encoder(TEACHER, TEACHER, DistillConfig(), show_progress=False)


def test_the_shipped_compact_model_is_the_shipped_actor_with_a_faithful_student():
    compact = repo_root() / "models/sacp_fusion_compact"
    manifest = json.loads((compact / "manifest.json").read_text())
    teacher_manifest = json.loads((TEACHER / "manifest.json").read_text())
    assert manifest["depth_encoder"]["distilled_from"] == teacher_manifest["model_id"]
    assert (compact / "actor.pt").read_bytes() == (TEACHER / "actor.pt").read_bytes()
    # on fresh depth stacks of the training scenario (not the distillation's: another seed) the
    # student reproduces the teacher's standardised features
    from uav_fusion_nav_trainer.encoder_pretrain import collect_depth

    x = torch.from_numpy(collect_depth(128, 99, 8, "training_broad").astype(np.float32) / 255.0)
    with torch.no_grad():
        t = torch.jit.load(str(TEACHER / "depth_encoder.pt"))(x)
        s = torch.jit.load(str(compact / "depth_encoder.pt"))(x)
    r2 = 1.0 - float(((s - t) ** 2).sum() / ((t - t.mean(0)) ** 2).sum())
    assert r2 > 0.9, r2
