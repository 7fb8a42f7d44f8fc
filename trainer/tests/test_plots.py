"""The Figure 9 plot command and its convergence rule, on hand-made training logs; the
robustness curves of the evaluation on hand-made rows."""

import csv
import json

import numpy as np

from uav_fusion_nav_trainer.plots import (
    convergence_step,
    load_run,
    load_validation,
    main,
    robustness_figure,
)


def test_convergence_rule():
    steps = np.arange(1, 11) * 1000
    sr = np.array([0.0, 0.1, 0.5, 0.85, 0.2, 0.9, 0.92, 0.95, 0.93, 0.94])
    # plateau = mean of the last 2 = 0.935; 90 % = 0.8415; first 3-in-a-row from index 5 (6000)
    assert convergence_step(steps, sr) == 6000
    assert convergence_step(steps, np.zeros(10)) is None  # never learned
    assert convergence_step(steps[:2], sr[:2]) is None  # too short


def _fake_run(path, algo, seed, sr, train=None):
    path.mkdir()
    cfg = {"algo": algo, "sensors": "fusion", "seed": seed, "train": train or {}}
    (path / "config.json").write_text(json.dumps(cfg))
    with (path / "progress.csv").open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["step", "train_success_rate", "train_return"])
        for i, s in enumerate(sr):
            w.writerow([(i + 1) * 2000, s, 100 * s])


def test_plot_groups_seeds_and_writes_png(tmp_path, capsys):
    _fake_run(tmp_path / "a", "sacp", 0, [0, 0.2, 0.6, 0.8, 0.8, 0.8, 0.8])
    _fake_run(tmp_path / "b", "sacp", 1, [0, 0.1, 0.4, 0.8, 0.8, 0.8, 0.8])
    _fake_run(tmp_path / "c", "sac", 0, [0, 0, 0.1, 0.2, 0.3, 0.3])
    label, steps, ret, sr = load_run(tmp_path / "a")
    assert label == "sacp (fusion)" and steps[-1] == 14000 and ret[2] == 60.0
    out = tmp_path / "fig.png"
    assert (
        main([str(tmp_path / "a"), str(tmp_path / "b"), str(tmp_path / "c"), "--out", str(out)])
        == 0
    )
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    printed = capsys.readouterr().out
    assert "sacp (fusion): steps to convergence" in printed and "(2/2 runs converged)" in printed


def test_validation_panel_reads_the_mean_family_success(tmp_path, capsys):
    _fake_run(tmp_path / "a", "sacp", 0, [0, 0.2, 0.6, 0.8])
    evals = [
        {"step": 4000, "train": {}, "validation": {"v/x": {"SR": 0.2}, "v/y": {"SR": 0.4}}},
        {"step": 8000, "train": {}, "validation": {"v/x": {"SR": 0.9}, "v/y": {"SR": 0.7}}},
        {"step": 12000, "train": {}},  # an evaluation without validation families
    ]
    (tmp_path / "a" / "eval.jsonl").write_text("\n".join(json.dumps(e) for e in evals))
    steps, sr = load_validation(tmp_path / "a")
    assert steps.tolist() == [4000, 8000] and np.allclose(sr, [0.3, 0.8])
    assert load_validation(tmp_path / "missing")[0].size == 0
    assert main([str(tmp_path / "a"), "--out", str(tmp_path / "v.png")]) == 0
    assert "best mean validation success 0.80 at 8000" in capsys.readouterr().out


def test_an_oracle_warm_up_is_not_the_learners_curve(tmp_path, capsys):
    # 3 rows of demonstrations (success 1.0) up to learning_starts 6000, then the learner
    sr = [1.0, 1.0, 1.0, 0.0, 0.5, 0.9, 0.9, 0.9]
    _fake_run(tmp_path / "o", "sacp", 0, sr, {"warmup_policy": "oracle", "learning_starts": 6000})
    _fake_run(tmp_path / "u", "sacp", 0, sr, {"warmup_policy": "uniform", "learning_starts": 6000})
    _, steps, _, got = load_run(tmp_path / "o")
    assert steps[0] == 8000 and got.tolist() == sr[3:]
    # the demonstrations would have made it "converged" at the first log
    assert convergence_step(steps, got) == 12000
    assert load_run(tmp_path / "u")[1][0] == 2000  # random warm-up actions are the learner's start


def _row(method, level, sr, cr, lo, hi, path="in-process", bar="wilson"):
    return {"axis": "wind", "unit": "m/s", "level": level, "method": method, "path": path,
            "n": 10, "bar": bar, "SR_mean": sr, "SR_lo": lo, "SR_hi": hi, "CR_mean": cr,
            "CR_lo": max(0.0, cr - 0.1), "CR_hi": min(1.0, cr + 0.1)}  # fmt: skip


def test_robustness_figure_draws_success_and_collision_against_the_level(tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [_row("APF", 0.0, 0.8, 0.0, 0.49, 0.94), _row("APF", 2.0, 0.3, 0.5, 0.1, 0.6)]
    rows += [_row("DWA", 2.0, 0.1, 0.9, 0.0, 0.4), _row("DWA", 0.0, 0.5, 0.5, 0.3, 0.7)]
    rows.append(_row("APF", 2.0, 0.2, 0.6, 0.1, 0.3, path="ros", bar="sd"))
    saved = []
    monkeypatch.setattr(plt.Figure, "savefig", lambda fig, *a, **k: saved.append(fig))
    robustness_figure(tmp_path / "r.png", rows)
    (fig,) = saved
    sr, cr = fig.axes
    assert "success" in sr.get_ylabel() and "collision" in cr.get_ylabel()
    assert sr.get_xlabel() == "wind level (m/s)"
    # one errorbar per (method, path), the path named as there are two; points in level order
    bars = {c.get_label(): c for c in sr.containers}
    assert sorted(bars) == ["APF (in-process)", "APF (ros)", "DWA (in-process)"]
    line = bars["DWA (in-process)"].lines[0]
    assert list(line.get_ydata()) == [50.0, 10.0]
    # at the levels, set apart by 1.2 % of their range per line (in first-seen order: DWA is the
    # middle one of three, APF on the ROS path the last)
    np.testing.assert_allclose(line.get_xdata(), [0.0, 2.0])
    np.testing.assert_allclose(bars["APF (ros)"].lines[0].get_xdata(), [2.0 + 0.024])
    assert [t.get_position()[0] for t in sr.get_xticklabels()] == [0.0, 2.0]
    cr_dwa = {c.get_label(): c for c in cr.containers}["DWA (in-process)"].lines[0]
    assert list(cr_dwa.get_ydata()) == [50.0, 90.0]
    # the error bars are the rows' intervals in % (asymmetric where Wilson's)
    spans = [
        tuple(np.round(seg[:, 1], 6)) for seg in bars["APF (in-process)"].lines[2][0].get_segments()
    ]
    assert spans == [(49.0, 94.0), (10.0, 60.0)]
    plt.close(fig)
    monkeypatch.undo()
    out = robustness_figure(tmp_path / "sub" / "r.png", rows[:2])
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
