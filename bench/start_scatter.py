#!/usr/bin/env python3
"""How much a fixed-mesh solve's end point depends on its start (docs/bound-steps.md): the
same `ttc solve --fixed-mesh` from copies of the problem file whose guess final time is
moved by tiny amounts (default +-1e-6, +-1e-5, +-1e-4 s, and the file's own), one row a
start, then the spread of V(tf) and of the iterations. A setting or a build compared on
one start compares two draws of this spread; with --base-ttc both builds run from every
start, alternated, and the medians are compared.

  bench/start_scatter.py --ttc build/ttc [--base-ttc OTHER [--base-problem FILE]
                         [--base-options "..."]] [--segments 12 --ratio 4]
                         [--deltas 0,1e-6,-1e-6,...] [--jobs J] [--out DIR]
                         [--ttc-options "..."] [--refined]
                         [--env NAME=VALUE ...] [--base-env NAME=VALUE ...]

--ttc solves with --fixed-mesh; the base build gets --base-options instead (default
"--fixed-mesh"; give "" for a build from before the flag, such as issue 16's 5768cf2, whose
solve was the fixed mesh) and its own problem file if --base-problem says so (5768cf2's
file: `git show 5768cf2:problems/hl20/hl20.json`), with the same moves of its guess.

--refined drops --fixed-mesh from --ttc's solves (and from the base's default options):
the problem file's mesh section then refines from that mesh, as the main command does.

--env and --base-env add environment variables to one side's solves only (each may
repeat), so that a build's experiment hook (an environment variable it reads) is
compared with the same binary without it, alternated from every start under the same
load: `--ttc T --base-ttc T --env TTC_SOME_HOOK=1`.

Which starts: a default chosen by comparing on some starts was selected on that draw,
and a variant compared on the same starts starts behind it (docs/mesh-refinement.md,
"The same variants from four other starts"). Compare on starts that did not choose the
default.

With --jobs 2 two solves run at a time, each at --threads 1 unless the options say: the
V(tf) and iteration columns are exact (a solve is deterministic at any thread count),
the wall times are then shared.
CPU s is the solve's user + system time.
"""
import argparse
import concurrent.futures
import copy
import json
import os
import shlex
import statistics
import sys
import time

from ttc_run import one_thread_when_shared, run_logged, solution_summary

DEFAULT_DELTAS = [0.0, 1e-6, -1e-6, 1e-5, -1e-5, 1e-4, -1e-4]


def start_file(base, delta, directory, name="start"):
    """The problem file with its guess final time moved by delta s; its path."""
    problem = copy.deepcopy(base)
    problem["guess"]["final_time"] = base["guess"]["final_time"] + delta
    path = os.path.join(directory, f"{name}_{delta:+g}.json")
    with open(path, "w") as f:
        json.dump(problem, f, indent=1)
    return path


def run_one(args, ttc, label, problem, delta, options, env):
    out = os.path.join(args.out, f"{label}_{delta:+g}")
    os.makedirs(out, exist_ok=True)
    cmd = [ttc, "solve", problem, "--segments", str(args.segments),
           "--ratio", str(args.ratio), "--out", out, "--quiet"]
    cmd += shlex.split(options)
    cmd += one_thread_when_shared(ttc, args.jobs, cmd)
    began = time.monotonic()
    code, cpu = run_logged(cmd, os.path.join(out, "log.txt"), env)
    wall = time.monotonic() - began
    summary = solution_summary(os.path.join(out, "solution.json"))
    return {"label": label, "delta": delta, "exit": code, "cpu": cpu, "wall": wall,
            "summary": summary}


def describe(rows):
    """min / median / max of V(tf) and iterations over the rows that converged feasible."""
    good = [r["summary"] for r in rows
            if r["exit"] == 0 and r["summary"] and r["summary"]["feasible"]]
    if not good:
        return "no start converged to a feasible point"
    v = [s["v_tf"] for s in good]
    its = [s["iterations"] for s in good]
    return (f"{len(good)} of {len(rows)} starts converged and feasible; V(tf) min "
            f"{min(v):.4f}, median {statistics.median(v):.4f}, max {max(v):.4f} m/s "
            f"(spread {max(v) - min(v):.4f}); iterations min {min(its)}, median "
            f"{statistics.median(its):.0f}, max {max(its)}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--ttc", required=True, help="the ttc binary to measure")
    parser.add_argument("--base-ttc", help="a second build, run from the same starts")
    parser.add_argument("--base-problem", help="the base build's problem file "
                        "(default: --problem)")
    parser.add_argument("--base-options", default=None,
                        help="the base build's solve options (default --fixed-mesh, "
                        "or none with --refined)")
    parser.add_argument("--problem", default="problems/hl20/hl20.json")
    parser.add_argument("--segments", type=int, default=12)
    parser.add_argument("--ratio", type=int, default=4)
    parser.add_argument("--deltas", default=",".join(f"{d:g}" for d in DEFAULT_DELTAS),
                        help="moves of the guess final time, s, comma-separated")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--out", default="start_scatter_work")
    parser.add_argument("--ttc-options", default="",
                        help="more options for --ttc's solves, e.g. \"--max-steps 5\"")
    parser.add_argument("--refined", action="store_true",
                        help="refine as the problem file's mesh section says (no "
                        "--fixed-mesh): the main command from each start")
    parser.add_argument("--env", action="append", default=[], metavar="NAME=VALUE",
                        help="an environment variable for --ttc's solves only (repeat)")
    parser.add_argument("--base-env", action="append", default=[], metavar="NAME=VALUE",
                        help="an environment variable for the base's solves only")
    args = parser.parse_args()
    def environment(pairs, flag):
        env = {}
        for pair in pairs:
            name, sep, value = pair.partition("=")
            if not sep or not name:
                sys.exit(f"{flag}: not NAME=VALUE: {pair!r}")
            env[name] = value
        return env
    ttc_env = environment(args.env, "--env")
    base_env = environment(args.base_env, "--base-env")
    fixed = "" if args.refined else "--fixed-mesh"
    if args.base_options is None:
        args.base_options = fixed
    try:
        deltas = [float(d) for d in args.deltas.split(",") if d.strip()]
    except ValueError:
        sys.exit(f"--deltas: not a comma-separated list of numbers: {args.deltas!r}")
    if not deltas or args.jobs < 1 or args.segments < 1 or args.ratio < 1:
        sys.exit("--deltas needs at least one value; --jobs, --segments, --ratio >= 1")
    if len({f"{d:+g}" for d in deltas}) != len(deltas):
        sys.exit(f"--deltas: a value repeats (each start needs its own folder): {args.deltas!r}")
    def load(path):
        with open(path) as f:
            problem = json.load(f)
        if "guess" not in problem or "final_time" not in problem["guess"]:
            sys.exit(f"{path}: no guess.final_time to move")
        return problem
    problem_file = load(args.problem)
    base_file = load(args.base_problem) if args.base_problem else problem_file
    os.makedirs(args.out, exist_ok=True)
    builds = [("ttc", args.ttc)] + ([("base", args.base_ttc)] if args.base_ttc else [])
    tasks = []
    for delta in deltas:
        ours = start_file(problem_file, delta, args.out)
        theirs = start_file(base_file, delta, args.out, "base") if args.base_problem else ours
        tasks.append(("ttc", args.ttc, ours, delta, fixed + " " + args.ttc_options, ttc_env))
        if args.base_ttc:  # alternated: each start runs both builds in turn
            tasks.append(("base", args.base_ttc, theirs, delta, args.base_options, base_env))
    print(f"{args.problem} {'refined from' if args.refined else 'on fixed'} "
          f"{args.segments}/{args.segments * args.ratio}, "
          f"{len(deltas)} starts, builds: " + ", ".join(f"{l} = {t}" for l, t in builds)
          + "".join(f"; {l} with {' '.join(f'{k}={v}' for k, v in e.items())}"
                    for l, e in (("ttc", ttc_env), ("base", base_env)) if e))
    print("| build | guess final time - file's (s) | exit | V(tf) m/s | iterations | "
          "feasible | wall s | CPU s |")
    print("| --- | ---: | ---: | ---: | ---: | --- | ---: | ---: |")
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = [pool.submit(run_one, args, ttc, label, problem, delta, options, env)
                   for label, ttc, problem, delta, options, env in tasks]
        rows = [f.result() for f in futures]
    for r in rows:
        s = r["summary"]
        v = f"{s['v_tf']:.4f}" if s else "-"
        its = str(s["iterations"]) if s else "-"
        feasible = ("yes" if s["feasible"] else "no") if s else "-"
        print(f"| {r['label']} | {r['delta']:+g} | {r['exit']} | {v} | {its} | "
              f"{feasible} | {r['wall']:.1f} | {r['cpu']:.1f} |")
    for label, _ in builds:
        print(f"{label}: " + describe([r for r in rows if r["label"] == label]))
    if args.base_ttc:
        def median_cpu(label):
            return statistics.median(r["cpu"] for r in rows if r["label"] == label)
        def median_wall(label):
            return statistics.median(r["wall"] for r in rows if r["label"] == label)
        print(f"median CPU ratio ttc / base: {median_cpu('ttc') / median_cpu('base'):.3f}")
        print(f"median wall ratio ttc / base: {median_wall('ttc') / median_wall('base'):.3f}"
              + (" (two solves at a time: wall times shared)" if args.jobs > 1 else ""))
    failed = [r for r in rows if r["exit"] not in (0, 3)]
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
