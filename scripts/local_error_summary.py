#!/usr/bin/env python3
"""Summarizes the local error estimate of `ttc verify --json` reports (docs/local-error.md).

  ./build/ttc verify DIR/solution.json --json > report.json
  python3 scripts/local_error_summary.py report.json [more.json ...]

Per group: segments, max, median, full-state max, how many segments exceed 1e-4, which
states are worst most often, and the five largest segments with their times.
"""
import collections
import json
import sys


def summarize(path):
    report = json.load(open(path))
    local = report["local_error"]
    print(f"{path}: {report['scheme']}, T = {report['final_time']:.3f} s, "
          f"max {local['max_scaled']:.3e} (full-state {local['full_state_max_scaled']:.3e})")
    for group in local["groups"]:
        segments = group["segments"]
        worst_states = collections.Counter(s["worst_state"] for s in segments)
        # null: an integration that failed, the worst of all.
        estimate = [float("inf") if s["max_scaled"] is None else s["max_scaled"]
                    for s in segments]
        above = sum(1 for e in estimate if e > 1e-4)
        print(f"  {group['group']:<13} segments {len(segments):3d}  "
              f"max {group['max_scaled']:.3e}  median {group['median_scaled']:.3e}  "
              f"full-state max {group['full_state_max_scaled']:.3e}  "
              f"above 1e-4: {above}  "
              f"worst states {dict(worst_states.most_common(3))}")
        order = sorted(range(len(segments)), key=lambda i: -estimate[i])
        for i in order[:5]:
            s = segments[i]
            print(f"    segment {i:3d} [{s['t_start']:8.3f}, {s['t_end']:8.3f}] s  "
                  f"{estimate[i]:.3e}  {s['worst_state']} "
                  f"at {s['t_of_max']:.3f} s  (full-state "
                  f"{s['full_state_max_scaled'] if s['full_state_max_scaled'] is not None else float('inf'):.3e} "
                  f"{s['full_state_worst_state']})")


if __name__ == "__main__":
    for name in sys.argv[1:]:
        summarize(name)
