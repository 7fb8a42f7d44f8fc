"""Networks of paper section 3.3: shapes, squashed-Gaussian log-prob and action gain, depth-feature
standardisation, TorchScript export."""

import math
import warnings

import pytest
import torch
from torch.distributions import (
    AffineTransform,
    Normal,
    TanhTransform,
    TransformedDistribution,
)

from uav_fusion_nav_trainer.networks import (
    LOG_STD_MAX,
    LOG_STD_MIN,
    SENSORS,
    Actor,
    Critic,
    DepthEncoder,
    DeterministicActor,
    ExportableActor,
    ExportableDepthEncoder,
    FusionEncoder,
    count_parameters,
    squash_action,
    tanh_gaussian_log_prob,
    to_torchscript,
)

torch.set_num_threads(1)


def make_obs(batch: int = 3, depth_features: bool = False, seed: int = 0) -> dict:
    g = torch.Generator().manual_seed(seed)
    obs = {
        "lidar": torch.rand(batch, 128, generator=g),
        "state": torch.rand(batch, 5, generator=g) * 2 - 1,
    }
    if depth_features:
        obs["depth_features"] = torch.rand(batch, 128, generator=g)
    else:
        obs["depth"] = torch.rand(batch, 4, 64, 64, generator=g)
    return obs


def test_depth_encoder_feature_maps_and_fc_size():
    enc = DepthEncoder()
    x = torch.rand(2, 4, 64, 64)
    a = torch.relu(enc.conv1(x))
    assert a.shape == (2, 32, 33, 32)
    b = torch.relu(enc.conv2(a))
    assert b.shape == (2, 64, 17, 16)
    c = enc.res(enc.pool(b))
    assert c.shape == (2, 64, 8, 8)
    assert enc.fc.in_features == enc.flat_dim == 64 * 8 * 8
    y = enc(x)
    assert y.shape == (2, 128)
    # linear output (no final ReLU); default buffers (mean 0, std 1) leave it unchanged, bit for bit
    assert torch.equal(y, enc.fc(torch.flatten(c, 1)))
    assert torch.equal(y, enc.raw_features(x))
    assert bool((y < 0).any()) and bool((y > 0).any())
    # the residual block adds its input back: zero convs make it relu(x)
    blk = enc.res
    for conv in (blk.conv1, blk.conv2):
        torch.nn.init.zeros_(conv.weight)
        torch.nn.init.zeros_(conv.bias)
    z = torch.randn(1, 64, 8, 8)
    assert torch.equal(blk(z), torch.relu(z))


@pytest.mark.parametrize("depth_features", [False, True])
@pytest.mark.parametrize("sensors", SENSORS)
def test_shapes_for_each_sensor_option(sensors, depth_features):
    torch.manual_seed(0)
    obs = make_obs(3, depth_features)
    enc = FusionEncoder(sensors, depth_features)
    expected_dim = {"fusion": 384, "depth": 256, "lidar": 256, "state": 128}[sensors]
    assert enc.out_dim == expected_dim
    assert enc(obs).shape == (3, expected_dim)
    actor = Actor(sensors, depth_features)
    action, log_prob, mean_action = actor(obs)
    assert action.shape == (3, 2) and log_prob.shape == (3,) and mean_action.shape == (3, 2)
    assert bool((action.abs() <= 1).all())
    critic = Critic(sensors, depth_features)
    q1, q2 = critic(obs, action)
    assert q1.shape == (3,) and q2.shape == (3,)
    assert torch.allclose(critic.q1(obs, action), q1)
    det = DeterministicActor(sensors, depth_features)
    assert det(obs).shape == (3, 2)


def test_branch_order_is_lidar_depth_state_and_ablation_ignores_dropped_inputs():
    torch.manual_seed(0)
    enc = FusionEncoder("fusion", depth_features=True)
    obs = make_obs(2, depth_features=True)
    out = enc(obs)
    assert torch.equal(out[:, :128], enc.lidar(obs["lidar"]))
    assert torch.equal(out[:, 128:256], obs["depth_features"])  # identity branch
    assert torch.equal(out[:, 256:], enc.state(obs["state"]))
    assert enc.input_keys == ["lidar", "depth_features", "state"]
    lidar_only = FusionEncoder("lidar")
    assert lidar_only.depth is None and lidar_only.input_keys == ["lidar", "state"]
    out = lidar_only({"lidar": obs["lidar"], "state": obs["state"]})  # no depth key needed
    assert out.shape == (2, 256)
    depth_only = FusionEncoder("depth")
    assert depth_only.lidar is None and depth_only.input_keys == ["depth", "state"]
    with pytest.raises(ValueError):
        FusionEncoder("camera")


def test_each_actor_and_critic_owns_its_encoder():
    actor, critic = Actor(), Critic()
    actor_params = {id(p) for p in actor.parameters()}
    assert not actor_params & {id(p) for p in critic.parameters()}
    # the twin heads share the critic's one encoder
    assert critic.encoder.out_dim + 2 == critic.q1_head[0].in_features


def test_log_prob_matches_torch_transformed_distribution():
    torch.manual_seed(1)
    actor = Actor("fusion", depth_features=True).double()
    obs = {k: v.double() for k, v in make_obs(64, depth_features=True).items()}
    with torch.no_grad():
        torch.manual_seed(2)
        action, log_prob, _ = actor(obs)
        mean, log_std = actor.dist_params(obs)
        torch.manual_seed(2)  # same noise again: reconstruct u
        u = mean + log_std.exp() * torch.randn_like(mean)
    assert torch.allclose(action, torch.tanh(u))
    ref = TransformedDistribution(Normal(mean, log_std.exp()), TanhTransform(cache_size=1))
    ref_lp = ref.log_prob(torch.tanh(u)).sum(-1)
    assert torch.allclose(log_prob, ref_lp, atol=1e-6)
    # and a naive (overflow-prone) formula, away from saturation
    naive = Normal(mean, log_std.exp()).log_prob(u).sum(-1) - torch.log(1 - action**2).sum(-1)
    ok = action.abs().max(dim=1).values < 0.999
    assert bool(ok.any())
    assert torch.allclose(log_prob[ok], naive[ok], atol=1e-8)


def test_log_prob_is_a_density_on_the_square():
    # integrate exp(log pi(a)) over [-1, 1]^2 with the midpoint rule in u = atanh(a) space
    mean = torch.tensor([[0.3, -0.6]], dtype=torch.float64)
    log_std = torch.tensor([[math.log(0.5), math.log(0.8)]], dtype=torch.float64)
    n = 800
    edges = torch.linspace(-0.9999, 0.9999, n + 1, dtype=torch.float64)
    a = 0.5 * (edges[1:] + edges[:-1])
    da = edges[1:] - edges[:-1]
    aa, bb = torch.meshgrid(a, a, indexing="ij")
    act = torch.stack([aa.reshape(-1), bb.reshape(-1)], dim=1)
    lp = tanh_gaussian_log_prob(torch.atanh(act), mean, log_std)
    mass = (lp.exp().reshape(n, n) * da[:, None] * da[None, :]).sum()
    assert abs(float(mass) - 1.0) < 2e-3
    # a wrong correction (e.g. dropping it) would not integrate to 1
    gauss_only = torch.distributions.Normal(mean, log_std.exp()).log_prob(torch.atanh(act)).sum(-1)
    wrong = (gauss_only.exp().reshape(n, n) * da[:, None] * da[None, :]).sum()
    assert abs(float(wrong) - 1.0) > 0.1


def test_log_prob_is_finite_at_saturation():
    u = torch.tensor([[30.0, -40.0]])
    lp = tanh_gaussian_log_prob(u, torch.zeros(1, 2), torch.zeros(1, 2))
    assert torch.isfinite(lp).all()


def test_deterministic_action_is_tanh_mean_and_log_std_is_clamped():
    torch.manual_seed(3)
    actor = Actor()
    obs = make_obs(4)
    with torch.no_grad():
        _, _, mean_action = actor(obs)
        mean, _ = actor.dist_params(obs)
        det = actor.deterministic(obs)
    assert torch.allclose(det, torch.tanh(mean))
    assert torch.allclose(det, mean_action)
    with torch.no_grad():
        actor.log_std_head.bias.fill_(100.0)
        assert torch.all(actor.dist_params(obs)[1] == LOG_STD_MAX)
        actor.log_std_head.bias.fill_(-100.0)
        assert torch.all(actor.dist_params(obs)[1] == LOG_STD_MIN)
        a, _, m = actor(obs)  # std = e^-20: the sample is the mean action
    assert torch.allclose(a, m, atol=1e-6)


def test_gradients_reach_every_parameter():
    torch.manual_seed(4)
    actor, critic = Actor(), Critic()
    obs = make_obs(5)
    action, log_prob, _ = actor(obs)
    q1, q2 = critic(obs, action)
    (log_prob - q1 - q2).mean().backward()  # min() would route each sample to one head
    for name, p in list(actor.named_parameters()) + list(critic.named_parameters()):
        assert p.grad is not None and bool(p.grad.abs().sum() > 0), name


@pytest.mark.parametrize("sensors", SENSORS)
def test_training_modules_compile_with_torchscript(sensors):
    torch.manual_seed(5)
    obs = make_obs(2)
    for module in (Actor(sensors), DeterministicActor(sensors), Critic(sensors)):
        scripted = torch.jit.script(module)
        if isinstance(module, Critic):
            act = torch.rand(2, 2) * 2 - 1
            for got, want in zip(scripted(obs, act), module(obs, act), strict=True):
                assert torch.allclose(got, want, atol=1e-6)
        elif isinstance(module, Actor):
            assert torch.allclose(scripted.deterministic(obs), module.deterministic(obs))
        else:
            assert torch.allclose(scripted(obs), module(obs), atol=1e-6)


@pytest.mark.parametrize(
    ("cls", "sensors", "depth_features", "depth_input"),
    [
        (Actor, "fusion", False, "depth"),
        (Actor, "fusion", False, "depth_features"),  # the CNN goes to ExportableDepthEncoder
        (Actor, "fusion", True, "depth_features"),
        (Actor, "depth", False, "depth"),
        (Actor, "lidar", False, "depth"),
        (DeterministicActor, "fusion", True, "depth_features"),
    ],
)
def test_export_round_trip(tmp_path, cls, sensors, depth_features, depth_input):
    torch.manual_seed(6)
    actor = cls(sensors, depth_features).eval()
    obs = make_obs(3, depth_features)
    exported = ExportableActor(actor, depth_input=depth_input)
    depth_arg = obs.get("depth_features", obs.get("depth"))
    if depth_input == "depth_features" and not depth_features:
        depth_arg = actor.encoder.depth(obs["depth"]).detach()  # features from its own CNN
    args = (obs["lidar"], depth_arg, obs["state"])
    with torch.no_grad():
        want = actor.deterministic(obs)
        assert torch.allclose(exported(*args), want, atol=1e-6)
        path = tmp_path / "actor.pt"
        to_torchscript(exported, freeze=True).save(str(path))
        loaded = torch.jit.load(str(path))
        got = loaded(*args)
    assert got.shape == (3, 2) and bool((got.abs() <= 1).all())
    assert torch.allclose(got, want, atol=1e-5)
    # an export is a snapshot: training the actor afterwards does not change it
    with torch.no_grad():
        for p in actor.parameters():
            p.add_(0.1)
        assert not torch.allclose(actor.deterministic(obs), want, atol=1e-4)
        assert torch.allclose(exported(*args), got, atol=1e-5)


def test_depth_encoder_export_round_trip_and_optimize_after_load(tmp_path):
    torch.manual_seed(7)
    actor = Actor("fusion").eval()
    depth = torch.rand(2, 4, 64, 64)
    enc = ExportableDepthEncoder(actor.encoder.depth)
    with torch.no_grad():
        want = actor.encoder.depth(depth)
        for freeze in (False, True):
            path = tmp_path / f"enc_freeze_{freeze}.pt"
            to_torchscript(enc, freeze=freeze).save(str(path))
            loaded = torch.jit.load(str(path))
            assert torch.allclose(loaded(depth), want, atol=1e-5)
        # the deployment path: load the frozen file, then optimize_for_inference (MKLDNN)
        optimized = torch.jit.optimize_for_inference(loaded)
        got = optimized(depth)
        assert got.shape == (2, 128)
        assert torch.allclose(got, want, atol=1e-4)
        assert torch.allclose(to_torchscript(enc, optimize=True)(depth), want, atol=1e-4)
    # the CNN + features-actor pair reproduces the end-to-end actor
    head = ExportableActor(actor, depth_input="depth_features")
    obs = make_obs(2)
    obs["depth"] = depth
    with torch.no_grad():
        pair = head(obs["lidar"], enc(depth), obs["state"])
        assert torch.allclose(pair, actor.deterministic(obs), atol=1e-6)
    with pytest.raises(TypeError):
        ExportableDepthEncoder(torch.nn.Identity())


def test_trace_also_works_for_the_exportable_actor():
    torch.manual_seed(8)
    actor = Actor("fusion", depth_features=True).eval()
    exp = ExportableActor(actor, depth_input="depth_features").eval()
    obs = make_obs(4, depth_features=True)
    args = (obs["lidar"], obs["depth_features"], obs["state"])
    traced = torch.jit.freeze(torch.jit.trace(exp, args))
    other = make_obs(7, depth_features=True, seed=1)
    args2 = (other["lidar"], other["depth_features"], other["state"])
    with torch.no_grad():
        assert torch.allclose(traced(*args2), exp(*args2), atol=1e-6)


def test_export_rejects_mismatched_depth_input():
    with pytest.raises(ValueError):
        ExportableActor(Actor("fusion", depth_features=True), depth_input="depth")
    with pytest.raises(ValueError):
        ExportableActor(Actor(), depth_input="rgb")


def test_parameter_counts_are_reported(capsys):
    counts = {"DepthEncoder": count_parameters(DepthEncoder())}
    for sensors in SENSORS:
        for feats in (False, True):
            tag = f"{sensors}{', depth_features' if feats else ''}"
            counts[f"Actor({tag})"] = count_parameters(Actor(sensors, feats))
            counts[f"Critic({tag})"] = count_parameters(Critic(sensors, feats))
            counts[f"DeterministicActor({tag})"] = count_parameters(
                DeterministicActor(sensors, feats)
            )
    with capsys.disabled():
        print("\n[parameter counts]")
        for k, v in counts.items():
            print(f"  {k:42s} {v:>9,}")
    # conv1 1,568 + conv2 24,640 + residual 2 x 36,928 + FC 4096 x 128 + 128 = 624,480
    assert counts["DepthEncoder"] == 624_480
    assert counts["Actor(fusion)"] - counts["Actor(fusion, depth_features)"] == 624_480
    assert counts["Critic(lidar)"] == counts["Critic(lidar, depth_features)"]
    # lidar FC 16,512 + state FC 768 + trunk (384*256+256 + 256*256+256) + 2 heads 2 x 514
    assert counts["Actor(fusion, depth_features)"] == 16_512 + 768 + 98_560 + 65_792 + 1_028


def test_depth_encoder_standardises_with_its_buffers_and_exports_them(tmp_path):
    torch.manual_seed(11)
    enc = DepthEncoder().eval()
    assert torch.equal(enc.feature_mean, torch.zeros(128))
    assert torch.equal(enc.feature_std, torch.ones(128))
    x = torch.rand(5, 4, 64, 64)
    with torch.no_grad():
        raw = enc.raw_features(x)
    mean = torch.linspace(-1.0, 1.0, 128)
    std = torch.linspace(0.5, 2.0, 128)
    std[3] = 1e-6  # a (near-)constant unit: floored at 1e-3
    assert enc.set_feature_stats(mean, std) == 1
    assert float(enc.feature_std[3]) == pytest.approx(1e-3)
    std[3] = 1e-3
    with torch.no_grad():
        y = enc(x)
    torch.testing.assert_close(y, (raw - mean) / std)
    # buffers: in the state dict, not parameters (the parameter count is the paper's CNN's)
    sd = enc.state_dict()
    assert torch.equal(sd["feature_mean"], mean) and torch.equal(sd["feature_std"], std)
    assert count_parameters(enc, trainable_only=False) == 624_480
    fresh = DepthEncoder()
    fresh.load_state_dict(sd)
    with torch.no_grad():
        assert torch.equal(fresh.eval()(x), y)
    # the exported TorchScript CNN bakes the statistics in: same output as the Python module
    path = tmp_path / "depth_encoder.pt"
    to_torchscript(ExportableDepthEncoder(enc)).save(str(path))
    loaded = torch.jit.load(str(path))
    with torch.no_grad():
        got = loaded(x)
    torch.testing.assert_close(got, y, atol=1e-5, rtol=1e-5)
    assert not torch.allclose(got, raw, atol=1e-2)
    # and so does the actor's depth branch (end-to-end actor, buffers copied with the CNN)
    with torch.no_grad():
        scripted = torch.jit.script(enc)
        assert torch.equal(scripted(x), y) and torch.equal(scripted.raw_features(x), raw)
    with pytest.raises(ValueError):
        enc.set_feature_stats(torch.full((128,), float("nan")), std)


def test_depth_encoder_state_dict_without_statistics_is_refused_or_loaded_with_a_warning():
    torch.manual_seed(12)
    old = {k: v for k, v in DepthEncoder().state_dict().items() if not k.startswith("feature_")}
    enc = DepthEncoder()
    with pytest.raises(RuntimeError, match="before the depth features were standardised"):
        enc.load_state_dict(old)
    with pytest.warns(UserWarning, match="feature_mean"):
        result = enc.load_state_dict(old, strict=False)
    assert sorted(result.missing_keys) == ["feature_mean", "feature_std"]
    assert torch.equal(enc.fc.weight, old["fc.weight"])
    assert torch.equal(enc.feature_mean, torch.zeros(128))
    assert torch.equal(enc.feature_std, torch.ones(128))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a current state dict loads silently
        enc.load_state_dict(DepthEncoder().state_dict())


def _old_forward(actor, obs):
    """The squashed-Gaussian sample before the action gain existed (plain tanh)."""
    mean, log_std = actor.dist_params(obs)
    u = mean + torch.exp(log_std) * torch.randn_like(mean)
    return torch.tanh(u), tanh_gaussian_log_prob(u, mean, log_std), torch.tanh(mean)


def test_action_gain_one_reproduces_plain_tanh_bit_for_bit():
    torch.manual_seed(13)
    actor = Actor("fusion", depth_features=True)
    assert actor.action_gain == 1.0
    obs = make_obs(64, depth_features=True)
    with torch.no_grad():
        # dim 0 saturates float32 tanh to exactly 1 (u > 9), where a clamp could matter
        actor.mean_head.bias.copy_(torch.tensor([12.0, 0.0]))
    torch.manual_seed(14)
    got = actor(obs)
    (got[1].sum() + got[0].sum()).backward()
    grads = [p.grad.clone() for p in actor.parameters()]
    actor.zero_grad(set_to_none=True)
    torch.manual_seed(14)
    want = _old_forward(actor, obs)
    (want[1].sum() + want[0].sum()).backward()
    for g, w in zip(got, want, strict=True):
        assert torch.equal(g, w)
    assert bool((got[0].abs() == 1).any())  # float32 tanh saturated: still the same bits
    for g, p in zip(grads, actor.parameters(), strict=True):
        assert torch.equal(g, p.grad)
    with torch.no_grad():
        det = actor.deterministic(obs)
        assert torch.equal(det, torch.tanh(actor.mean_head(actor.trunk(actor.encoder(obs)))))
        exported = ExportableActor(actor, "depth_features")
        args = (obs["lidar"], obs["depth_features"], obs["state"])
        assert torch.equal(exported(*args), det)
    u = torch.linspace(-30, 30, 1001)
    assert torch.equal(squash_action(u, 1.0), torch.tanh(u))


def test_action_gain_widens_clamps_and_shifts_the_log_prob():
    torch.manual_seed(15)
    gain = 1.2
    plain = Actor("fusion", depth_features=True).double()
    wide = Actor("fusion", depth_features=True, action_gain=gain).double()
    wide.load_state_dict(plain.state_dict())
    with torch.no_grad():  # means near +-1 in action units, std near 0.6
        for a in (plain, wide):
            a.mean_head.weight.mul_(0.01)
            a.mean_head.bias.copy_(torch.tensor([1.2, -0.3], dtype=torch.float64))
            a.log_std_head.bias.fill_(-0.5)
    obs = {k: v.double() for k, v in make_obs(256, depth_features=True).items()}
    with torch.no_grad():
        torch.manual_seed(16)
        a1, lp1, m1 = plain(obs)
        torch.manual_seed(16)
        a, lp, m = wide(obs)
        mean, log_std = wide.dist_params(obs)
        torch.manual_seed(16)
        u = mean + log_std.exp() * torch.randn_like(mean)
    # env action = clamp(g tanh(u), -1, 1): reaches exactly +-1, some strictly inside
    assert torch.equal(a, torch.clamp(gain * torch.tanh(u), -1.0, 1.0))
    assert bool((a.abs() <= 1).all())
    assert bool((a == 1).any()) and bool((a == -1).any())
    assert bool((a.abs() < 1).any())
    # mean action and deterministic action: clamp(g tanh(mean)); dim 0 clamped, dim 1 inside
    det = wide.deterministic(obs)
    assert torch.equal(det, m) and torch.equal(m, torch.clamp(gain * m1, -1.0, 1.0))
    assert bool((det[:, 0] == 1).all()) and bool((det[:, 1].abs() < 1).all())
    # log-prob: that of g tanh(u) before the clamp = plain tanh log-prob - log(g) per dimension
    torch.testing.assert_close(lp, lp1 - 2 * math.log(gain), atol=1e-12, rtol=0)
    ref = TransformedDistribution(
        Normal(mean, log_std.exp()), [TanhTransform(cache_size=1), AffineTransform(0.0, gain)]
    )
    torch.testing.assert_close(lp, ref.log_prob(gain * torch.tanh(u)).sum(-1), atol=1e-6, rtol=0)
    with pytest.raises(ValueError):
        Actor(action_gain=0.9)


def test_gained_log_prob_is_a_density_on_the_wider_square():
    # exp(log pi(x)) integrates to 1 over x in [-g, g]^2, x = g tanh(u): a wrong shift would not
    gain = 1.2
    actor = Actor("lidar", depth_features=True, action_gain=gain).double()
    mean = torch.tensor([[0.3, -0.6]], dtype=torch.float64)
    log_std = torch.tensor([[math.log(0.5), math.log(0.8)]], dtype=torch.float64)
    n = 800
    edges = torch.linspace(-0.9999 * gain, 0.9999 * gain, n + 1, dtype=torch.float64)
    x = 0.5 * (edges[1:] + edges[:-1])
    dx = edges[1:] - edges[:-1]
    xx, yy = torch.meshgrid(x, x, indexing="ij")
    pts = torch.stack([xx.reshape(-1), yy.reshape(-1)], dim=1)
    lp = tanh_gaussian_log_prob(torch.atanh(pts / gain), mean, log_std) + actor.log_prob_shift
    mass = (lp.exp().reshape(n, n) * dx[:, None] * dx[None, :]).sum()
    assert abs(float(mass) - 1.0) < 2e-3


@pytest.mark.parametrize("cls_gain", [(Actor, 1.2), (Actor, 1.0), (DeterministicActor, None)])
def test_export_round_trip_with_action_gain(tmp_path, cls_gain):
    cls, gain = cls_gain
    torch.manual_seed(17)
    actor = cls("fusion", True) if gain is None else cls("fusion", True, action_gain=gain)
    with torch.no_grad():
        out = actor.mean_head if gain is not None else actor.out
        out.bias.copy_(torch.tensor([2.0, -0.1]))  # dim 0 beyond 1/g, dim 1 inside
    exported = ExportableActor(actor.eval(), depth_input="depth_features")
    assert exported.action_gain == (gain or 1.0)
    obs = make_obs(6, depth_features=True)
    args = (obs["lidar"], obs["depth_features"], obs["state"])
    path = tmp_path / "actor.pt"
    to_torchscript(exported).save(str(path))
    loaded = torch.jit.load(str(path))
    with torch.no_grad():
        want = actor.deterministic(obs)
        pre = actor.policy_head()(actor.encoder(obs))
        got = loaded(*args)
    torch.testing.assert_close(got, want, atol=1e-6, rtol=0)
    torch.testing.assert_close(
        got, torch.clamp((gain or 1.0) * torch.tanh(pre), -1.0, 1.0), atol=1e-6, rtol=0
    )
    if gain == 1.2:
        assert bool((got[:, 0] == 1).all()) and bool((got[:, 1].abs() < 1).all())


def test_lidar_proximity_channel_resolves_near_ranges_and_exports():
    from uav_fusion_nav_trainer.networks import LidarEncoder

    enc = LidarEncoder(proximity=0.1)
    assert enc.fc.in_features == 256
    with torch.no_grad():
        enc.fc.weight.zero_()
        enc.fc.bias.zero_()
        enc.fc.weight[0, 128] = 1.0  # unit 0 reads bin 0's proximity channel
        r = torch.tensor([[0.1], [0.12], [1.0], [0.0]]).repeat(1, 128)
        out = enc(r)[:, 0]
    assert torch.allclose(out, torch.tensor([1.0, 0.1 / 0.12, 0.1, 1.0]))  # 1 m, 1.2 m, 10 m, 0
    assert LidarEncoder().fc.in_features == 128  # the paper's branch by default
    with pytest.raises(ValueError, match="proximity"):
        LidarEncoder(proximity=-1.0)
    actor = Actor("fusion", True, action_gain=1.2, lidar_proximity=0.1)
    exp = to_torchscript(ExportableActor(actor, "depth_features"), freeze=True)
    lidar, feats, state = torch.rand(4, 128), torch.randn(4, 128), torch.rand(4, 5)
    want = actor.deterministic({"lidar": lidar, "depth_features": feats, "state": state})
    assert torch.equal(exp(lidar, feats, state), want)


def test_free_travel_closes_the_rays_a_thin_pole_blocks_for_the_clearance_disc():
    from uav_fusion_nav_trainer.networks import bin_offsets, free_travel

    step = 2 * math.pi / 128
    r = torch.ones(1, 128)
    r[0, 64] = 0.3  # one return at 3 m (normalised by 10 m): a thin pole
    got = free_travel(r, 0.1, *bin_offsets(128))[0]
    for j in range(128):
        d = (j - 64) * step
        across, along = 0.3 * abs(math.sin(d)), 0.3 * math.cos(d)
        want = along - math.sqrt(0.01 - across**2) if across < 0.1 and along > 0 else 1.0
        assert got[j].item() == pytest.approx(want, abs=1e-5), j
    # the pole blocks the rays within asin(1 / 3) = 19.5 deg: 6 bins of 2.8 deg either side
    assert int((got < 1.0).sum()) == 13
    no_return = free_travel(torch.ones(2, 128), 0.1, *bin_offsets(128))
    assert no_return.eq(1.0).all()  # no return blocks nothing


def test_free_travel_closes_a_gap_narrower_than_the_disc_and_not_a_wider_one():
    from uav_fusion_nav_trainer.networks import bin_offsets, free_travel

    step = 2 * math.pi / 128

    def gap(width):  # two poles at 4 m ahead, `width` (normalised) apart across ray 64
        r = torch.ones(1, 128)
        for side in (-1, 1):
            k = 64 + side * round(math.atan2(width / 2, 0.4) / step)
            r[0, k] = math.hypot(0.4, width / 2)
        return free_travel(r, 0.1, *bin_offsets(128))[0, 64].item()

    assert gap(0.16) < 0.4  # a 1.6 m gap: the 1 m disc touches a pole before it
    assert gap(0.30) == 1.0  # a 3 m gap: the middle ray is free


def test_lidar_clearance_channel_cached_or_computed_gives_the_same_action_and_exports():
    from uav_fusion_nav_trainer.networks import LidarEncoder, bin_offsets, free_travel

    assert LidarEncoder(clearance=0.1).fc.in_features == 256
    assert LidarEncoder(proximity=0.1, clearance=0.1).fc.in_features == 512
    with pytest.raises(ValueError, match="clearance"):
        LidarEncoder(clearance=float("nan"))
    actor = Actor("fusion", True, action_gain=1.2, lidar_proximity=0.1, lidar_clearance=0.1)
    lidar, feats, state = 0.3 + 0.7 * torch.rand(4, 128), torch.randn(4, 128), torch.rand(4, 5)
    obs = {"lidar": lidar, "depth_features": feats, "state": state}
    want = actor.deterministic(obs)
    free = free_travel(lidar, 0.1, *bin_offsets(128))
    cached = actor.deterministic({**obs, "lidar_free": free})
    assert torch.equal(cached, want)
    # a wrong cache changes the action: the channel is read
    assert not torch.equal(actor.deterministic({**obs, "lidar_free": torch.zeros(4, 128)}), want)
    exp = to_torchscript(ExportableActor(actor, "depth_features"), freeze=True)
    assert torch.allclose(exp(lidar, feats, state), want, atol=1e-6)


def test_forward_only_maps_the_speed_onto_zero_one_and_shifts_the_log_prob():
    torch.manual_seed(21)
    gain = 1.2
    sym = Actor("fusion", depth_features=True, action_gain=gain).double()
    fwd = Actor("fusion", depth_features=True, action_gain=gain, forward_only=True).double()
    fwd.load_state_dict(sym.state_dict())
    with torch.no_grad():  # speed means around -1..1 in action units: both ends of the range
        for a in (sym, fwd):
            a.mean_head.weight.mul_(0.01)
            a.log_std_head.bias.fill_(0.0)
    obs = {k: v.double() for k, v in make_obs(512, depth_features=True).items()}
    with torch.no_grad():
        torch.manual_seed(22)
        a_s, lp_s, m_s = sym(obs)
        torch.manual_seed(22)
        a_f, lp_f, m_f = fwd(obs)
        det = fwd.deterministic(obs)
    # speed: (a + 1) / 2 of the symmetric action, in [0, 1] and reaching both ends; turn rate as is
    assert torch.equal(a_f[:, 0], 0.5 * (a_s[:, 0] + 1.0))
    assert torch.equal(a_f[:, 1], a_s[:, 1])
    assert bool((a_f[:, 0] >= 0).all()) and bool((a_f[:, 0] <= 1).all())
    assert bool((a_f[:, 0] == 0).any()) and bool((a_f[:, 0] == 1).any())
    assert torch.equal(m_f[:, 0], 0.5 * (m_s[:, 0] + 1.0)) and torch.equal(det, m_f)
    # the map halves the speed's range: its density doubles
    torch.testing.assert_close(lp_f, lp_s + math.log(2.0), atol=1e-12, rtol=0)
    # the symmetric actor is untouched by the option
    assert not sym.forward_only and bool((a_s[:, 0] < 0).any())


def test_forward_only_log_prob_is_a_density_on_its_range():
    # exp(log pi) integrates to 1 over (v, w) in [(1 - g) / 2, (1 + g) / 2] x [-g, g]
    gain = 1.2
    actor = Actor("lidar", depth_features=True, action_gain=gain, forward_only=True).double()
    mean = torch.tensor([[0.3, -0.6]], dtype=torch.float64)
    log_std = torch.tensor([[math.log(0.5), math.log(0.8)]], dtype=torch.float64)
    n = 800
    ev = torch.linspace(
        0.5 * (1 - 0.9999 * gain), 0.5 * (1 + 0.9999 * gain), n + 1, dtype=torch.float64
    )
    ew = torch.linspace(-0.9999 * gain, 0.9999 * gain, n + 1, dtype=torch.float64)
    v, w = 0.5 * (ev[1:] + ev[:-1]), 0.5 * (ew[1:] + ew[:-1])
    vv, ww = torch.meshgrid(v, w, indexing="ij")
    u = torch.stack(
        [torch.atanh((2 * vv.reshape(-1) - 1) / gain), torch.atanh(ww.reshape(-1) / gain)], dim=1
    )
    lp = tanh_gaussian_log_prob(u, mean, log_std) + actor.log_prob_shift
    mass = lp.exp().reshape(n, n) * (ev[1:] - ev[:-1])[:, None] * (ew[1:] - ew[:-1])[None, :]
    assert abs(float(mass.sum()) - 1.0) < 2e-3


def test_forward_only_export_round_trip(tmp_path):
    torch.manual_seed(23)
    actor = Actor("fusion", True, action_gain=1.2, forward_only=True)
    with torch.no_grad():
        actor.mean_head.bias.copy_(torch.tensor([-2.0, 0.1]))  # speed clamped at 0 (hover)
    exported = ExportableActor(actor.eval(), depth_input="depth_features")
    assert exported.forward_only
    obs = make_obs(6, depth_features=True)
    path = tmp_path / "actor.pt"
    to_torchscript(exported).save(str(path))
    with torch.no_grad():
        got = torch.jit.load(str(path))(obs["lidar"], obs["depth_features"], obs["state"])
        want = actor.deterministic(obs)
    torch.testing.assert_close(got, want, atol=1e-6, rtol=0)
    assert bool((got[:, 0] == 0).all()) and bool((got[:, 1].abs() < 1).all())


def _lidar_encoder_before_frames(enc, lidar):
    """The LiDAR branch as it was before the LiDAR history (one scan per row), on ``enc``'s
    weights: the reference that ``frames = 1`` must reproduce bit for bit."""
    from uav_fusion_nav_trainer.networks import bin_offsets, free_travel

    channels = [lidar]
    if enc.clearance > 0:
        channels.append(free_travel(lidar, enc.clearance, *bin_offsets(lidar.shape[1])))
    if enc.proximity > 0:
        p = enc.proximity
        channels += [torch.clamp(p / torch.clamp(c, min=1e-3), max=1.0) for c in channels]
    return torch.relu(enc.fc(torch.cat(channels, dim=1)))


@pytest.mark.parametrize("proximity,clearance", [(0.0, 0.0), (0.1, 0.0), (0.0, 0.1), (0.1, 0.1)])
def test_lidar_frames_one_is_the_encoder_from_before_the_history(proximity, clearance):
    from uav_fusion_nav_trainer.networks import LidarEncoder

    torch.manual_seed(3)
    enc = LidarEncoder(proximity=proximity, clearance=clearance, frames=1)
    # the same parameters as before: one fc of 128 x channels inputs, the same state dict keys
    channels = (2 if proximity > 0 else 1) * (2 if clearance > 0 else 1)
    assert enc.fc.in_features == 128 * channels
    assert list(enc.state_dict()) == ["fc.weight", "fc.bias"]
    lidar = 0.05 + 0.95 * torch.rand(5, 128)
    assert torch.equal(enc(lidar), _lidar_encoder_before_frames(enc, lidar))
    # an actor's state dict from before the history loads strictly into a frames = 1 actor
    old = Actor("fusion", True, lidar_proximity=proximity, lidar_clearance=clearance)
    new = Actor(
        "fusion", True, lidar_proximity=proximity, lidar_clearance=clearance, lidar_frames=1
    )
    new.load_state_dict(old.state_dict())
    obs = make_obs(4, depth_features=True)
    assert torch.equal(new.deterministic(obs), old.deterministic(obs))


def test_lidar_frames_three_shapes_per_frame_features_and_frame_order():
    from uav_fusion_nav_trainer.networks import (
        LidarEncoder,
        bin_offsets,
        free_travel,
        lidar_free_travel,
    )

    torch.manual_seed(4)
    enc = LidarEncoder(proximity=0.1, clearance=0.1, frames=3)
    assert enc.fc.in_features == 3 * 4 * 128  # one linear layer over all frames' channels
    # ranges beyond the clearance, a third of the bins empty: free travel varies per bin and scan
    frames = [
        torch.where(torch.rand(2, 128) < 0.3, 1.0, 0.3 + 0.7 * torch.rand(2, 128)) for _ in "abc"
    ]
    lidar = torch.cat(frames, dim=1)  # [B, 384], oldest first
    out = enc(lidar)
    assert out.shape == (2, 128)
    # free travel is per scan (a bin of scan 1 never closes a ray of scan 0), and the cached
    # channel is that per-scan one
    free = lidar_free_travel(lidar, 0.1, 3, *bin_offsets(128))
    assert 0.0 < float(free.min()) and float(free.std()) > 0.05  # not a degenerate input
    for k in range(3):
        want = free_travel(frames[k], 0.1, *bin_offsets(128))
        torch.testing.assert_close(free[:, 128 * k : 128 * (k + 1)], want, rtol=0, atol=0)
    assert torch.equal(enc(lidar, free), out)
    # frame k's channels meet frame k's columns of the fc: scan 0 and scan 2 exchanged is
    # another input (the network sees the order, i.e. the motion)
    swapped = torch.cat([frames[2], frames[1], frames[0]], dim=1)
    assert not torch.allclose(enc(swapped), out)
    with pytest.raises(RuntimeError):  # one scan where three are expected: no silent reshape
        enc(torch.rand(2, 128))
    with pytest.raises(ValueError, match="frames"):
        LidarEncoder(frames=0)


def test_lidar_history_actor_and_critic_export_with_three_frame_inputs(tmp_path):
    torch.manual_seed(5)
    actor = Actor("fusion", True, lidar_proximity=0.1, lidar_clearance=0.1, lidar_frames=3)
    critic = Critic("fusion", True, lidar_proximity=0.1, lidar_clearance=0.1, lidar_frames=3)
    obs = make_obs(4, depth_features=True)
    obs["lidar"] = torch.rand(4, 3 * 128)
    a, logp, _ = actor(obs)
    q1, q2 = critic(obs, a)
    assert a.shape == (4, 2) and logp.shape == (4,) and q1.shape == q2.shape == (4,)
    exp = to_torchscript(ExportableActor(actor, "depth_features"), freeze=True)
    exp.save(str(tmp_path / "actor.pt"))
    loaded = torch.jit.load(str(tmp_path / "actor.pt"))
    want = actor.deterministic(obs)
    got = loaded(obs["lidar"], obs["depth_features"], obs["state"])
    torch.testing.assert_close(got, want, rtol=0, atol=1e-6)
    assert loaded(obs["lidar"][:1], obs["depth_features"][:1], obs["state"][:1]).shape == (1, 2)
