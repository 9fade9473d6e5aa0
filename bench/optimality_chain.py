#!/usr/bin/env python3
"""Issue 15's acceptance figures on one fixed mesh, by the chain that reaches the lowest
V(tf) this tool has: our homotopy on the smoothed model, IPOPT warm-started from its file
with the certificate's multipliers as duals, then our model continuation from IPOPT's
point down to TM-4302's exact |x|. Every stage is one `ttc solve` (`--fixed-mesh`) and
its file is checked by `ttc verify` against the problem it was solved with.

  bench/optimality_chain.py --ttc build/ttc --segments 6 --ratio 4 [--out DIR]

Stages (docs/optimality-chain.md says why this chain and what it measures):
  ours-smoothed   the homotopy, --objective-step tangent --newton-cg 50, e = --smoothing
  ipopt-warm      IPOPT, exact Hessian, --warm-start ours-smoothed (duals from the
                  multiplier estimate there)
  ipopt-primal    the same with --ipopt-primal-only (the duals' effect), unless
                  --no-primal
  ipopt-again     IPOPT warm from ipopt-warm's own file: a certified start, where
                  IPOPT should stop at once
  exact           the exact model from ipopt-warm's point through --abs-continuation
                  (default 0.25,0.0625), the same tangent steps
A stage whose start did not converge to a feasible point is not run. Prints one Markdown
row per stage: V(tf), final time, converged/feasible as `ttc solve` says, iterations,
CPU s (the solve's user + system time), the certificate's first-order error and the
active tolerance it kept, and `ttc verify`'s exit and failed checks. A fixed 6/24 or
12/48 mesh fails verify's local-error and dense-path checks (docs/mesh-refinement.md):
those V(tf) are the mesh's NLP optimum, not accurate trajectories.
"""
import argparse
import copy
import json
import os
import subprocess
import sys

from ttc_run import run_logged, solution_summary


def stage(args, name, problem, extra):
    out = os.path.join(args.out, name)
    os.makedirs(out, exist_ok=True)
    cmd = [args.ttc, "solve", problem, "--segments", str(args.segments), "--ratio",
           str(args.ratio), "--fixed-mesh", "--out", out, *extra]
    code, cpu = run_logged(cmd, os.path.join(out, "solve.log"))
    result = {"name": name, "command": " ".join(cmd), "exit": code, "cpu": cpu,
              "file": os.path.join(out, "solution.json")}
    summary = solution_summary(result["file"])
    if summary is None:
        result["ok"] = False
        return result
    result.update(summary, ok=bool(summary["converged"] and summary["feasible"]))
    check = subprocess.run([args.ttc, "verify", result["file"], "--problem", problem],
                           capture_output=True, text=True)
    with open(os.path.join(out, "verify.txt"), "w") as f:
        f.write(check.stdout + check.stderr)
    failed = [l.replace("NOT within tolerances:", "").strip()
              for l in check.stdout.splitlines() if l.startswith("NOT within tolerances")]
    result["verify"] = f"exit {check.returncode}" + (
        f" (fails: {failed[0]})" if failed else "")
    return result


def row(r):
    if "v_tf" not in r:
        return f"| {r['name']} | no solution file (exit {r['exit']}) | | | | | | | |"
    return (f"| {r['name']} | {r['v_tf']:.4f} | {r['final_time']:.1f} | "
            f"{'yes' if r['converged'] else 'no'} / {'yes' if r['feasible'] else 'no'} | "
            f"{r['iterations']} | {r['cpu']:.0f} | {r['first_order']:.1e} | "
            f"{r['active_tolerance']:.0e} | {r['verify']} |")


def main():
    a = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    a.add_argument("--ttc", default="build/ttc")
    a.add_argument("--problem", default="problems/hl20/hl20.json")
    a.add_argument("--segments", type=int, default=6)
    a.add_argument("--ratio", type=int, default=4)
    a.add_argument("--smoothing", type=float, default=1.0,
                   help="e (deg) of the smoothed model: the problem file's "
                        "vehicle.abs_smoothing_deg")
    a.add_argument("--continuation", default="0.25,0.0625",
                   help="--abs-continuation of the exact stage")
    a.add_argument("--ipopt-time-limit", type=float, default=1800)
    a.add_argument("--no-primal", action="store_true",
                   help="skip the primal-only IPOPT comparison")
    a.add_argument("--out", default="optimality_chain_out")
    args = a.parse_args()
    if not (args.smoothing > 0):
        a.error("--smoothing must be positive")
    os.makedirs(args.out, exist_ok=True)
    with open(args.problem) as f:
        exact = json.load(f)
    smoothed = copy.deepcopy(exact)
    smoothed["vehicle"]["abs_smoothing_deg"] = args.smoothing
    smoothed_path = os.path.join(args.out, "smoothed.json")
    with open(smoothed_path, "w") as f:
        json.dump(smoothed, f, indent=1)
    tangent = ["--objective-step", "tangent", "--newton-cg", "50"]
    ipopt = ["--solver", "ipopt", "--ipopt-hessian", "exact", "--time-limit",
             str(args.ipopt_time_limit)]

    print(f"{args.segments}/{args.segments * args.ratio}, smoothed e = {args.smoothing} "
          f"deg ({smoothed_path}), exact {args.problem}")
    print("| stage | V(tf) m/s | T s | converged / feasible | iterations | CPU s | "
          "first-order error | active tolerance | verify |")
    print("|---|---:|---:|---|---:|---:|---:|---:|---|")
    results = []
    ours = stage(args, "ours-smoothed", smoothed_path, tangent)
    results.append(ours)
    print(row(ours), flush=True)
    # The homotopy stops "not converged" after its step limit with a feasible point:
    # a warm start needs only the point.
    if ours.get("feasible"):
        warm = stage(args, "ipopt-warm", smoothed_path,
                     [*ipopt, "--warm-start", ours["file"]])
        results.append(warm)
        print(row(warm), flush=True)
        if not args.no_primal:
            primal = stage(args, "ipopt-primal", smoothed_path,
                           [*ipopt, "--warm-start", ours["file"], "--ipopt-primal-only"])
            results.append(primal)
            print(row(primal), flush=True)
        if warm.get("ok"):
            # The warm start itself: from IPOPT's own certified optimum it should stop
            # at once (the barrier starts at tol / 10 there, WarmStartBarrier).
            again = stage(args, "ipopt-again", smoothed_path,
                          [*ipopt, "--warm-start", warm["file"]])
            results.append(again)
            print(row(again), flush=True)
            final = stage(args, "exact", args.problem,
                          [*tangent, "--warm-start", warm["file"], "--abs-continuation",
                           args.continuation])
            results.append(final)
            print(row(final), flush=True)
    with open(os.path.join(args.out, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    for r in results:
        print(f"{r['name']}: {r['command']}")
    return 0 if all(r.get("feasible") for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
