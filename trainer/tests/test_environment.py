"""The trainer runs on Debian's torch (the one whose TorchScript Debian's LibTorch loads)."""

import sys

import torch

import uav_fusion_nav_trainer


def test_runs_on_debian_python_and_torch():
    info = uav_fusion_nav_trainer.torch_info()
    assert info["version"].startswith("1.13"), info
    assert info["path"].startswith("/usr/lib/python3/dist-packages/torch"), info
    assert sys.version_info[:2] == (3, 11)


def test_torchscript_round_trip(tmp_path):
    net = torch.nn.Sequential(torch.nn.Linear(5, 8), torch.nn.ReLU(), torch.nn.Linear(8, 2))
    x = torch.randn(3, 5)
    path = tmp_path / "net.pt"
    torch.jit.script(net).save(str(path))
    loaded = torch.jit.load(str(path))
    assert torch.allclose(loaded(x), net(x))
