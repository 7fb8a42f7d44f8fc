"""Locating the repository's files (``config/sim.yaml``, ``scenarios/*.yaml``) from Python.

The trainer reads the same config and scenario files as the ROS nodes. The repository root (the
catkin package ``uav_fusion_nav``) is found, in this order:

1. the environment variable ``UFN_ROOT``, if set (it must contain ``package.xml``);
2. walking up from this file to the first directory whose ``package.xml`` names the package
   ``uav_fusion_nav`` (works for the editable install the setup script makes);
3. the entries of ``ROS_PACKAGE_PATH`` (set by ``source .catkin_ws/devel/setup.bash``), and one
   level below each, for such a ``package.xml``.

This module imports neither the C++ simulator nor ROS.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

PACKAGE_NAME = "uav_fusion_nav"
ROOT_ENV_VAR = "UFN_ROOT"
SCENARIO_SUFFIXES = (".yaml", ".yml")

_NAME_RE = re.compile(r"<name>\s*([^<\s]+)\s*</name>")


def _is_package_root(directory: Path) -> bool:
    """Whether ``directory`` holds the ``package.xml`` of ``uav_fusion_nav``."""
    manifest = directory / "package.xml"
    if not manifest.is_file():
        return False
    try:
        match = _NAME_RE.search(manifest.read_text(encoding="utf-8", errors="replace"))
    except OSError:
        return False
    return match is not None and match.group(1) == PACKAGE_NAME


def repo_root() -> Path:
    """Returns the repository root, the directory holding ``uav_fusion_nav``'s ``package.xml``.

    Returns:
        The absolute, resolved root directory.

    Raises:
        FileNotFoundError: ``UFN_ROOT`` is set but has no ``package.xml``, or no root was found.
    """
    env = os.environ.get(ROOT_ENV_VAR)
    if env:
        root = Path(env).expanduser().resolve()
        if not (root / "package.xml").is_file():
            raise FileNotFoundError(
                f"{ROOT_ENV_VAR}={env!r} is not the uav_fusion_nav repository root "
                f"(no package.xml in {root})"
            )
        return root
    here = Path(__file__).resolve()
    for directory in here.parents:
        if _is_package_root(directory):
            return directory
    for entry in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
        if not entry:
            continue
        base = Path(entry).expanduser()
        candidates = [base]
        if base.is_dir():
            candidates += sorted(p for p in base.iterdir() if p.is_dir())
        for candidate in candidates:
            if _is_package_root(candidate):
                return candidate.resolve()
    raise FileNotFoundError(
        f"cannot find the {PACKAGE_NAME} repository root: set {ROOT_ENV_VAR} to the directory "
        f"holding its package.xml (searched upwards from {here} and ROS_PACKAGE_PATH)"
    )


def config_dir() -> Path:
    """Returns ``<root>/config``."""
    return repo_root() / "config"


def scenarios_dir() -> Path:
    """Returns ``<root>/scenarios``."""
    return repo_root() / "scenarios"


def default_sim_config() -> Path:
    """Returns the path of the default simulator config, ``<root>/config/sim.yaml``.

    Raises:
        FileNotFoundError: The file does not exist.
    """
    path = config_dir() / "sim.yaml"
    if not path.is_file():
        raise FileNotFoundError(f"default simulator config not found: {path}")
    return path


def available_scenarios() -> list[str]:
    """Returns the names of the shipped scenarios, sorted: ``scenarios/*.yaml`` without suffix,
    and ``FAMILY/NAME`` for the files in its folders (``broad/clutter``, ``validation/forest``)."""
    directory = scenarios_dir()
    if not directory.is_dir():
        return []
    return sorted(
        p.relative_to(directory).with_suffix("").as_posix()
        for p in directory.rglob("*")
        if p.is_file() and p.suffix in SCENARIO_SUFFIXES
    )


def resolve_scenario(scenario: str | os.PathLike[str]) -> Path:
    """Resolves a scenario given by name or by path to an existing file.

    A value that names an existing file (absolute, or relative to the working directory) is used
    as is. Otherwise a bare name such as ``"mission_1"`` (or ``"mission_1.yaml"``) is looked up in
    ``<root>/scenarios``, as is a name under one of its folders (``"validation/forest"``).

    Args:
        scenario: Scenario name (``"training"``, ``"mission_1"``, ...) or path to a scenario file.

    Returns:
        The absolute path of the scenario file.

    Raises:
        FileNotFoundError: No such file; the message lists the available scenario names.
    """
    path = Path(scenario).expanduser()
    if path.is_file():
        return path.resolve()
    text = os.fspath(scenario)
    if text and not path.is_absolute():
        # A name, or a name under a family folder ("validation/forest"), in <root>/scenarios.
        stem = path.with_suffix("") if path.suffix in SCENARIO_SUFFIXES else path
        for suffix in SCENARIO_SUFFIXES:
            candidate = scenarios_dir() / f"{stem}{suffix}"
            if candidate.is_file():
                return candidate.resolve()
    names = ", ".join(available_scenarios()) or "(none)"
    raise FileNotFoundError(
        f"unknown scenario {text!r}: not a file, and not a name in {scenarios_dir()}; "
        f"available scenarios: {names}"
    )


def resolve_config(config: str | os.PathLike[str] | None) -> Path:
    """Resolves the simulator config path; ``None`` gives the default ``config/sim.yaml``.

    Args:
        config: Path to a simulator config file, or ``None``.

    Returns:
        The absolute path of the config file.

    Raises:
        FileNotFoundError: The file does not exist.
    """
    if config is None:
        return default_sim_config()
    path = Path(config).expanduser()
    if not path.is_file():
        raise FileNotFoundError(f"simulator config not found: {path}")
    return path.resolve()


def master_port(pid: int | None = None) -> int:
    """The port of the private ROS master of process ``pid`` (default: this one), 11312-13311:
    parallel ROS-path evaluations (sweep cells, one process each) never share a master."""
    return 11311 + 1 + ((os.getpid() if pid is None else pid) % 2000)
