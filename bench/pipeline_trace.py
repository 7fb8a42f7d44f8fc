#!/usr/bin/python3
"""Benchmark aid (not a test): where a lockstep decision's time goes, from a UFN_TRACE_DIR trace.

The nodelets write one line per callback entry and exit when UFN_TRACE_DIR is set
(include/uav_fusion_nav/ros/trace.h); `bench/pipeline_latency.py --trace` sets it and calls this.
Each decision is the window from the sim's "published" (its state is out) to the sim's next
cmd_vel callback; a callback belongs to the window its entry falls in (entries between the
previous command and "published" count as before it, at negative times: with the sim in the
stack's manager its messages are handled while it still publishes). Printed per nodelet and topic,
in the order of a typical decision: when its callback starts after "published" and how long it
takes (medians and 90th percentiles over the decisions), then the safety filter's cmd_vel and
the sim's receipt of it, then the command's own chain (its input's producer, the decision, the
filter) with the waits between them: what is work and what is waiting on this decision's path.

Run on a trace directory (the files of the sim and of the nodelet manager):
    .venv/bin/python bench/pipeline_trace.py DIR
"""

import argparse
import statistics
from collections import defaultdict
from pathlib import Path


def read_events(trace_dir: Path) -> list[tuple[float, int, str, str, str]]:
    """(wall_s, tid, who, what, topic) of every trace.* file in trace_dir, in time order."""
    events = []
    for f in sorted(trace_dir.glob("trace.*")):
        for line in f.read_text().splitlines():
            parts = line.split(" ")
            if len(parts) < 4:
                continue  # a line cut by a killed process
            t, tid, who, what = parts[:4]
            events.append((float(t), int(tid), who, what, parts[4] if len(parts) > 4 else ""))
    events.sort()
    return events


def decisions(events):
    """Per decision: {"published": t, "cmd": t, "calls": [(who, topic, start, end)], "sent": t}."""
    sims = {who for _, _, who, what, _ in events if what == "published"}
    windows, cur, open_calls = [], None, {}
    for t, tid, who, what, topic in events:
        if who in sims and what == "in" and topic.endswith("/cmd_vel"):
            if cur is not None and "published" in cur:
                cur["cmd"] = t
                windows.append(cur)
            cur = {"calls": []}  # the sim steps: what follows belongs to the next decision
            continue
        if cur is None:
            continue
        if what == "published" and who in sims:
            cur["published"] = t
        elif what == "sending":
            cur.setdefault("sent", t)
        elif what == "in":
            open_calls[(tid, who, topic)] = (t, cur)
        elif what == "out" and (tid, who, topic) in open_calls:
            start, owner = open_calls.pop((tid, who, topic))
            owner["calls"].append((who, topic, start, t))
    return [w for w in windows if "published" in w and "sent" in w]


#: the nodelet that publishes each topic a decision can be taken on (odom and episode: the sim)
PRODUCERS = {"depth_features": "depth_encoder", "scan_128": "lidar_downsample"}


def chain(w) -> dict[str, float | str] | None:
    """The command's own chain in window ``w`` (ms after "published"): the safety filter's
    cmd_vel_raw callback that sent it, the policy callback that decided it (the last to start
    before the filter's), and the producer of the topic it decided on (its last call to start
    before the decision: the CNN for depth_features, the LiDAR bins for scan_128). Each wait is
    from one link's start-of-output to the next link's start; a link's output goes out before
    its callback ends, so a wait can be negative. None when a link is not in the window."""
    t0 = w["published"]
    calls = [
        (who.rsplit("/", 1)[-1], topic.rsplit("/", 1)[-1], 1e3 * (s - t0), 1e3 * (e - t0))
        for who, topic, s, e in w["calls"]
    ]
    sent = 1e3 * (w["sent"] - t0)

    def last_start(who, before, topic=None):
        cs = [c for c in calls if c[0] == who and c[2] <= before and topic in (None, c[1])]
        return max(cs, key=lambda c: c[2]) if cs else None

    filt = last_start("safety_filter", sent, "cmd_vel_raw")
    pol = filt and last_start("policy", filt[2])
    if pol is None:
        return None
    producer = PRODUCERS.get(pol[1])
    src = last_start(producer, pol[2]) if producer else None
    if producer and src is None:
        return None
    src_start, src_end = (src[2], src[3]) if src else (0.0, 0.0)
    return {
        "decided on": pol[1],
        "input's producer starts at": src_start,
        "input's producer takes": src_end - src_start,
        "wait for the policy": pol[2] - src_end,
        "the decision takes": pol[3] - pol[2],
        "wait for the safety filter": filt[2] - pol[3],
        "the filter's check and send": sent - filt[2],
    }


def pct(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(q * len(xs)))]


def report(trace_dir: Path) -> list[str]:
    ws = decisions(read_events(trace_dir))
    if not ws:
        return [f"no complete lockstep decision in {trace_dir} (was UFN_TRACE_DIR set?)"]
    starts, durations = defaultdict(list), defaultdict(list)
    for w in ws:
        seen = set()
        for who, topic, start, end in w["calls"]:
            key = (who, topic)
            durations[key].append(1e3 * (end - start))
            if key not in seen:  # the first call of the decision on this topic
                seen.add(key)
                starts[key].append(1e3 * (start - w["published"]))
    n = len(ws)
    lines = [
        f"{n} decisions; ms after the sim's state is out (p50 / p90 over decisions; a topic with "
        f"fewer calls than decisions is handled in some only):",
        f"  {'nodelet':<20} {'topic':<34} {'calls':>6}  {'starts at':>15}  {'takes':>15}",
    ]
    for key in sorted(starts, key=lambda k: statistics.median(starts[k])):
        s, d = starts[key], durations[key]
        lines.append(
            f"  {key[0]:<20} {key[1]:<34} {len(d):>6}  {pct(s, 0.5):6.3f} / {pct(s, 0.9):6.3f}"
            f"  {pct(d, 0.5):6.3f} / {pct(d, 0.9):6.3f}"
        )
    sent = [1e3 * (w["sent"] - w["published"]) for w in ws]
    back = [1e3 * (w["cmd"] - w["sent"]) for w in ws]
    total = [1e3 * (w["cmd"] - w["published"]) for w in ws]
    lines += [
        f"  safety filter's cmd_vel out at {pct(sent, 0.5):.3f} / {pct(sent, 0.9):.3f} ms; "
        f"at the sim {pct(back, 0.5):.3f} / {pct(back, 0.9):.3f} ms later; "
        f"state -> cmd_vel {pct(total, 0.5):.3f} / {pct(total, 0.9):.3f} ms",
    ]
    by_topic = defaultdict(list)
    for c in filter(None, map(chain, ws)):
        by_topic[c["decided on"]].append(c)
    for topic, cs in sorted(by_topic.items(), key=lambda kv: -len(kv[1])):
        producer = PRODUCERS.get(topic, "sim")
        lines.append(
            f"the command's own chain where the policy decided on {topic} ({len(cs)} of {n} "
            f"decisions; the input's producer: {producer}; p50 / p90 ms):"
        )
        for key in list(cs[0])[1:]:
            xs = [float(c[key]) for c in cs]
            lines.append(f"  {key:<28} {pct(xs, 0.5):6.3f} / {pct(xs, 0.9):6.3f}")
    return lines


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("trace_dir", type=Path, help="directory UFN_TRACE_DIR named")
    print("\n".join(report(p.parse_args().trace_dir)))


if __name__ == "__main__":
    main()
