"""The evaluation harness (paper section 4.3): any exported model or classical planner on any
scenario file, in-process or through the ROS stack, with the paper's metrics, tables and figures.

Episodes are ``(scenario, seed, index)`` with ``index = 0 .. episodes-1``: the C++ simulator
generates each from those three alone, so every method, and both execution paths, fly exactly the
same episodes (start, goal, obstacle layout, sensor noise).

- In-process: :class:`UavFusionNavEnv` instances (the C++ simulator through the bindings) stepped
  together so the model runs batched; the deployment files themselves (``actor.pt``,
  ``depth_encoder.pt``, batched in PyTorch) or the C++ planners (the core's Decider,
  ``uav_fusion_nav_sim.Decider``) decide. Decision time (ASDT) is measured separately on the
  core's Decider at batch size 1, as a deployment decides.
- ROS-in-the-loop: ``roslaunch uav_fusion_nav sim_navigation.launch`` (lockstep, the full nodelet
  stack) per (method, scenario, seed); the sim's episode log gives the outcomes, a listener
  counts safety-filter interventions and decision times (``decision_stats``).

``--sim-set KEY=VALUE`` overlays dotted keys on the sim config (:func:`merged_sim_config`, checked
by the C++ parser before any episode) for both paths; ``--tag NAME=VALUE`` labels every record
(``EpisodeRecord.tags``), and records tagged ``axis`` and ``level`` give robustness curves
(``report.write_robustness``).
"""

from __future__ import annotations

import bisect
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from .envs import UavFusionNavEnv
from .evaluate import torchscript_policy
from .paths import default_sim_config, master_port, repo_root
from .records import (
    EpisodeRecord,
    clearance_or_none,
    episode_metrics,
    load_records,
    load_timings,
    save_timings,
)
from .report import summarise, tables_markdown, write_report

__all__ = [
    "Method",
    "merged_sim_config",
    "overlay_sim_config",
    "parse_assignments",
    "parse_method",
    "run_in_process",
    "run_ros",
]

PLANNERS = ("apf", "dwa")
#: The feasibility oracle (oracle_planner.h): plans on the true layout and tracks the path; its
#: success rate is the ceiling of every results table. In-process only (it reads the world).
ORACLE = "oracle"


@dataclass(frozen=True)
class Method:
    """A decision maker: an exported model directory, a classical planner or the oracle."""

    name: str  #: label in tables and figures
    kind: str  #: "model", "planner" or "oracle"
    target: str  #: model directory, or "apf" / "dwa" / "oracle"

    @property
    def sensors(self) -> str:
        """The observation keys the method reads."""
        if self.kind in ("planner", "oracle"):
            return "lidar"
        return json.loads((Path(self.target) / "manifest.json").read_text())["sensors"]


def parse_method(spec: str) -> Method:
    """``apf`` / ``dwa`` / ``oracle``, a model directory, or ``NAME=DIR`` (a model under another
    label)."""
    if spec in PLANNERS:
        return Method(spec.upper(), "planner", spec)
    if spec == ORACLE:
        return Method("Oracle", "oracle", ORACLE)
    name, _, path = spec.rpartition("=")
    p = Path(path)
    if not (p / "manifest.json").exists():
        raise FileNotFoundError(
            f"method {spec!r}: no {p / 'manifest.json'} (and not apf, dwa or oracle)"
        )
    if not name:
        m = json.loads((p / "manifest.json").read_text())
        name = {"sacp": "SAC-P", "sac": "SAC", "td3": "TD3", "ddpg": "DDPG", "ppo": "PPO"}.get(
            m.get("algo", ""), p.name
        )
        if m.get("sensors", "fusion") != "fusion":
            name += f" ({m['sensors']})"
    return Method(name, "model", str(p))


_model_configs: tempfile.TemporaryDirectory | None = None  # sim_config_for's files, made on use
_merged_configs: tempfile.TemporaryDirectory | None = None  # merged_sim_config's files


def parse_assignments(items: Sequence[str], option: str, yaml_values: bool) -> dict[str, Any]:
    """``NAME=VALUE`` items (``--sim-set``, ``--tag``) -> {name: value}, in order, a later item
    replacing an earlier one. ``yaml_values``: each value read as a YAML scalar or list
    (``2`` -> 2, ``[1, 3]`` -> [1, 3], ``true`` -> True; ``1e-3``, which YAML 1.1 reads as text,
    -> 0.001); else kept as text. ValueError naming the item when it has no ``=`` or no name."""
    import yaml

    out: dict[str, Any] = {}
    for item in items:
        name, eq, value = item.partition("=")
        name = name.strip()
        if not eq or not name or any(not part for part in name.split(".")):
            raise ValueError(f"{option} {item!r}: expected NAME=VALUE")
        if yaml_values:
            try:
                parsed = yaml.safe_load(value)
            except yaml.YAMLError as e:
                raise ValueError(f"{option} {item!r}: the value is not YAML ({e})") from None
            if isinstance(parsed, str):
                try:
                    parsed = float(parsed)
                except ValueError:
                    pass
            out[name] = parsed
        else:
            out[name] = value
    return out


def overlay_sim_config(cfg: dict[str, Any], sets: dict[str, Any]) -> dict[str, Any]:
    """A copy of the sim config mapping ``cfg`` with each dotted key of ``sets`` set
    (``{"wind.mean_mps": 2}`` -> ``cfg["wind"]["mean_mps"] = 2``; missing sections made). Whether
    a key exists is the C++ parser's to say (:func:`merged_sim_config`); ValueError where a
    key's section is a value, not a mapping."""
    import copy

    out = copy.deepcopy(cfg)
    for key, value in sets.items():
        *sections, leaf = key.split(".")
        node = out
        for depth, section in enumerate(sections):
            node = node.setdefault(section, {})
            if not isinstance(node, dict):
                head = ".".join(sections[: depth + 1])
                raise ValueError(
                    f"--sim-set {key}: {head} is a value in the sim config, not a section"
                )
        node[leaf] = value
    return out


def merged_sim_config(sim_config: str | os.PathLike[str] | None, sets: dict[str, Any]) -> str:
    """The sim config file ``sim_config`` (default config/sim.yaml) with ``sets`` (dotted
    keys, :func:`overlay_sim_config`) applied, written to a temporary file whose path is returned
    (the file itself where ``sets`` is empty). The merged text is parsed by the C++ core's parser
    (``uav_fusion_nav_sim.parse_sim_config``, the one the bindings and the nodelets use) first:
    an unknown key, a mistyped or out-of-range value is a ValueError with its message, which
    names the key."""
    import uav_fusion_nav_sim as sim
    import yaml

    path = str(sim_config or default_sim_config())
    if not sets:
        return path
    cfg = yaml.safe_load(Path(path).read_text()) or {}
    text = yaml.safe_dump(overlay_sim_config(cfg, sets), sort_keys=False)
    try:
        sim.parse_sim_config(text)
    except ValueError as e:  # sim.ConfigError: "FIELD: <string>: field 'FIELD' ..."
        field = str(e).split(":", 1)[0].strip()
        named = [
            k for k in sets if k == field or k.startswith(field + ".") or field.startswith(k + ".")
        ]
        given = " ".join(f"{k}={sets[k]}" for k in named or sets)
        raise ValueError(f"--sim-set {given}: refused by the sim config parser: {e}") from None
    global _merged_configs
    if _merged_configs is None:
        _merged_configs = tempfile.TemporaryDirectory(prefix="ufn_sim_set_")
    out = Path(_merged_configs.name) / f"{len(os.listdir(_merged_configs.name))}_sim.yaml"
    out.write_text(
        f"# {path} with --sim-set {' '.join(f'{k}={v}' for k, v in sets.items())}\n" + text
    )
    return str(out)


def sim_config_for(method: Method, sim_config: str | None) -> str:
    """The sim config file a method is evaluated in-process on: ``sim_config`` (default
    config/sim.yaml), and for a model with the observation memory its manifest records (LiDAR
    frames, track lags, goal guide: ``uav_fusion_nav_sim.model_observation``, the C++ reader) in
    place of the file's, as the decision nodelets build it from the manifest. The vehicle
    (sensors, limits, decision period) stays the file's; the model's start-up check
    (``make_policy``) compares it.
    """
    import uav_fusion_nav_sim as sim
    import yaml

    path = sim_config or str(default_sim_config())
    if method.kind != "model":
        return path
    want = sim.model_observation(str(Path(method.target) / "manifest.json"))
    have = sim.load_sim_config(path)
    memory = {
        "lidar_frames": int(want["lidar_frames"]),
        "track_lags": list(want["track_lags"]),
        "guide": dict(want["guide"]),
    }
    if {
        "lidar_frames": have.lidar_frames,
        "track_lags": list(have.track_lags),
        "guide": dict(have.guide),
    } == memory:
        return path
    cfg = yaml.safe_load(Path(path).read_text()) or {}
    cfg.setdefault("observation", {}).update(memory)
    global _model_configs
    if _model_configs is None:
        _model_configs = tempfile.TemporaryDirectory(prefix="ufn_model_sim_")
    out = Path(_model_configs.name) / f"{len(os.listdir(_model_configs.name))}_sim.yaml"
    out.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return str(out)


def make_decider(method: Method, sim_config: Any) -> Any:
    """The C++ core's Decider of a model or planner (``uav_fusion_nav_sim.Decider``), the one the
    decision nodelets run."""
    import uav_fusion_nav_sim as sim

    if method.kind == "planner":
        planners = str(repo_root() / "config/planners.yaml")
        return sim.Decider(method.target, sim_config, planners=planners)
    return sim.Decider("policy", sim_config, model_dir=str(Path(method.target).resolve()))


def make_policy(
    method: Method, sim_config: Any, core_decider: bool = False
) -> Callable[[dict[str, np.ndarray]], np.ndarray]:
    """Batch policy: env observation dict -> actions in [-1, 1]. A planner is the core's Decider;
    a model runs its TorchScript files in PyTorch, batched over the envs in flight (the depth CNN
    at batch 8 costs far less than 8 batch-1 calls), and gives the bound Decider's commands to
    about 1e-6 (trainer/tests/test_harness.py). ``core_decider``: a model decides through the
    core's Decider too, one observation at a time as the decision nodelets do (LibTorch, the
    model optimised at batch 1): the ROS path's commands to the last bit, on any CPU, in 1.1-1.5x
    the time (mission_1, 16 episodes, 8 in flight: 2.1-2.2 s against 1.4-2.0 s)."""
    if method.kind == "planner":
        decider = make_decider(method, sim_config)
        return lambda obs: decider.act(obs["lidar"], obs["state"])
    # the policy nodelet's start-up check, on the in-process path too (either decider)
    mismatches = sim_config.model_mismatches(str(Path(method.target) / "manifest.json"))
    if mismatches:
        raise ValueError(
            f"method {method.name}: the model was trained on another vehicle or sensor setup "
            f"than the sim config gives ({'; '.join(mismatches)}); evaluate it with its run's "
            "sim.yaml (--sim-config RUN/sim.yaml)"
        )
    if core_decider:
        decider = make_decider(method, sim_config)
        return lambda obs: decider.act(obs["lidar"], obs["state"], depth=obs.get("depth"))
    return torchscript_policy(Path(method.target))


def _stack(obs_list: Sequence[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    return {k: np.stack([o[k] for o in obs_list]) for k in obs_list[0]}


def run_in_process(
    method: Method,
    scenario: str,
    seed: int,
    episodes: int,
    num_envs: int = 8,
    trajectories: int = 0,
    sim_config: str | None = None,
    progress: Callable[[int], None] | None = None,
    core_decider: bool = False,
) -> list[EpisodeRecord]:
    """Episodes ``0..episodes-1`` of ``(scenario, seed)``; the first ``trajectories`` episodes
    keep their path and obstacle layout. ``progress(n)`` is called as episodes finish.
    ``core_decider``: models decide as the nodelets do (``make_policy``)."""
    cfg_path = sim_config_for(method, sim_config)
    envs = [
        UavFusionNavEnv(scenario=scenario, config=cfg_path, sensors="fusion")
        for _ in range(min(num_envs, episodes))
    ]
    if method.kind == ORACLE:
        import uav_fusion_nav_sim as sim

        oracles = [sim.Oracle(envs[0].sim_config) for _ in envs]

        def policy(_obs: dict[str, np.ndarray]) -> np.ndarray:
            return np.array([oracles[i].act(envs[i].simulator) for i in active], np.float32)

    else:
        policy = make_policy(method, envs[0].sim_config, core_decider)
        oracles = []
    next_index = 0
    slots: list[dict[str, Any]] = []
    for i, env in enumerate(envs):
        obs, _ = env.reset(seed=seed, options={"episode_index": next_index})
        if oracles:
            oracles[i].reset(env.simulator)
        slots.append({"index": next_index, "obs": obs, "traj": []})
        next_index += 1
    records: list[EpisodeRecord] = []
    active = list(range(len(envs)))
    while active:
        actions = policy(_stack([slots[i]["obs"] for i in active]))
        still = []
        for row, i in enumerate(active):
            env, slot = envs[i], slots[i]
            sim = env.simulator
            if slot["index"] < trajectories:
                slot["traj"].append([round(v, 3) for v in sim.uav_state()[:2]])
            obs, _, terminated, truncated, info = env.step(actions[row])
            slot["obs"] = obs
            if not (terminated or truncated):
                still.append(i)
                continue
            ep = sim.episode()
            rec = EpisodeRecord(
                method=method.name,
                scenario=Path(scenario).stem,
                seed=seed,
                episode=slot["index"],
                outcome=info["outcome"],
                steps=sim.step_count,
                path_length_m=float(sim.path_length_m),
                episode_return=float(sim.episode_return),
                final_distance_m=round(float(info["distance_to_goal_m"]), 3),
                start=list(ep["start"]),
                goal=list(ep["goal"]),
                min_clearance_m=clearance_or_none(sim.min_clearance_m),
            )
            if slot["index"] < trajectories:
                rec.trajectory = slot["traj"] + [[round(v, 3) for v in sim.uav_state()[:2]]]
                rec.obstacles = ep["obstacles"]
            records.append(rec)
            if progress:
                progress(1)
            if next_index < episodes:
                slot.update(index=next_index, traj=[])
                slot["obs"], _ = env.reset(options={"episode_index": next_index})
                if oracles:
                    oracles[i].reset(env.simulator)
                next_index += 1
                still.append(i)
        active = still
    for env in envs:
        env.close()
    return sorted(records, key=lambda r: r.episode)


def decision_times_ms(
    method: Method, scenario: str, seed: int, decisions: int = 200, sim_config: str | None = None
) -> np.ndarray:
    """Wall time of single decisions (after 20 warm-up calls), in milliseconds, on the
    observations of the method's own episodes: the core's Decider, as a deployment decides."""
    cfg_path = sim_config_for(method, sim_config)
    env = UavFusionNavEnv(scenario=scenario, config=cfg_path, sensors="fusion")
    decider = make_decider(method, env.sim_config)
    obs, _ = env.reset(seed=seed, options={"episode_index": 0})
    times = []
    for k in range(decisions + 20):
        t0 = time.perf_counter()
        a = decider.act(obs["lidar"][None], obs["state"][None], depth=obs["depth"][None])
        dt = time.perf_counter() - t0
        if k >= 20:
            times.append(1e3 * dt)
        obs, _, term, trunc, _ = env.step(a[0])
        if term or trunc:
            obs, _ = env.reset()
    env.close()
    return np.asarray(times)


# -- ROS-in-the-loop --------------------------------------------------------------------------


@contextmanager
def private_master():
    """Starts ``rosmaster --core`` on :func:`master_port` and yields ``(port, env)``, ``env``
    being this process's environment pointing ROS_MASTER_URI at it; stops the master on exit."""
    if shutil.which("roslaunch") is None:
        raise RuntimeError("roslaunch not found: source .catkin_ws/devel/setup.bash first")
    port = master_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}")
    quiet = {"env": env, "stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    master = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], **quiet)
    try:
        yield port, env
    finally:
        master.terminate()
        master.wait(timeout=10)


def sim_navigation_command(
    port: int,
    scenario: str,
    seed: int,
    episodes: int,
    log_dir: Path,
    safety: bool,
    planner: str = "policy",
    model_dir: Path | None = None,
    config: Path | None = None,
) -> list[str]:
    """``roslaunch`` of sim_navigation.launch (lockstep) on the master of ``port``: the sim's
    episode log goes to ``log_dir``/episodes.jsonl; ``config`` the sim config of the sim and the
    stack (default the launch file's, config/sim.yaml)."""
    if Path(scenario).is_file():  # a file here: the sim node runs in another directory
        scenario = str(Path(scenario).resolve())
    args = [
        "roslaunch",
        "-p",
        str(port),
        "uav_fusion_nav",
        "sim_navigation.launch",
        f"scenario:={scenario}",
        f"seed:={seed}",
        f"episodes:={episodes}",
        f"log_dir:={log_dir}",
        f"safety:={'true' if safety else 'false'}",
    ]
    if planner != "policy":
        args.append(f"planner:={planner}")
    if model_dir is not None:
        args.append(f"model_dir:={Path(model_dir).resolve()}")
    if config is not None:
        args.append(f"config:={Path(config).resolve()}")
    return args


def run_ros(
    method: Method,
    scenario: str,
    seed: int,
    episodes: int,
    safety: bool = True,
    timeout_s: float = 1800.0,
    log: Path | None = None,
    launch_args: tuple[str, ...] = (),
    config: str | os.PathLike[str] | None = None,
) -> list[EpisodeRecord]:
    """Flies the episodes through ``sim_navigation.launch`` (lockstep, the nodelet stack) and
    returns their records, with safety interventions and decision times per episode.
    ``launch_args``: more ``name:=value`` for the launch file (e.g. ``sim_in_stack:=true``);
    ``config``: the sim config of the sim and the stack (``config:=``; default the launch
    file's, config/sim.yaml), e.g. a :func:`merged_sim_config` file."""
    if method.kind == ORACLE:
        raise ValueError("the oracle reads the true layout: it runs in-process only")
    tmp = Path(tempfile.mkdtemp(prefix="ufn_eval_ros_"))
    planner = method.target if method.kind == "planner" else "policy"
    model_dir = None if method.kind == "planner" else Path(method.target)
    # The master first, then the listener, then the stack: the listener is subscribed (known to
    # the master) before any node publishes, so it connects to each publisher as it appears.
    with private_master() as (port, env):
        args = sim_navigation_command(
            port,
            scenario,
            seed,
            episodes,
            tmp,
            safety,
            planner,
            model_dir,
            Path(config) if config is not None else None,
        ) + list(launch_args)
        ready = tmp / "listener_ready"
        listener = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "uav_fusion_nav_trainer.ros_listener",
                str(tmp / "steps.jsonl"),
                str(ready),
            ],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        try:
            deadline = time.monotonic() + 60.0
            while not ready.exists():
                if listener.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError(f"the ROS listener did not start (exit {listener.poll()})")
                time.sleep(0.05)
            with (log or tmp / "roslaunch.log").open("w") as f:
                proc = subprocess.run(
                    args, env=env, stdout=f, stderr=subprocess.STDOUT, timeout=timeout_s
                )
            time.sleep(0.5)  # let the listener write what it has received
        finally:
            listener.terminate()
            listener.wait(timeout=10)
    if proc.returncode != 0:
        raise RuntimeError(f"roslaunch exited with {proc.returncode}; see {log or tmp}")
    if not (tmp / "episodes.jsonl").exists():  # a node refused to start: say what it said
        said = (log or tmp / "roslaunch.log").read_text(errors="replace").splitlines()
        fatal = [s for s in said if "FATAL" in s or "refuses" in s] or said[-5:]
        raise RuntimeError(
            f"the ROS sim logged no episode ({scenario}, seed {seed}); roslaunch said:\n"
            + "\n".join(fatal[:5])
        )
    lines = (tmp / "episodes.jsonl").read_text().splitlines()
    ends = sorted(
        (float(j["end_stamp_s"]), int(j["episode_index"])) for j in map(json.loads, lines)
    )
    per_ep: dict[int, dict[str, list]] = {}
    steps_file = tmp / "steps.jsonl"
    if steps_file.exists():
        end_stamps = [e for e, _ in ends]
        for line in steps_file.read_text().splitlines():
            s = json.loads(line)
            k = bisect.bisect_left(end_stamps, s["t"] - 1e-6)  # first episode ending at/after it
            if k == len(ends):
                continue  # after the last episode (nothing the sim logged)
            d = per_ep.setdefault(ends[k][1], {"modified": [], "ms": []})
            if "modified" in s:
                d["modified"].append(s["modified"])
            if "ms" in s:
                d["ms"].append(s["ms"])
    import uav_fusion_nav_sim as sim

    records = []
    for n, line in enumerate(lines, 1):
        j = sim.read_episode_summary(line, f"{tmp / 'episodes.jsonl'} line {n}")  # core schema
        idx = j["episode_index"]
        d = per_ep.get(idx, {"modified": [], "ms": []})
        records.append(
            EpisodeRecord(
                method=method.name,
                scenario=Path(scenario).stem,
                seed=j["seed"],
                episode=idx,
                outcome=j["outcome"],
                steps=j["steps"],
                path_length_m=j["path_length_m"],
                episode_return=j["return"],
                final_distance_m=j["final_distance_m"],
                path="ros",
                safety_interventions=int(sum(d["modified"])),  # pass-through: measured too
                decision_ms=[round(x, 3) for x in d["ms"]] or None,
                min_clearance_m=clearance_or_none(j["min_clearance_m"]),
            )
        )
    shutil.rmtree(tmp, ignore_errors=True)
    return sorted(records, key=lambda r: r.episode)


def set_threads() -> None:
    """One LibTorch/BLAS thread: the harness measures what one core does."""
    torch.set_num_threads(1)


# -- command line ----------------------------------------------------------------------------


def build_parser():
    """The command line of ``uav-fusion-eval``."""
    import argparse

    p = argparse.ArgumentParser(
        prog="uav-fusion-eval",
        description="Evaluates exported models and classical planners on scenario files "
        "(paper section 4.3): per-episode JSONL, summary CSV, Markdown tables and figures.",
    )
    p.add_argument(
        "--methods",
        "--models",
        "--model",
        nargs="+",
        default=["models/sacp_fusion"],
        help="model directories (NAME=DIR to relabel) and/or apf, dwa, oracle (the feasibility "
        "ceiling, in-process only)",
    )
    p.add_argument("--scenarios", nargs="+", default=["mission_1"], help="names or YAML paths")
    p.add_argument("--seeds", nargs="+", type=int, default=[0])
    p.add_argument("--episodes", type=int, default=100, help="episodes per (scenario, seed)")
    p.add_argument("--out", type=Path, default=None, help="output directory (results/NAME)")
    p.add_argument(
        "--path",
        choices=["in-process", "ros", "both"],
        default="in-process",
        help="execution path; both also writes paths_check.md",
    )
    p.add_argument("--no-safety", action="store_true", help="ROS path: safety filter off")
    p.add_argument("--trajectories", type=int, default=3, help="episodes per group to trace")
    p.add_argument("--num-envs", type=int, default=8, help="in-process episodes in flight")
    p.add_argument(
        "--core-decider",
        action="store_true",
        help="in-process: models decide through the C++ core's Decider one observation at a "
        "time, as the decision nodelets do (the ROS path's commands to the last bit; slower), "
        "not batched in PyTorch",
    )
    p.add_argument(
        "--sim-config",
        type=Path,
        default=None,
        help="simulator config (default config/sim.yaml), e.g. a longer T_max; the ROS path "
        "passes it to the launch file as config:=",
    )
    p.add_argument(
        "--sim-set",
        nargs="+",
        action="extend",
        default=[],
        metavar="KEY=VALUE",
        help="dotted keys overlaid on the sim config (values read as YAML), e.g. "
        "wind.mean_mps=2 lidar.noise_std_m=0.1; checked by the C++ parser before any episode; "
        "both paths",
    )
    p.add_argument(
        "--tag",
        nargs="+",
        action="extend",
        default=[],
        metavar="NAME=VALUE",
        help="stored in every episode record (tags), to group merged runs; axis=A level=X "
        "[unit=U] make robustness curves",
    )
    p.add_argument(
        "--curves",
        action="extend",
        type=lambda s: [a for a in s.split(",") if a],
        default=None,
        metavar="AXIS[,AXIS...]",
        help="robustness curves (robustness_AXIS.png, robustness.md) of these axes (the records' "
        "tag axis, x = tag level); default: every axis the records are tagged with",
    )
    p.add_argument(
        "--timing-decisions", type=int, default=200, help="batch-1 decisions timed (0: skip)"
    )
    p.add_argument("--report-only", action="store_true", help="redraw from OUT/episodes.jsonl")
    p.add_argument(
        "--merge",
        nargs="+",
        type=Path,
        default=None,
        help="with --report-only: combine these runs' episodes.jsonl and timings.json into OUT",
    )
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``uav-fusion-eval``."""
    import shlex

    from tqdm import tqdm

    args = build_parser().parse_args(argv)
    set_threads()
    command = "uav-fusion-eval " + " ".join(shlex.quote(a) for a in (argv or sys.argv[1:]))
    if args.report_only:
        if args.out is None:
            raise SystemExit("--report-only needs --out")
        if args.sim_set or args.tag:
            raise SystemExit("--sim-set and --tag apply to runs, not to --report-only")
        records, timings = [], {}
        for d in args.merge or [args.out]:
            records += load_records(d / "episodes.jsonl")
            timings.update(load_timings(d / "timings.json"))
        args.out.mkdir(parents=True, exist_ok=True)
        if args.merge:
            with (args.out / "episodes.jsonl").open("w") as f:
                f.writelines(r.to_json() + "\n" for r in records)
            save_timings(args.out / "timings.json", timings)
        try:
            written = write_report(args.out, records, timings, command, curves=args.curves)
        except ValueError as e:  # --curves of an axis the records lack, a level not a number
            raise SystemExit(f"uav-fusion-eval: {e}") from None
        print((args.out / "tables.md").read_text())
        if written:
            print(f"[eval] robustness curves: {', '.join(str(p) for p in written)}")
        return 0
    try:  # before any episode: a bad key fails with the C++ parser's message naming it
        tags = parse_assignments(args.tag, "--tag", yaml_values=False)
        sets = parse_assignments(args.sim_set, "--sim-set", yaml_values=True)
        sim_config = merged_sim_config(args.sim_config, sets) if sets else args.sim_config
    except ValueError as e:
        raise SystemExit(f"uav-fusion-eval: {e}") from None
    sim_config = str(sim_config) if sim_config else None
    if args.curves and any(a != tags.get("axis") for a in args.curves):
        raise SystemExit(
            f"--curves {','.join(args.curves)}: this run's records are tagged "
            f"axis={tags.get('axis')} (--tag axis=NAME level=X)"
        )
    methods = [parse_method(m) for m in args.methods]
    if args.path != "in-process" and any(m.kind == ORACLE for m in methods):
        raise SystemExit("--methods oracle runs in-process only (it reads the true layout)")
    paths = ["in-process", "ros"] if args.path == "both" else [args.path]
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        jsonl = (args.out / "episodes.jsonl").open("w")
        if sets:  # the merged config the episodes flew, for the record
            shutil.copyfile(sim_config, args.out / "sim_config.yaml")
    records: list[EpisodeRecord] = []
    timings: dict[tuple[str, str, str], list[float]] = {}
    total = len(methods) * len(args.scenarios) * len(args.seeds) * args.episodes * len(paths)
    bar = tqdm(total=total, unit="ep", desc="eval", smoothing=0.05)
    for path in paths:
        for method in methods:
            for scenario in args.scenarios:
                for seed in args.seeds:
                    bar.set_postfix_str(f"{path} {method.name} {Path(scenario).stem} s{seed}")
                    if path == "ros":
                        recs = run_ros(
                            method,
                            scenario,
                            seed,
                            args.episodes,
                            not args.no_safety,
                            config=sim_config,
                        )
                        bar.update(len(recs))
                    else:
                        recs = run_in_process(
                            method,
                            scenario,
                            seed,
                            args.episodes,
                            args.num_envs,
                            args.trajectories,
                            sim_config=sim_config,
                            progress=bar.update,
                            core_decider=args.core_decider,
                        )
                    for r in recs:
                        r.tags = dict(tags) or None
                    records += recs
                    if args.out:
                        for r in recs:
                            jsonl.write(r.to_json() + "\n")
                        jsonl.flush()
                    m = episode_metrics(recs)
                    tqdm.write(
                        f"[eval] {path} {method.name} {scenario} seed {seed}: SR {m['SR']:.1%} "
                        f"CR {m['CR']:.1%} OR {m['OR']:.1%} TR {m['TR']:.1%} ATS {m['ATS']:.1f}"
                    )
                if path == "in-process" and args.timing_decisions > 0 and method.kind != ORACLE:
                    timings[(path, method.name, Path(scenario).stem)] = decision_times_ms(
                        method,
                        scenario,
                        args.seeds[0],
                        args.timing_decisions,
                        sim_config,
                    ).tolist()
    bar.close()
    rows = summarise(records, timings)
    if args.out:
        jsonl.close()
        write_report(args.out, records, timings, command, curves=args.curves)
        save_timings(args.out / "timings.json", timings)
        if args.path == "both":
            _paths_check(args.out, rows)
        print((args.out / "tables.md").read_text())
        print(f"[eval] wrote {args.out}/episodes.jsonl, summary.csv, tables.md and figures")
    else:
        print(tables_markdown(rows, command))
    return 0


def _paths_check(out: Path, rows: list[dict[str, Any]]) -> None:
    """paths_check.md: in-process vs ROS success rate per (method, scenario)."""
    lines = [
        "# In-process vs ROS-in-the-loop",
        "",
        "Same episodes (scenario, seed, index) on both paths; success rate in %.",
        "",
        "| method | scenario | in-process SR | ROS SR | gap (pp) | within 2 pp |",
        "|---|---|---|---|---|---|",
    ]
    by = {(r["path"], r["method"], r["scenario"]): r for r in rows}
    for (path, method, scenario), r in by.items():
        if path != "in-process" or ("ros", method, scenario) not in by:
            continue
        a, b = 100 * r["SR_mean"], 100 * by[("ros", method, scenario)]["SR_mean"]
        lines.append(
            f"| {method} | {scenario} | {a:.1f} | {b:.1f} | {b - a:+.1f} | "
            f"{'yes' if abs(b - a) <= 2 else 'no'} |"
        )
    (out / "paths_check.md").write_text("\n".join(lines) + "\n")
