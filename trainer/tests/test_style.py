"""The repository's formatting and lint rules hold for every tracked source file.

Python: ruff.toml at the repository root (lint and format). C++: .clang-format (Google style,
100 columns). The tools are the versions catkin_ws_setup.sh installs (ruff into the venv,
clang-format from Debian). A failure prints what to run to fix it.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _tracked(*patterns: str) -> list[str]:
    out = subprocess.run(
        ["git", "ls-files", *patterns], cwd=ROOT, capture_output=True, text=True, check=True
    )
    return out.stdout.split()


def _ruff() -> str:
    exe = Path(sys.executable).with_name("ruff")
    if not exe.exists():
        pytest.fail(f"ruff is not installed next to {sys.executable}: run catkin_ws_setup.sh")
    return str(exe)


def test_python_is_lint_clean_and_formatted():
    files = _tracked("*.py")
    assert files, "no tracked Python files found"
    lint = subprocess.run([_ruff(), "check", *files], cwd=ROOT, capture_output=True, text=True)
    assert lint.returncode == 0, f"ruff check failed (fix: ruff check --fix):\n{lint.stdout}"
    fmt = subprocess.run(
        [_ruff(), "format", "--check", *files], cwd=ROOT, capture_output=True, text=True
    )
    assert fmt.returncode == 0, f"not ruff-formatted (fix: ruff format FILE):\n{fmt.stdout}"


def test_cpp_is_clang_formatted():
    exe = shutil.which("clang-format")
    if exe is None:
        pytest.fail("clang-format is not installed: run catkin_ws_setup.sh")
    files = _tracked("*.cpp", "*.h")
    assert files, "no tracked C++ files found"
    res = subprocess.run(
        [exe, "--dry-run", "-Werror", *files], cwd=ROOT, capture_output=True, text=True
    )
    bad = sorted({line.split(":")[0] for line in res.stderr.splitlines() if ": error:" in line})
    assert (
        res.returncode == 0
    ), f"{len(bad)} C++ files are not clang-formatted (fix: clang-format -i FILE): {bad}"
