#!/usr/bin/env python3
"""Local error against |lambda| h per segment (docs/stiffness.md).

Usage: stiffness_summary.py LABEL VERIFY.json SOLUTION_DIR [LABEL VERIFY.json DIR ...]

VERIFY.json is `ttc verify SOLUTION --json`; SOLUTION_DIR holds solution_rotational.csv
(body rates at the rotational nodes), for the chatter of each rotational segment: the
largest second difference |x[n-1] - 2 x[n] + x[n+1]| of wx, wy, wz (deg/s) at its nodes
(four times the amplitude of a zigzag at the node spacing).
Prints, per group, a table binned by |lambda| h (segments, median and max local error),
the rank correlations, and the largest segments.
"""
import csv
import json
import math
import sys


def ranks(v):
    order = sorted(range(len(v)), key=lambda i: v[i])
    r = [0.0] * len(v)
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and v[order[j + 1]] == v[order[i]]:
            j += 1
        for k in range(i, j + 1):
            r[order[k]] = (i + j) / 2.0
        i = j + 1
    return r


def spearman(a, b):
    if len(a) < 3:
        return float("nan")
    ra, rb = ranks(a), ranks(b)
    ma, mb = sum(ra) / len(ra), sum(rb) / len(rb)
    num = sum((x - ma) * (y - mb) for x, y in zip(ra, rb))
    den = math.sqrt(sum((x - ma) ** 2 for x in ra) * sum((y - mb) ** 2 for y in rb))
    return num / den if den > 0 else float("nan")


def median(v):
    s = sorted(v)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def chatter(directory):
    rows = list(csv.DictReader(open(directory + "/solution_rotational.csv")))
    names = ("wx_deg_s", "wy_deg_s", "wz_deg_s")
    x = [[float(r[n]) for n in names] for r in rows]
    out = []
    for i in range((len(rows) - 1) // 2):
        # Largest second difference |x[n-1] - 2 x[n] + x[n+1]| of a body rate at the
        # segment's nodes (deg/s): a zigzag at the node spacing.
        worst = 0.0
        for n in range(max(1, 2 * i), min(len(x) - 1, 2 * i + 3)):
            for k in range(3):
                worst = max(worst, abs(x[n - 1][k] - 2 * x[n][k] + x[n + 1][k]))
        out.append(worst)
    return out


def main(argv):
    if len(argv) % 3 != 0 or not argv:
        sys.exit(__doc__)
    bins = [0, 0.5, 1, 2, 4, 8, 16, 32, 64, 1e9]
    for k in range(0, len(argv), 3):
        label, verify, directory = argv[k : k + 3]
        j = json.load(open(verify))
        for g, (le, st) in enumerate(
            zip(j["local_error"]["groups"], j["stiffness"]["groups"])
        ):
            err = [s["max_scaled"] for s in le["segments"]]
            lh = [s["max_abs_lambda_h"] for s in st["segments"]]
            rh = [s["max_real_lambda_h"] for s in st["segments"]]
            h = [s["t_end"] - s["t_start"] for s in st["segments"]]
            print(f"## {label} {le['group']}: {len(err)} segments")
            print(
                f"rank correlation of the local error with |lambda| h "
                f"{spearman(err, lh):.2f}, with Re(lambda) h {spearman(err, rh):.2f}, "
                f"with h {spearman(err, h):.2f}"
            )
            if le["group"] == "rotational":
                ch = chatter(directory)
                if len(ch) == len(err):
                    print(
                        f"rank correlation of the local error with the chatter "
                        f"{spearman(err, ch):.2f}; of |lambda| h with the chatter "
                        f"{spearman(lh, ch):.2f}; of Re(lambda) h with it "
                        f"{spearman(rh, ch):.2f}"
                    )
            else:
                ch = None
            print("| abs(lambda) h | segments | median local error | max local error |")
            print("| --- | ---: | ---: | ---: |")
            for lo, hi in zip(bins, bins[1:]):
                sel = [e for e, x in zip(err, lh) if lo <= x < hi]
                if sel:
                    top = "inf" if hi > 1e8 else f"{hi:g}"
                    print(
                        f"| {lo:g}-{top} | {len(sel)} | {median(sel):.2e} | "
                        f"{max(sel):.2e} |"
                    )
            order = sorted(range(len(err)), key=lambda i: -err[i])[:6]
            print("largest local errors:")
            for i in order:
                s = st["segments"][i]
                c = f", chatter {ch[i]:.2f} deg/s" if ch else ""
                print(
                    f"  seg {i} [{s['t_start']:.1f}, {s['t_end']:.1f}] err {err[i]:.2e} "
                    f"|l|h {lh[i]:.2f} (lambda {s['lambda_of_max_abs'][0]:.2f}"
                    f"{s['lambda_of_max_abs'][1]:+.2f}i: {s['mode_of_max_abs']}) "
                    f"Re h {rh[i]:.2f} ({s['mode_of_max_real']}){c}"
                )
            order = sorted(range(len(err)), key=lambda i: -lh[i])[:4]
            print("largest |lambda| h:")
            for i in order:
                s = st["segments"][i]
                print(
                    f"  seg {i} [{s['t_start']:.1f}, {s['t_end']:.1f}] |l|h {lh[i]:.2f} "
                    f"lambda {s['lambda_of_max_abs'][0]:.2f}"
                    f"{s['lambda_of_max_abs'][1]:+.2f}i ({s['mode_of_max_abs']}) "
                    f"err {err[i]:.2e}"
                )
            print()


if __name__ == "__main__":
    main(sys.argv[1:])
