#!/usr/bin/env python3
"""A scan in the free final time: which KKT point our homotopy ends at depends on its
start (docs/optimality-chain.md), and on the smoothed HL-20 6/24 the final time tells
them apart (KKT points at T = 105.4, 109.2, 118.8 and 119.6 s). For each T in --times the
problem is solved from the guess with the final time held in [T, T + --width] (the
guess's final time at the window's centre), then released: warm-started from that file
on the problem as given. One Markdown row per T; the lowest released V(tf) is the scan's
answer. Then, from that file, unless switched off:
  exact   the exact model (abs_smoothing_deg 0) through --abs-continuation
          0.25,0.0625, the same objective step (--no-exact: skip)
  ipopt   IPOPT, exact Hessian, warm-started with the certificate's duals
          (--no-ipopt: skip)
With --carry-to S the lowest file is also carried onto the finer mesh S/(S * ratio)
(`--warm-start` of another mesh: its own interpolants) and solved there with the same
steps, T free; the exact and IPOPT stages then run from that file too, on that mesh.

  bench/final_time_scan.py --ttc build/ttc [--problem P] [--smoothing 1]
                           [--times 95,100,105,110,115,120] [--segments 6 --ratio 4]
                           [--step sqp] [--jobs 2] [--carry-to 12]

Every solve is `ttc solve ... --fixed-mesh --objective-step STEP` (sqp by default;
tangent adds --newton-cg 50), plus --extra. --jobs windows run at once (CPU s is each
solve's own user + system time, which sharing the machine changes far less than the
wall time). A fixed 6/24 mesh fails verify's local-error and dense-path checks
(docs/mesh-refinement.md), so the files are not run through `ttc verify` here.
"""
import argparse
import concurrent.futures
import copy
import json
import os
import sys

from ttc_run import one_thread_when_shared, run_logged, solution_summary


def run(cmd, out, jobs):
    """cmd (its --out is `out`) with its log in out, `jobs` solves at a time; the exit,
    CPU s and the file's figures."""
    os.makedirs(out, exist_ok=True)
    cmd = cmd + one_thread_when_shared(cmd[0], jobs, cmd)
    code, cpu = run_logged(cmd, os.path.join(out, "solve.log"))
    r = {"exit": code, "cpu": cpu, "file": os.path.join(out, "solution.json")}
    r.update(solution_summary(r["file"]) or {"feasible": False})
    return r


def solve(args, problem, out, extra, segments=None):
    step = ["--objective-step", args.step]
    if args.step == "tangent":
        step += ["--newton-cg", "50"]
    segments = segments or args.segments
    return run([args.ttc, "solve", problem, "--segments", str(segments), "--ratio",
                str(args.ratio), "--fixed-mesh", *step, *args.extra.split(), "--out",
                out, *extra], out, args.jobs)


def cell(r):
    if "v_tf" not in r:
        return f"exit {r['exit']} | | | |"
    return (f"{r['v_tf']:.4f}{'' if r['feasible'] else ' (infeasible)'} | "
            f"{r['final_time']:.1f} | "
            f"{r['iterations']} | {r['cpu']:.0f} |")


def main():
    a = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    a.add_argument("--ttc", default="build/ttc")
    a.add_argument("--problem", default="problems/hl20/hl20.json")
    a.add_argument("--smoothing", type=float, default=1.0,
                   help="vehicle.abs_smoothing_deg of the problem solved (0: as given)")
    a.add_argument("--times", default="95,100,105,110,115,120")
    a.add_argument("--width", type=float, default=1.0)
    a.add_argument("--segments", type=int, default=6)
    a.add_argument("--ratio", type=int, default=4)
    a.add_argument("--step", default="sqp", choices=["sqp", "tangent"],
                   help="--objective-step of every solve")
    a.add_argument("--jobs", type=int, default=1, help="windows solved at once")
    a.add_argument("--no-exact", action="store_true")
    a.add_argument("--no-ipopt", action="store_true")
    a.add_argument("--carry-to", type=int, default=0, metavar="S",
                   help="also solve on S coarse segments (same ratio) from the lowest "
                        "file, and run the stages after the scan from there too")
    a.add_argument("--extra", default="", help="more ttc solve options, space-separated")
    a.add_argument("--out", default="final_time_scan_out")
    args = a.parse_args()
    try:
        times = [float(x) for x in args.times.split(",")]
    except ValueError:
        a.error("--times: comma-separated numbers")
    if not times or any(not (t > 0) for t in times) or not (args.width > 0):
        a.error("--times must be positive and --width positive")
    if args.carry_to < 0:
        a.error("--carry-to must be a positive number of coarse segments")
    os.makedirs(args.out, exist_ok=True)
    with open(args.problem) as f:
        base = json.load(f)
    if args.smoothing > 0:
        base["vehicle"]["abs_smoothing_deg"] = args.smoothing
    released_path = os.path.join(args.out, "problem.json")
    with open(released_path, "w") as f:
        json.dump(base, f, indent=1)
    print(f"{args.segments}/{args.segments * args.ratio}, {args.problem}, "
          f"abs_smoothing_deg {args.smoothing if args.smoothing > 0 else 'as given'}")
    print("| T window s | held: V(tf) m/s | T s | iterations | CPU s | released: V(tf) "
          "m/s | T s | iterations | CPU s | released first-order error |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")

    def window(t):
        held = copy.deepcopy(base)
        held["final_time"]["lower"] = t
        held["final_time"]["upper"] = t + args.width
        held["guess"]["final_time"] = t + args.width / 2
        held_path = os.path.join(args.out, f"T{t:g}.json")
        with open(held_path, "w") as f:
            json.dump(held, f, indent=1)
        h = solve(args, held_path, os.path.join(args.out, f"T{t:g}_held"), [])
        r = None
        if h.get("feasible"):
            r = solve(args, released_path, os.path.join(args.out, f"T{t:g}_released"),
                      ["--warm-start", h["file"]])
        return t, h, r

    best = None
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for t, h, r in pool.map(window, times):
            row = f"| [{t:g}, {t + args.width:g}] | {cell(h)} "
            if r is None:
                row += "not run | | | | |"
            else:
                row += f"{cell(r)} {r.get('first_order', float('nan')):.1e} |"
                if r.get("feasible") and (best is None or r["v_tf"] < best[1]["v_tf"]):
                    best = (t, r)
            print(row, flush=True)
    if best is None:
        print("no window gave a feasible released point")
        return 1
    print(f"lowest released: {best[1]['v_tf']:.4f} m/s from the window at {best[0]:g} s "
          f"({best[1]['file']}), first-order error {best[1]['first_order']:.1e}")
    starts = [(f"{args.segments}/{args.segments * args.ratio}", args.segments,
               best[1]["file"], "")]
    if args.carry_to:
        mesh = f"{args.carry_to}/{args.carry_to * args.ratio}"
        c = solve(args, released_path, os.path.join(args.out, "carried"),
                  ["--warm-start", best[1]["file"]], segments=args.carry_to)
        if not c.get("feasible"):
            print(f"carried onto {mesh}: not feasible (exit {c['exit']}, "
                  f"{c['cpu']:.0f} CPU s)")
            return 1
        print(f"carried onto {mesh}: {c['v_tf']:.4f} m/s, T {c['final_time']:.1f} s, "
              f"{c['iterations']} iterations, {c['cpu']:.0f} CPU s, first-order error "
              f"{c['first_order']:.1e} ({c['file']})", flush=True)
        starts.append((mesh, args.carry_to, c["file"], "carried_"))
    follow_stages(args, base, released_path, starts)
    return 0


def follow_stages(args, base, released_path, starts):
    """The exact-model and IPOPT stages from each (mesh name, coarse segments, file,
    folder prefix) in starts."""
    exact_path = os.path.join(args.out, "exact.json")
    exact = copy.deepcopy(base)
    exact["vehicle"]["abs_smoothing_deg"] = 0
    with open(exact_path, "w") as f:
        json.dump(exact, f, indent=1)
    follow = []
    for mesh, segments, start, prefix in starts:
        if not args.no_exact:
            follow.append((f"{mesh} exact, --abs-continuation 0.25,0.0625", exact_path,
                           ["--warm-start", start, "--abs-continuation",
                            "0.25,0.0625"], prefix + "exact", segments))
        if not args.no_ipopt:
            follow.append((f"{mesh} IPOPT warm, exact Hessian", released_path,
                           ["--warm-start", start, "--solver", "ipopt",
                            "--ipopt-hessian", "exact"], prefix + "ipopt", segments))
    if follow:
        print("| from the lowest | V(tf) m/s | T s | iterations | CPU s | converged | "
              "first-order error |")
        print("|---|---:|---:|---:|---:|---|---:|")

    def follow_on(item):
        name, problem, extra, folder, segments = item
        out = os.path.join(args.out, folder)
        if folder.endswith("ipopt"):  # IPOPT solves the start's mesh; no homotopy options
            r = run([args.ttc, "solve", problem, "--fixed-mesh", *extra, "--out", out],
                    out, args.jobs)
        else:
            r = solve(args, problem, out, extra, segments=segments)
        return name, r

    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for name, r in pool.map(follow_on, follow):
            converged = r.get("converged")
            print(f"| {name} | {cell(r)} {converged} | "
                  f"{r.get('first_order', float('nan')):.1e} |", flush=True)


if __name__ == "__main__":
    sys.exit(main())
