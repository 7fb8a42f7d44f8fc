"""``uav-fusion-sweep``: a grid of training, export and evaluation runs as Ray tasks.

    uav-fusion-sweep sweeps/baselines.yaml                     # this machine (ray.init())
    uav-fusion-sweep sweeps/protocol.yaml --set method=apf --set out=results/protocol_apf
    uav-fusion-sweep sweeps/baselines.yaml --address auto      # join a running Ray cluster
    uav-fusion-sweep sweeps/baselines.yaml --dry-run           # the cells and their commands

A grid file (docs/sweeps.md) lists cell entries; each entry expands over its ``grid`` axes into
cells, and each cell is one command line of ``uav-fusion-train``, ``uav-fusion-export`` or
``uav-fusion-eval``. A cell runs as a Ray task with the CPUs it declares (``num_cpus``, default 1)
in a fresh worker process (``max_calls=1``), which calls that command's own ``main(argv)`` in the
grid's working directory with the argv unchanged: outputs land where the serial command writes
them and equal its outputs for the same seeds. Its stdout and stderr go to ``OUT.log``.

Resume: a cell whose output is complete is skipped (training: ``OUT/summary.json``, with at least
the requested ``--steps``; export: ``OUT/manifest.json``; evaluation: ``OUT/timings.json``, the
harness's last file); a training cell with ``OUT/checkpoint.pkl`` gets ``--resume``. A cell
waits for the cells it names in ``after`` (Ray object references) and is not run when one of them
failed. Failed cells do not stop the others; the exit status is 1 when any cell failed.

ROS-path evaluation cells (``--path ros|both``) can share a node: each runs with its own
``ROS_HOME`` and ``ROS_LOG_DIR`` under its output, and holds its ROS master port (the harness
derives it from the process id) with a lock on the node; a port already held or bound is a
retry in a new worker process, hence a new port.

This module imports Ray only when a sweep runs, so grids load and print without it.
"""

from __future__ import annotations

import argparse
import dataclasses
import fnmatch
import itertools
import json
import os
import re
import shlex
import socket
import string
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import yaml

from . import THREAD_DEFAULTS
from .paths import master_port

__all__ = ["Cell", "PortBusy", "cell_state", "load_grid", "main", "ros_port", "run_sweep"]

KINDS = {  # kind -> (module with main(argv), command name, file that completes its output)
    "train": ("uav_fusion_nav_trainer.train", "uav-fusion-train", "summary.json"),
    "export": ("uav_fusion_nav_trainer.export", "uav-fusion-export", "manifest.json"),
    "eval": ("uav_fusion_nav_trainer.harness", "uav-fusion-eval", "timings.json"),
}
#: keys of a cell entry (docs/sweeps.md)
ENTRY_KEYS = {"name", "kind", "grid", "args", "if_exists", "after"}
ENTRY_KEYS |= {"num_cpus", "nice", "env", "done", "log"}
TOP_KEYS = {"workdir", "vars", "defaults", "cells"}
ROS_PORT_RETRIES = 20  #: new worker processes a ROS cell tries before it counts as failed
LOCAL_OBJECT_STORE_BYTES = 256 * 1024**2  #: cells return small dicts; no need for Ray's 30 % of RAM


@dataclasses.dataclass
class Cell:
    """One command of the grid, as the task runs it."""

    name: str  #: unique; what ``after`` and ``--only`` match
    kind: str  #: train, export or eval
    argv: list[str]  #: the command's arguments, exactly as the serial command takes them
    workdir: str  #: absolute directory the command runs in (relative paths in argv start there)
    out: str  #: the command's --out, absolute
    log: str  #: stdout and stderr of the cell, appended (absolute)
    done_file: str  #: relative to out: the cell is complete when it exists ("": never)
    num_cpus: float = 1.0  #: Ray CPUs the task declares
    nice: int = 0  #: os.nice() increment in the worker (the serial scripts use nice -n 10)
    env: dict[str, str] = dataclasses.field(default_factory=dict)  #: set in the worker
    after: list[str] = dataclasses.field(default_factory=list)  #: names of cells to wait for
    #: options passed only when the path they name exists (relative to workdir) when the cell
    #: starts, as a script's ``[[ -f $enc ]] && args+=(--encoder "$enc")``
    if_exists: list[str] = dataclasses.field(default_factory=list)

    def argv_now(self, state: str) -> list[str]:
        """The arguments the cell runs with now: ``if_exists`` options whose path is missing
        dropped, ``--resume`` added to a training that resumes (``state`` from cell_state)."""
        argv, i = [], 0
        while i < len(self.argv):
            a = self.argv[i]
            if a in self.if_exists and i + 1 < len(self.argv):
                if (Path(self.workdir) / self.argv[i + 1]).exists():
                    argv += [a, self.argv[i + 1]]
                i += 2
                continue
            argv.append(a)
            i += 1
        if state == "resume" and "--resume" not in argv:
            argv.append("--resume")
        return argv

    def command(self, state: str = "todo") -> str:
        """The serial command line of this cell (as it would run in ``state``)."""
        return " ".join([KINDS[self.kind][1], *map(shlex.quote, self.argv_now(state))])

    @property
    def ros(self) -> bool:
        """Whether the cell flies episodes through the ROS stack (roslaunch, a master)."""
        return self.kind == "eval" and _flag(self.argv, "--path") in ("ros", "both")


class PortBusy(RuntimeError):
    """The ROS master port of this process is taken on this node (retried in a new process)."""


# -- grid files --------------------------------------------------------------------------------


def _flag(argv: list[str], name: str) -> str | None:
    """The value after ``name`` in ``argv`` (also ``name=value``), or None."""
    for i, a in enumerate(argv):
        if a == name and i + 1 < len(argv):
            return argv[i + 1]
        if a.startswith(name + "="):
            return a.split("=", 1)[1]
    return None


def _lookup(field: str, env: dict[str, Any], where: str, template: str) -> Any:
    """The value of a template field: ``var``, or ``var.key``, the ``key`` of a mapping
    variable (a grid axis over a list of mappings binds one), or for a list of mappings the
    list of their ``key`` values."""
    name, dot, key = field.partition(".")
    if name not in env:
        raise ValueError(f"{where}: unknown variable {{{name}}} in {template!r}")
    value = env[name]
    if not dot:
        return value
    items = value if isinstance(value, list) else [value]
    if not all(isinstance(v, dict) and key in v for v in items):
        raise ValueError(
            f"{where}: {{{field}}} in {template!r}: {name} is not a mapping (or a list of "
            f"mappings) with the key {key!r}"
        )
    return [v[key] for v in items] if isinstance(value, list) else value[key]


def _render(template: Any, env: dict[str, Any], where: str) -> Any:
    """A template with ``{var}`` (or ``{var.key}``) fields: a string, or a list where a field is
    a list.

    ``"{seeds}"`` alone is the list itself; inside a longer string each list variable expands
    the string into one item per value (``"runs/{algos}"`` -> ``["runs/ppo", ...]``).
    ``{var.key}`` reads the ``key`` of a mapping (``{p.level}``, with ``grid: {p: levels}`` over
    a list of mappings), or the list of the ``key`` of each mapping of a list variable
    (``"out/{levels.level}"`` -> one item per mapping)."""
    if not isinstance(template, str):
        return template
    parts = list(string.Formatter().parse(template))
    values: dict[str, Any] = {}
    for _, field, _, _ in parts:
        if field == "":
            raise ValueError(f"{where}: an empty {{}} in {template!r}")
        if field is not None and field not in values:
            values[field] = _lookup(field, env, where, template)
    lists = [f for f, v in values.items() if isinstance(v, list)]
    if re.fullmatch(r"\{\w+(\.\w+)?\}", template) and lists:
        return list(values[lists[0]])

    def fill(vals: dict[str, Any]) -> str:
        text = []
        for literal, field, spec, conversion in parts:
            text.append(literal)
            if field is not None:
                v = vals[field]
                v = {"r": repr, "s": str, "a": ascii}[conversion](v) if conversion else v
                text.append(format(v, spec or ""))
        return "".join(text)

    if not lists:
        return fill(values)
    return [
        fill({**values, **dict(zip(lists, combo, strict=True))})
        for combo in itertools.product(*(values[f] for f in lists))
    ]


def _render_list(items: Any, env: dict[str, Any], where: str) -> list:
    out: list = []
    for item in items if isinstance(items, list) else [items]:
        r = _render(item, env, where)
        out += r if isinstance(r, list) else [r]
    return out


def _argv(args: Any, env: dict[str, Any], where: str) -> list[str]:
    """``args`` (a mapping of option -> value, or a list of raw arguments) -> argv.

    Mapping: key ``foo_bar`` -> ``--foo-bar``; true -> the bare flag; false or null -> left out;
    a list -> ``--key v1 v2 ...``; anything else -> ``--key value``."""
    if isinstance(args, list):
        return [str(a) for a in _render_list(args, env, where)]
    if not isinstance(args, dict):
        raise ValueError(f"{where}: args must be a mapping or a list, not {type(args).__name__}")
    argv: list[str] = []
    for key, value in args.items():
        flag = "--" + str(key).replace("_", "-")
        if value is True:
            argv.append(flag)
        elif value is False or value is None:
            continue
        elif isinstance(value, list):
            argv += [flag, *map(str, _render_list(value, env, where))]
        else:
            r = _render(value, env, where)
            argv += [flag, *map(str, r if isinstance(r, list) else [r])]
    return argv


def _parse_set(items: list[str]) -> dict[str, Any]:
    """``--set NAME=VALUE`` (``V1,V2`` for a list) -> {name: value}, values read as YAML."""
    out: dict[str, Any] = {}
    for item in items:
        name, eq, value = item.partition("=")
        if not eq or not name.isidentifier():
            raise ValueError(f"--set {item!r}: expected NAME=VALUE or NAME=V1,V2")
        vals = [yaml.safe_load(v) for v in value.split(",")]
        out[name] = vals if "," in value else vals[0]
    return out


def load_grid(path: Path | str, overrides: dict[str, Any] | None = None) -> list[Cell]:
    """The cells of a grid file, in file order, with ``overrides`` replacing its ``vars``."""
    path = Path(path)
    doc = yaml.safe_load(path.read_text()) or {}
    unknown = set(doc) - TOP_KEYS
    if unknown:
        raise ValueError(f"{path}: unknown top-level keys {sorted(unknown)} (allowed {TOP_KEYS})")
    workdir = (path.parent / doc["workdir"]).resolve() if "workdir" in doc else Path.cwd()
    variables = dict(doc.get("vars") or {})
    for name, value in (overrides or {}).items():
        if name not in variables:
            raise ValueError(f"--set {name}: {path} has no variable {name!r} ({sorted(variables)})")
        if isinstance(variables[name], list) and not isinstance(value, list):
            value = [value]
        variables[name] = value
    defaults = doc.get("defaults") or {}
    cells: list[Cell] = []
    for k, entry in enumerate(doc.get("cells") or []):
        cells += _expand({**defaults, **entry}, k, variables, workdir, f"{path}: cells[{k}]")
    return _resolve_after(cells, path)


def _expand(
    entry: dict[str, Any], k: int, variables: dict[str, Any], workdir: Path, where: str
) -> list[Cell]:
    """The cells of one grid entry: one per combination of its ``grid`` axes."""
    unknown = set(entry) - ENTRY_KEYS
    if unknown:
        raise ValueError(f"{where}: unknown keys {sorted(unknown)} (allowed {ENTRY_KEYS})")
    kind = entry.get("kind")
    if kind not in KINDS:
        raise ValueError(f"{where}: kind {kind!r} is not one of {sorted(KINDS)}")
    cells: list[Cell] = []
    axes = {}
    for axis, values in (entry.get("grid") or {}).items():
        if isinstance(values, str):  # the name of a list variable
            if values not in variables:
                raise ValueError(f"{where}: grid axis {axis}: no variable {values!r}")
            values = variables[values]
        axes[axis] = values if isinstance(values, list) else [values]
    for combo in itertools.product(*axes.values()):
        env = {**variables, **dict(zip(axes, combo, strict=True))}
        name = _render(entry.get("name", f"{kind}{k}"), env, where)
        if isinstance(name, list):
            raise ValueError(f"{where}: name {entry.get('name')!r} names a list variable")
        argv = _argv(entry.get("args") or {}, env, f"{where} ({name})")
        out = _flag(argv, "--out")
        if out is None:
            raise ValueError(f"{where} ({name}): no --out in args (it tells when it is done)")
        out_abs = (workdir / out).resolve()
        log = _render(entry.get("log", f"{out}.log"), env, where)
        cells.append(
            Cell(
                name=name,
                kind=kind,
                argv=argv,
                workdir=str(workdir),
                out=str(out_abs),
                log=str((workdir / log).resolve()),
                done_file=str(entry.get("done", _default_done(kind, argv))),
                num_cpus=float(entry.get("num_cpus", 1)),
                nice=int(entry.get("nice", 0)),
                env={
                    str(a): str(_render(b, env, where)) for a, b in (entry.get("env") or {}).items()
                },
                after=[str(a) for a in _render_list(entry.get("after") or [], env, where)],
                if_exists=["--" + str(o).replace("_", "-") for o in entry.get("if_exists") or []],
            )
        )
    return cells


def _default_done(kind: str, argv: list[str]) -> str:
    """The file a command writes last (relative to its --out); "" for a report, always redone."""
    if kind != "eval":
        return KINDS[kind][2]
    if "--report-only" in argv:  # seconds of work, and it should see its inputs as they are now
        return ""
    return "paths_check.md" if _flag(argv, "--path") == "both" else "timings.json"


def _resolve_after(cells: list[Cell], path: Path) -> list[Cell]:
    """``after`` globs -> cell names; checks names are unique and the order has no cycle."""
    names = [c.name for c in cells]
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise ValueError(f"{path}: cell names must be unique; repeated: {dupes}")
    for c in cells:
        resolved: list[str] = []
        for pattern in c.after:
            hits = [n for n in names if fnmatch.fnmatchcase(n, pattern) and n != c.name]
            if not hits:
                raise ValueError(f"{path}: cell {c.name}: after {pattern!r} matches no cell")
            resolved += [h for h in hits if h not in resolved]
        c.after = resolved
    _topological(cells)
    return cells


def _topological(cells: list[Cell]) -> list[Cell]:
    """The cells with every cell after the ones it waits for (ValueError on a cycle)."""
    by_name = {c.name: c for c in cells}
    order: list[Cell] = []
    state: dict[str, int] = {}  # 1: visiting, 2: placed

    def visit(c: Cell, chain: list[str]) -> None:
        if state.get(c.name) == 2:
            return
        if state.get(c.name) == 1:
            raise ValueError(f"cells wait for each other in a cycle: {' -> '.join(chain)}")
        state[c.name] = 1
        for d in c.after:
            visit(by_name[d], [*chain, d])
        state[c.name] = 2
        order.append(c)

    for c in cells:
        visit(c, [c.name])
    return order


def select(cells: list[Cell], patterns: list[str]) -> list[Cell]:
    """The cells whose names match one of ``patterns`` and every cell they wait for."""
    by_name = {c.name: c for c in cells}
    keep: set[str] = set()
    todo = [c.name for c in cells if any(fnmatch.fnmatchcase(c.name, p) for p in patterns)]
    if not todo:
        raise ValueError(f"--only {patterns}: no cell matches")
    while todo:
        n = todo.pop()
        if n not in keep:
            keep.add(n)
            todo += by_name[n].after
    return [c for c in cells if c.name in keep]


# -- one cell ----------------------------------------------------------------------------------


def cell_state(cell: Cell) -> str:
    """``done`` (output complete), ``resume`` (training with a checkpoint) or ``todo``."""
    out = Path(cell.out)
    done = out / cell.done_file
    if cell.done_file and done.exists():
        if cell.kind != "train":
            return "done"
        steps = int(_flag(cell.argv, "--steps") or 0)
        try:
            ran = int(json.loads(done.read_text()).get("steps", 0))
        except (OSError, ValueError, AttributeError):
            ran = -1  # unreadable summary: train again (resuming)
        if ran >= steps:  # --steps 0 (the config's): a summary is enough
            return "done"
    if cell.kind == "train" and (out / "checkpoint.pkl").exists():
        return "resume"
    return "todo"


def ros_port(pid: int | None = None) -> int:
    """The ROS master port ``harness.run_ros`` uses in process ``pid`` (default: this one)."""
    return master_port(pid)


def hold_ros_port(lock_dir: Path | None = None) -> tuple[int, Any]:
    """Claims this process's ROS master port on this node for as long as the returned file stays
    open (an exclusive lock, released when the process ends); PortBusy if another cell holds it
    or anything has it bound."""
    import fcntl

    port = ros_port()
    lock_dir = Path(lock_dir or Path(tempfile.gettempdir()) / "ufn_ros_ports")
    lock_dir.mkdir(parents=True, exist_ok=True)
    f = (lock_dir / f"{port}.lock").open("a")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.close()
        raise PortBusy(f"ROS master port {port} is held by another sweep cell") from None
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as rosmaster's server does
        try:
            s.bind(("", port))
        except OSError:
            f.close()
            raise PortBusy(f"ROS master port {port} is in use on this node") from None
    return port, f


def ros_environment(cell: Cell, port: int) -> dict[str, str]:
    """What a ROS cell sets beside what run_ros sets itself (it picks the master port and a
    temporary directory for the sim's logs, but leaves roslaunch's logs in ~/.ros/log)."""
    ros_dir = Path(cell.out) / "ros"
    return {
        "ROS_MASTER_URI": f"http://localhost:{port}",  # the port run_ros passes to rosmaster
        "ROS_HOME": str(ros_dir),
        "ROS_LOG_DIR": str(ros_dir / "log"),
    }


def run_cell(cell: Cell, *deps: dict[str, Any]) -> dict[str, Any]:
    """Runs one cell in this process (a Ray worker of its own) and returns its result.

    Never raises for the cell's own failure (the result says ``failed``), so that the cells
    waiting for it learn it and the sweep goes on; PortBusy is raised for Ray to retry."""
    result: dict[str, Any] = {"name": cell.name, "log": cell.log, "resumed": False, "error": ""}
    failed = [d["name"] for d in deps if d["status"] in ("failed", "blocked")]
    if failed:
        return {**result, "status": "blocked", "error": f"waits for failed {', '.join(failed)}"}
    state = cell_state(cell)
    if state == "done":
        return {**result, "status": "skipped"}
    port_lock = None
    env = dict(cell.env)
    if cell.ros:
        port, port_lock = hold_ros_port()
        env.update(ros_environment(cell, port))
    argv = cell.argv_now(state)
    result["resumed"] = state == "resume"
    os.chdir(cell.workdir)
    if "OMP_NUM_THREADS" not in cell.env:  # Ray sets it to num_cpus; a shell gets the package's
        os.environ["OMP_NUM_THREADS"] = THREAD_DEFAULTS["OMP_NUM_THREADS"]
    os.environ.update(env)
    if cell.nice:
        os.nice(cell.nice)
    Path(cell.log).parent.mkdir(parents=True, exist_ok=True)
    t0, cpu0 = time.time(), _cpu_s()
    with Path(cell.log).open("a", buffering=1) as log:
        log.write(
            f"[sweep] {time.strftime('%Y-%m-%d %H:%M:%S')} cell {cell.name} on "
            f"{socket.gethostname()} pid {os.getpid()}: {KINDS[cell.kind][1]} "
            f"{' '.join(map(shlex.quote, argv))}\n"
        )
        sys.stdout.flush()
        sys.stderr.flush()
        saved = os.dup(1), os.dup(2)
        os.dup2(log.fileno(), 1)  # fd level: C++ and subprocess output too
        os.dup2(log.fileno(), 2)
        try:
            module = __import__(KINDS[cell.kind][0], fromlist=["main"])
            rc = module.main(argv)
            status, error = ("done", "") if rc in (0, None) else ("failed", f"exit status {rc}")
        except SystemExit as e:  # argparse errors and explicit exits
            ok = e.code in (0, None)
            status, error = ("done", "") if ok else ("failed", f"exit {e.code}")
        except BaseException as e:  # noqa: BLE001 - any failure of the cell is its result
            import traceback

            traceback.print_exc()
            status, error = "failed", f"{type(e).__name__}: {e}"
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            if port_lock is not None:
                port_lock.close()
        wall, cpu = time.time() - t0, _cpu_s() - cpu0
        log.write(f"[sweep] cell {cell.name}: {status} in {wall:.1f} s ({cpu:.1f} CPU s) {error}\n")
    return {**result, "status": status, "error": error, "start": t0, "end": t0 + wall, "cpu_s": cpu}


def _cpu_s() -> float:
    """CPU seconds of this process and its finished children (roslaunch, rosmaster)."""
    import resource

    own, kids = (resource.getrusage(w) for w in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


# -- the sweep ---------------------------------------------------------------------------------


def _remote(ray: Any) -> Any:
    # a worker process per cell: a fresh pid (ROS port), the trainer's thread settings before
    # torch is imported, and memory handed back when the cell ends
    return ray.remote(max_calls=1)(run_cell)


def run_sweep(
    cells: list[Cell],
    address: str | None = None,
    num_cpus: int | None = None,
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Runs the cells as Ray tasks (``address``: join that cluster; else a local Ray on this
    machine with ``num_cpus``, default all) and returns one result per cell, in order."""
    import ray
    from tqdm import tqdm

    started = False
    if not ray.is_initialized():
        if address:
            ray.init(address=address, log_to_driver=False, logging_level="WARNING")
        else:
            ray.init(
                num_cpus=num_cpus or os.cpu_count(),
                include_dashboard=False,
                log_to_driver=False,
                object_store_memory=LOCAL_OBJECT_STORE_BYTES,
                logging_level="WARNING",
            )
        started = True
    try:
        node_cpus = max(
            (n["Resources"].get("CPU", 0) for n in ray.nodes() if n["Alive"]), default=0
        )
        names = {c.name for c in cells}
        for c in cells:  # what would wait for ever
            if c.num_cpus > node_cpus:
                raise ValueError(
                    f"cell {c.name} needs {c.num_cpus:g} CPUs; a node has {node_cpus:g}"
                )
            if set(c.after) - names:
                raise ValueError(
                    f"cell {c.name} waits for {sorted(set(c.after) - names)}, not here"
                )
        task = _remote(ray)
        refs: dict[str, Any] = {}
        for c in _topological(cells):
            options: dict[str, Any] = {"num_cpus": c.num_cpus, "max_retries": 0}
            if c.ros:  # a new worker process is a new pid, hence a new master port
                options.update(max_retries=ROS_PORT_RETRIES, retry_exceptions=[PortBusy])
            refs[c.name] = task.options(name=c.name, **options).remote(
                c, *(refs[d] for d in c.after)
            )
        results: dict[str, dict[str, Any]] = {}
        name_of = {ref: name for name, ref in refs.items()}
        pending = list(refs.values())
        counts = dict.fromkeys(("done", "skipped", "failed", "blocked"), 0)
        with tqdm(total=len(cells), unit="cell", desc="sweep", disable=not progress) as bar:
            try:
                while pending:
                    ready, pending = ray.wait(pending, num_returns=1)
                    name = name_of[ready[0]]
                    try:
                        r = ray.get(ready[0])
                    except ray.exceptions.RayError as e:  # worker died, ports exhausted, ...
                        first = str(e).strip().splitlines()[-1] if str(e).strip() else ""
                        r = {
                            "name": name,
                            "status": "failed",
                            "error": f"{type(e).__name__}: {first}",
                            "log": "",
                            "resumed": False,
                        }
                    results[name] = r
                    counts[r["status"]] += 1
                    bar.update(1)
                    bar.set_postfix(counts)
                    tqdm.write(_line(r))
            except KeyboardInterrupt:
                for ref in pending:
                    ray.cancel(ref, force=True)
                raise
    finally:
        if started:
            ray.shutdown()
    out = [results[c.name] for c in cells]
    # a cell whose dependency raised (not returned a failure) got the dependency's error
    status = {r["name"]: r["status"] for r in out}
    for c in _topological(cells):
        r = results[c.name]
        if (
            r["status"] == "failed"
            and not r.get("start")
            and any(status[d] in ("failed", "blocked") for d in c.after)
        ):
            r["status"], status[c.name] = "blocked", "blocked"
            r["error"] = "waits for a failed cell"
    return out


def _line(r: dict[str, Any]) -> str:
    wall = f" in {r['end'] - r['start']:.1f} s" if r.get("start") else ""
    extra = " (resumed from its checkpoint)" if r.get("resumed") else ""
    err = f": {r['error']}" if r.get("error") else ""
    log = f"; log {r['log']}" if r["status"] in ("done", "failed") and r.get("log") else ""
    return f"[sweep] {r['status']:7s} {r['name']}{wall}{extra}{err}{log}"


def summary_line(results: list[dict[str, Any]], wall_s: float) -> str:
    """``sweep: N cells: a done, b skipped, c failed[, d not run ...] in T s``."""
    n = {k: sum(r["status"] == k for r in results) for k in ("done", "skipped", "failed")}
    blocked = sum(r["status"] == "blocked" for r in results)
    tail = f", {blocked} not run (a cell they wait for failed)" if blocked else ""
    return (
        f"sweep: {len(results)} cells: {n['done']} done, {n['skipped']} skipped, "
        f"{n['failed']} failed{tail} in {wall_s:.1f} s"
    )


def build_parser() -> argparse.ArgumentParser:
    """The command line of ``uav-fusion-sweep``."""
    p = argparse.ArgumentParser(prog="uav-fusion-sweep", description=__doc__.split("\n")[0])
    p.add_argument("grid", type=Path, help="grid file (sweeps/*.yaml; docs/sweeps.md)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="replace a variable of the grid (V1,V2 for a list); repeatable",
    )
    p.add_argument(
        "--only",
        nargs="+",
        default=None,
        help="cells matching these globs (and what they wait for)",
    )
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster to join (auto, HOST:6379, ray://HOST:10001); default: a local Ray",
    )
    p.add_argument("--num-cpus", type=int, default=None, help="local Ray: CPUs (default: all)")
    p.add_argument(
        "--dry-run",
        action="store_true",
        help="print the cells, their state and serial commands; run nothing",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``uav-fusion-sweep``; 0 when no cell failed."""
    args = build_parser().parse_args(argv)
    try:
        cells = load_grid(args.grid, _parse_set(args.set))
        if args.only:
            cells = select(cells, args.only)
    except (ValueError, OSError, yaml.YAMLError) as e:
        print(f"uav-fusion-sweep: {e}", file=sys.stderr)
        return 2
    if args.dry_run:
        print(f"# {len(cells)} cells; run in {cells[0].workdir if cells else '.'}")
        for c in cells:
            state = cell_state(c)
            after = f"  # after {', '.join(c.after)}" if c.after else ""
            print(f"# {c.name} [{c.kind}, {c.num_cpus:g} cpu, {state}]{after}\n{c.command(state)}")
        return 0
    t0 = time.monotonic()
    try:
        results = run_sweep(cells, args.address, args.num_cpus, progress=not args.no_progress)
    except ValueError as e:  # a cell that asks for more CPUs than a node has
        print(f"uav-fusion-sweep: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            "\nsweep: interrupted, running cells stopped; run it again to go on (finished cells"
            " are skipped, trainings resume from their checkpoints)",
            file=sys.stderr,
        )
        return 130
    wall = time.monotonic() - t0
    width = max((len(r["name"]) for r in results), default=4)
    print(f"\n{'cell':{width}s}  status    wall s   CPU s  note")
    for r in results:
        w = (
            f"{r['end'] - r['start']:7.1f} {r['cpu_s']:7.1f}"
            if r.get("start")
            else "      -       -"
        )
        note = r["error"] or ("resumed" if r.get("resumed") else "")
        print(f"{r['name']:{width}s}  {r['status']:7s} {w}  {note}")
    print(summary_line(results, wall))
    return 0 if all(r["status"] in ("done", "skipped") for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
