#!/usr/bin/python3
"""Prints one line per episode of an episodes.jsonl log (sim nodelet) and the success count.

Usage: summarize_episodes.py runs/headless/episodes.jsonl
"""

import json
import sys


def main(path: str) -> int:
    with open(path) as f:
        rows = [json.loads(line) for line in f if line.strip()]
    for r in rows:
        lat = r.get("response_ms", {})
        print(
            f"    {r['scenario']} episode {r['episode_index']}: {r['outcome']} after {r['steps']} "
            f"decisions, path {r['path_length_m']:.1f} m, return {r['return']:.1f}, stack "
            f"response p50 {lat.get('p50', float('nan')):.1f} ms"
        )
    ok = sum(r["outcome"] == "success" for r in rows)
    print(f"    {ok}/{len(rows)} successful")
    return 0 if rows else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
