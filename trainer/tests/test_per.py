"""SumTree and proportional prioritized replay (paper section 3.2.2)."""

import math

import numpy as np
import pytest
import torch

from uav_fusion_nav_trainer.per import (
    FieldSpec,
    PrioritizedReplayBuffer,
    SumTree,
    default_obs_spec,
    linear_schedule,
)

torch.set_num_threads(1)

SMALL_SPEC = {"x": FieldSpec((1,), np.float32)}


def chi2_critical(df: int, z: float = 4.265) -> float:
    """Upper chi-square quantile by Wilson-Hilferty (z = 4.265: p = 1e-5), no scipy needed."""
    h = 2.0 / (9.0 * df)
    return df * (1.0 - h + z * math.sqrt(h)) ** 3


def chi2_stat(counts: np.ndarray, probs: np.ndarray) -> float:
    expected = counts.sum() * probs
    return float(((counts - expected) ** 2 / expected).sum())


def make_buffer(n: int, capacity: int | None = None, **kw) -> PrioritizedReplayBuffer:
    """Buffer holding n transitions whose obs "x", reward and action encode their id 0..n-1."""
    buf = PrioritizedReplayBuffer(capacity or n, SMALL_SPEC, action_dim=1, **kw)
    ids = np.arange(n, dtype=np.float32)
    buf.add({"x": ids[:, None]}, ids[:, None], ids, {"x": ids[:, None] + 0.5}, ids % 2 == 0)
    return buf


def draw_counts(buf: PrioritizedReplayBuffer, draws: int, batch: int, beta: float = 0.5):
    counts = np.zeros(len(buf), dtype=np.int64)
    for _ in range(draws // batch):
        _, idx, _ = buf.sample(batch, beta, as_tensors=False)
        counts += np.bincount(idx, minlength=len(buf))
    return counts


# ---------------------------------------------------------------- SumTree


@pytest.mark.parametrize("capacity", [1, 2, 3, 5, 7, 8, 64, 100, 1000])
def test_sumtree_matches_brute_force_prefix_sums(capacity):
    rng = np.random.default_rng(capacity)
    tree = SumTree(capacity)
    ref = np.zeros(capacity)
    for _ in range(60):
        k = int(rng.integers(1, 2 * capacity + 2))
        idx = rng.integers(0, capacity, size=k)  # with repeats: the last write must win
        # integer priorities (exact in float64), a quarter of them 0
        pri = rng.integers(0, 20, size=k) * (rng.random(k) > 0.25)
        tree.update(idx, pri)
        for i, p in zip(idx, pri, strict=True):
            ref[i] = p
        assert tree.total() == ref.sum()
        assert tree.max() == ref.max()
        np.testing.assert_array_equal(tree.get(np.arange(capacity)), ref)
        if ref.sum() == 0:
            continue
        cum = np.cumsum(ref)
        values = np.concatenate([rng.random(200) * ref.sum(), cum[cum < cum[-1]], [0.0]])
        expected = np.searchsorted(cum, values, side="right")
        np.testing.assert_array_equal(tree.find(values), expected)


def test_sumtree_float_priorities_match_searchsorted_away_from_boundaries():
    rng = np.random.default_rng(1)
    capacity = 777
    tree = SumTree(capacity)
    ref = np.zeros(capacity)
    for _ in range(200):
        idx = rng.integers(0, capacity, size=50)
        pri = rng.exponential(size=50) ** 3
        tree.update(idx, pri)
        for i, p in zip(idx, pri, strict=True):
            ref[i] = p
    cum = np.cumsum(ref)
    np.testing.assert_allclose(tree.total(), cum[-1], rtol=1e-12)
    values = rng.random(20000) * cum[-1]
    # keep values clear of interval boundaries (summation order differs from cumsum)
    gap = np.abs(values[:, None] - cum[None, :]).min(axis=1)
    values = values[gap > 1e-9 * cum[-1]]
    np.testing.assert_array_equal(tree.find(values), np.searchsorted(cum, values, side="right"))


def test_sumtree_total_boundary_and_rounding_never_give_zero_leaf():
    tree = SumTree(8)
    tree.update([0, 1, 2], [0.1, 0.1, 0.1])  # leaves 3..7 stay 0 (unwritten)
    total = tree.total()
    vals = [total, np.nextafter(total, 0.0), np.nextafter(total, np.inf), total * 2, 1e300]
    np.testing.assert_array_equal(tree.find(vals), [2, 2, 2, 2, 2])
    assert tree.find(-1.0)[0] == 0
    # zero-priority leaves inside and at both ends; random values plus every boundary
    tree = SumTree(11)
    pri = np.array([0, 0.3, 0, 0, 1e-12, 0.7, 0, 0.1 + 0.2, 0, 0, 0])
    tree.update(np.arange(11), pri)
    cum = np.cumsum(pri)
    rng = np.random.default_rng(0)
    vals = np.concatenate([rng.random(5000) * tree.total(), cum, np.nextafter(cum, 0), [0.0]])
    hit = tree.find(vals)
    assert np.all(pri[hit] > 0)
    assert hit[vals >= tree.total()].tolist() == [7] * int((vals >= tree.total()).sum())


def test_sumtree_non_power_of_two_capacities_never_return_padding_leaves():
    for capacity in (3, 5, 6, 9, 1000):
        tree = SumTree(capacity)
        tree.update(np.arange(capacity), np.ones(capacity))
        hit = tree.find(np.linspace(0, capacity * 1.5, 4001))
        assert hit.min() == 0 and hit.max() == capacity - 1


def test_sumtree_rejects_bad_input():
    tree = SumTree(3)
    with pytest.raises(ValueError):
        tree.find(0.5)  # all priorities 0
    for bad in (-1.0, np.nan, np.inf):
        with pytest.raises(ValueError):
            tree.update([0], [bad])
    with pytest.raises(ValueError):
        tree.update([3], [1.0])
    with pytest.raises(ValueError):
        SumTree(0)


def test_sumtree_max_is_current_not_historical():
    tree = SumTree(5)
    tree.update([0, 1, 2], [1.0, 9.0, 2.0])
    assert tree.max() == 9.0
    tree.update([1], [0.5])
    assert tree.max() == 2.0


# ---------------------------------------------------------------- replay buffer


def test_sampling_distribution_matches_p_to_the_lambda():
    n, lam, eps = 40, 0.6, 1e-6
    buf = make_buffer(n, lam=lam, eps=eps, seed=3)
    td = np.random.default_rng(7).exponential(size=n) * np.linspace(0.05, 3.0, n)
    buf.update_priorities(np.arange(n), td)
    p = (np.abs(td) + eps) ** lam
    probs = p / p.sum()
    np.testing.assert_allclose(buf.probabilities(), probs, rtol=1e-12)
    counts = draw_counts(buf, 100_000, 256)
    assert chi2_stat(counts, probs) < chi2_critical(n - 1)
    # the test has power: the same counts reject fully proportional (lam=1) and uniform sampling
    p1 = np.abs(td) + eps
    assert chi2_stat(counts, p1 / p1.sum()) > 10 * chi2_critical(n - 1)
    assert chi2_stat(counts, np.full(n, 1.0 / n)) > 10 * chi2_critical(n - 1)


def test_single_draws_also_follow_the_distribution():
    n = 12
    buf = make_buffer(n, lam=1.0, seed=5)
    td = np.arange(1, n + 1, dtype=np.float64)
    buf.update_priorities(np.arange(n), td)
    probs = (td + buf.eps) / (td + buf.eps).sum()
    counts = draw_counts(buf, 30_000, 1)
    assert chi2_stat(counts, probs) < chi2_critical(n - 1)


def test_priority_updates_change_the_distribution():
    n = 20
    buf = make_buffer(n, lam=1.0, seed=11)
    buf.update_priorities(np.arange(n), np.ones(n))
    before = draw_counts(buf, 20_000, 100)
    assert abs(before[3] / before.sum() - 1 / n) < 0.01
    buf.update_priorities([3], [19.0])  # p_3 = 19 + eps, the other 19 are 1 + eps: P(3) ~ 1/2
    after = draw_counts(buf, 20_000, 100)
    assert abs(after[3] / after.sum() - 0.5) < 0.01
    assert buf.probabilities()[3] == pytest.approx(0.5, abs=1e-6)


def test_lambda_zero_is_uniform_with_unit_weights():
    n = 30
    buf = make_buffer(n, lam=0.0, seed=2)
    buf.update_priorities(np.arange(n), np.random.default_rng(0).exponential(size=n) * 100)
    np.testing.assert_allclose(buf.probabilities(), np.full(n, 1 / n), rtol=1e-12)
    counts = np.zeros(n, np.int64)
    for _ in range(400):
        _, idx, w = buf.sample(64, beta=1.0, as_tensors=False)
        counts += np.bincount(idx, minlength=n)
        np.testing.assert_array_equal(w, np.ones(64, np.float32))
    assert chi2_stat(counts, np.full(n, 1 / n)) < chi2_critical(n - 1)


def test_is_weights_hand_computed():
    # lam = 1, td errors 1 and 3 -> P = (1/4, 3/4), N = 2; beta = 1:
    # w = (2 * 1/4)^-1 = 2 and (2 * 3/4)^-1 = 2/3; normalised by the batch max: 1 and 1/3.
    buf = make_buffer(2, lam=1.0, eps=1e-12, seed=0)
    buf.update_priorities([0, 1], [1.0, -3.0])  # |delta|
    # stratified over total 4 in 4 segments: [0, 1) holds transition 0, the rest transition 1
    _, idx, w = buf.sample(4, beta=1.0, as_tensors=False)
    assert idx.tolist() == [0, 1, 1, 1]
    np.testing.assert_allclose(w, [1.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0], rtol=1e-6)
    # general case against the paper's formula, evaluated literally
    n, lam, eps, beta = 9, 0.7, 0.01, 0.4
    buf = make_buffer(n, lam=lam, eps=eps, seed=4)
    td = np.linspace(-2.0, 2.0, n)
    buf.update_priorities(np.arange(n), td)
    big_p = (np.abs(td) + eps) ** lam / ((np.abs(td) + eps) ** lam).sum()
    for _ in range(20):
        _, idx, w = buf.sample(5, beta=beta)
        expected = (n * big_p[idx]) ** -beta
        expected /= expected.max()
        assert isinstance(w, torch.Tensor) and w.dtype == torch.float32
        np.testing.assert_allclose(w.numpy(), expected, rtol=1e-6)


def test_stratified_sampling_covers_each_segment_once():
    n = 16
    buf = make_buffer(n, lam=0.6, seed=8)
    for _ in range(10):
        _, idx, _ = buf.sample(n, beta=0.5, as_tensors=False)
        assert sorted(idx.tolist()) == list(range(n))


def test_new_transitions_get_the_current_max_priority():
    buf = make_buffer(4, capacity=6, lam=0.5, eps=0.0 + 1e-3, seed=0)
    np.testing.assert_array_equal(buf.tree.get(np.arange(4)), np.ones(4))  # empty buffer: 1
    buf.update_priorities(np.arange(4), [0.1, 8.999, 0.2, 0.3])
    one = np.ones((1, 1), np.float32)
    (slot,) = buf.add({"x": one}, one, [1.0], {"x": one}, [False])
    assert slot == 4
    assert buf.tree.get(4)[0] == pytest.approx(9.0**0.5)
    buf.update_priorities(np.arange(5), np.full(5, 0.999))
    (slot,) = buf.add({"x": one}, one, [1.0], {"x": one}, [False])
    assert buf.tree.get(slot)[0] == pytest.approx(1.0)


def test_ring_wraps_around_and_keeps_the_newest():
    buf = PrioritizedReplayBuffer(5, SMALL_SPEC, action_dim=1, seed=0)
    for step in range(4):  # 2 envs per step: ids 0..7, capacity 5
        ids = np.array([2 * step, 2 * step + 1], np.float32)
        slots = buf.add({"x": ids[:, None]}, ids[:, None], ids, {"x": ids[:, None]}, [False, True])
        np.testing.assert_array_equal(slots, (np.arange(2 * step, 2 * step + 2)) % 5)
    assert len(buf) == 5
    # slots 0..4 hold ids 5, 6, 7, 3, 4
    np.testing.assert_array_equal(buf.reward, [5, 6, 7, 3, 4])
    batch, idx, _ = buf.sample(200, beta=0.5, as_tensors=False)
    np.testing.assert_array_equal(batch["reward"], buf.reward[idx])
    np.testing.assert_array_equal(batch["obs"]["x"][:, 0], buf.reward[idx])
    np.testing.assert_array_equal(batch["done"], batch["reward"] % 2)
    assert set(batch["reward"].tolist()) == {3.0, 4.0, 5.0, 6.0, 7.0}


@pytest.mark.parametrize("capacity", [1, 3, 5])
def test_small_capacities(capacity):
    buf = make_buffer(capacity, seed=1)
    buf.update_priorities(np.arange(capacity), np.arange(capacity) + 1.0)
    batch, idx, w = buf.sample(7, beta=1.0, as_tensors=False)
    assert idx.min() >= 0 and idx.max() < capacity
    assert w.max() == 1.0 and np.all(w > 0)
    np.testing.assert_array_equal(batch["reward"], idx.astype(np.float32))
    if capacity == 1:
        np.testing.assert_array_equal(idx, np.zeros(7))
        np.testing.assert_array_equal(w, np.ones(7))


def test_add_more_than_capacity_keeps_the_last():
    buf = make_buffer(7, capacity=3)
    assert len(buf) == 3
    assert sorted(buf.reward.tolist()) == [4.0, 5.0, 6.0]
    assert buf.tree.total() == 3.0


def test_partially_filled_buffer_never_samples_empty_slots():
    buf = make_buffer(3, capacity=100, seed=0)
    _, idx, _ = buf.sample(1000, beta=0.5, as_tensors=False)
    assert set(idx.tolist()) <= {0, 1, 2}
    with pytest.raises(ValueError):
        buf.update_priorities([50], [1.0])


def test_default_spec_storage_batch_types_and_memory():
    buf = PrioritizedReplayBuffer(8, default_obs_spec(), seed=0)
    assert buf.nbytes_per_transition == 33_846
    assert buf.obs["depth"].dtype == np.uint8
    rng = np.random.default_rng(0)
    n = 3
    obs = {
        "depth": rng.random((n, 4, 64, 64), dtype=np.float32),
        "lidar": rng.random((n, 128), dtype=np.float32),
        "state": rng.standard_normal((n, 5)).astype(np.float32),
    }
    nxt = {k: v[::-1].copy() for k, v in obs.items()}
    buf.add(obs, rng.uniform(-1, 1, (n, 2)), [1.0, -2.0, 3.0], nxt, [False, True, False])
    batch, idx, w = buf.sample(4, beta=0.4)
    assert batch["obs"]["depth"].shape == (4, 4, 64, 64)
    assert batch["obs"]["depth"].dtype == torch.float32
    assert batch["next_obs"]["lidar"].shape == (4, 128)
    assert batch["action"].shape == (4, 2) and batch["reward"].shape == (4,)
    assert batch["done"].dtype == torch.float32 and w.shape == (4,)
    err = np.abs(batch["obs"]["depth"].numpy() - obs["depth"][idx]).max()
    assert err <= 0.5 / 255 + 1e-6  # uint8 quantisation of [0, 1]
    np.testing.assert_array_equal(batch["obs"]["state"].numpy(), obs["state"][idx])
    np.testing.assert_array_equal(batch["next_obs"]["state"].numpy(), nxt["state"][idx])
    np.testing.assert_array_equal(batch["done"].numpy(), np.array([0, 1, 0], np.float32)[idx])
    f16 = PrioritizedReplayBuffer(2, default_obs_spec(depth_dtype=np.float16))
    assert f16.nbytes_per_transition == 66_614
    feats = PrioritizedReplayBuffer(2, default_obs_spec(depth_features=True))
    assert set(feats.obs) == {"lidar", "depth_features", "state"}
    assert feats.nbytes_per_transition == 2_102
    with pytest.raises(ValueError):
        buf.add({**obs, "lidar": obs["lidar"][:, :64]}, np.zeros((n, 2)), np.zeros(n), nxt, [0] * n)
    with pytest.raises(KeyError):
        buf.add({"depth": obs["depth"]}, np.zeros((n, 2)), np.zeros(n), nxt, [0] * n)


def test_update_priorities_rejects_non_finite_and_bad_shapes():
    buf = make_buffer(4)
    with pytest.raises(ValueError):
        buf.update_priorities([0, 1], [1.0, np.nan])
    with pytest.raises(ValueError):
        buf.update_priorities([0, 1], [1.0])
    buf.update_priorities(np.array([0, 1]), torch.tensor([0.5, -0.5]))
    np.testing.assert_allclose(buf.tree.get([0, 1]), (0.5 + buf.eps) ** buf.lam)


def test_linear_schedule():
    assert linear_schedule(0.4, 1.0, 100, 0) == pytest.approx(0.4)
    assert linear_schedule(0.4, 1.0, 100, 50) == pytest.approx(0.7)
    assert linear_schedule(0.4, 1.0, 100, 100) == 1.0
    assert linear_schedule(0.4, 1.0, 100, 10**6) == 1.0
    assert linear_schedule(0.4, 1.0, 0, 0) == 1.0
