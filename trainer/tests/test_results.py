"""docs/results.md's generator (uav-fusion-results): tables over training seeds from hand-made
logs, the paper's rows, models not yet in the logs, and the committed document being what the
committed logs give."""

import gzip
import json
import shutil
from pathlib import Path

import pytest
import yaml

from uav_fusion_nav_trainer.records import EpisodeRecord, load_records
from uav_fusion_nav_trainer.results import README_BEGIN, README_END, build, main

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "docs/results/data"


def _recs(method, scenario, outcomes, path="in-process", safety=None):
    return [
        EpisodeRecord(
            method, scenario, 0, i, o, 50 + i, 10.0, 1.0, path=path, safety_interventions=safety
        )
        for i, o in enumerate(outcomes)
    ]


def _write_gz(path: Path, recs) -> None:
    path.write_bytes(gzip.compress("".join(r.to_json() + "\n" for r in recs).encode()))


@pytest.fixture
def data(tmp_path):
    d = tmp_path / "data"
    (d / "eval").mkdir(parents=True)
    # label A: two training seeds with 3/4 and 1/4 successes on mission_1; B: one seed, 4/4
    _write_gz(d / "eval/a0.jsonl.gz", _recs("A0", "mission_1", ["success"] * 3 + ["collision"]))
    _write_gz(d / "eval/p0.jsonl.gz", _recs("P0", "mission_1", ["success", "timeout"]))
    _write_gz(d / "eval/a1.jsonl.gz", _recs("A1", "mission_1", ["success"] + ["timeout"] * 3))
    _write_gz(
        d / "eval/b0.jsonl.gz",
        _recs("B0", "mission_1", ["success"] * 4)
        + _recs("B0", "mission_1", ["success", "collision"], path="ros", safety=3),
    )
    (d / "eval/a0.timings.json.gz").write_bytes(
        gzip.compress(json.dumps({"in-process|A0|mission_1": [1.0, 3.0]}).encode())
    )
    (d / "paper.yaml").write_text(
        yaml.safe_dump(
            {
                "table5": {"mission_1": {"A": {"SR": [81.23, 1.2], "CR": ["~15", None]}}},
                "convergence": {"SAC-P": 160000},
            }
        )
    )
    (d / "results.md.in").write_text(
        "T5\n{{table5}}\nT9\n{{table9}}\nROS\n{{ros}}\nCMP\n{{compact}}\nMISSING\n{{missing}}\n"
        "SRC\n{{sources}}\n"
    )
    spec = {
        "paper": "paper.yaml",
        "template": "results.md.in",
        "episodes": ["eval/*.jsonl.gz"],
        "timings": ["eval/*.timings.json.gz"],
        "models": {"A": ["A0", "A1", "A2"], "B": ["B0"], "C": ["C0"], "P": ["P0"]},
        "untrained": ["P"],
        "tables": {
            "drl": ["A", "B", "C", "P"],
            "classical": ["A"],
            "sensors": {"A": "fusion"},
            "families": ["forest"],
            "ros": ["B"],
            "ros_scenarios": ["mission_1"],
            "compact": ["B", "A"],
        },
    }
    (d / "results.yaml").write_text(yaml.safe_dump(spec))
    return d


def test_tables_are_mean_and_sample_sd_over_training_seeds_beside_the_paper(data):
    text = build(data / "results.yaml", data.parent / "results.md")
    # A: SR 75 % and 25 % over its two seeds -> 50.0 +- 35.4 (sample SD); 2 of 3 seeds in; ATS
    # 51 and 50 steps (the successes of episodes 0-2 and of episode 0)
    assert "| A | 2/3 | 50.0 ± 35.4 | 12.5 ± 17.7 | 0.0 ± 0.0 | 37.5 ± 53.0 |" in text
    assert "| *paper: A* | | 81.2 ± 1.2 | ~15 |" in text  # stated and derived values
    assert "| B | 1/1 | 100.0 | 0.0 |" in text  # one seed: the mean alone
    assert "| C | 0/1 | not in the logs yet |" in text  # named, never evaluated: still a row
    assert "| P | — | 50.0 | 0.0 | 0.0 | 50.0 |" in text  # a planner: no training seeds
    # Table 9's ASDT: the mean in-process time per decision of the models with timings
    assert (
        "| A | 2/3 | 50.0 ± 35.4 | 12.5 ± 17.7 | 0.0 ± 0.0 | 37.5 ± 53.0 | 50.5 ± 0.7 | 2.0 |"
        in text
    )
    # the ROS path: its own episodes and the filter's interventions per episode
    assert "| B | mission_1 | 1/1 | 50.0 | 50.0 | 0.0 | 3.0 |" in text
    # a derived model beside its source: mission_1 with ASDT (no paper row), then SR everywhere
    compact = text.split("CMP\n")[1].split("\nMISSING")[0]
    assert "| B | 1/1 | 100.0 | 0.0 | 0.0 | 0.0 | 51.5 | n/a |" in compact
    a_row = "| A | 2/3 | 50.0 ± 35.4 | 12.5 ± 17.7 | 0.0 ± 0.0 | 37.5 ± 53.0 | 50.5 ± 0.7 | 2.0 |"
    assert a_row in compact
    assert "*paper" not in compact
    assert "| B | 1/1 | 100.0 | — | — | — | — | — |" in compact  # mission_1 .. forest
    missing = text.split("MISSING\n")[1].split("\nSRC")[0]
    assert missing.splitlines() == ["- A: A2", "- C: C0"]
    assert "{{" not in text and (data.parent / "results.md").read_text() == text


def test_episode_logs_read_back_from_gzip(data):
    recs = load_records(data / "eval/a0.jsonl.gz")
    assert [r.outcome for r in recs] == ["success"] * 3 + ["collision"]


def test_the_committed_results_document_is_what_its_logs_give(tmp_path):
    """docs/results.md must be regenerated (scripts/reproduce_results.sh) whenever its logs,
    spec or template change; the figure is written to a copy of the data directory."""
    work = tmp_path / "docs/results"
    shutil.copytree(DATA, work / "data")
    out = tmp_path / "docs/results.md"
    readme = tmp_path / "README.md"
    shutil.copy(REPO / "README.md", readme)
    assert main([str(work / "data/results.yaml"), "--out", str(out), "--readme", str(readme)]) == 0
    assert (work / "convergence.png").stat().st_size > 0
    stale = "is stale: run bash scripts/reproduce_results.sh"
    assert out.read_text() == (REPO / "docs/results.md").read_text(), f"docs/results.md {stale}"
    assert readme.read_text() == (REPO / "README.md").read_text(), f"README's results {stale}"


def test_the_readme_block_is_replaced_between_its_markers_only(data, tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text(f"intro\n{README_BEGIN}\nold table\n{README_END}\nrest\n")
    build(data / "results.yaml", data.parent / "results.md", readme)
    text = readme.read_text()
    assert text.startswith(f"intro\n{README_BEGIN}\n| method |")
    assert text.endswith(f"\n{README_END}\nrest\n") and "old table" not in text
    assert "| A | 2/3 | 50.0 ± 35.4 |" in text
    readme.write_text("no markers\n")
    with pytest.raises(ValueError, match="results:begin"):
        build(data / "results.yaml", data.parent / "results.md", readme)
