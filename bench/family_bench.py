#!/usr/bin/env python3
"""The approach family of issue 19: variants of problems/hl20/hl20.json (final heading 0 to
180 deg, initial heading 0 to 60 deg, end point up to 0.05 deg off the paper's in latitude
and longitude), each solved from the guess with one `ttc solve` on a fixed mesh (or, with
--mesh-tolerance, refined from it until every segment's local error is within the
tolerance) and, when it converged, checked by `ttc verify`. Prints one Markdown row per variant: success,
V(tf), solver iterations, wall time (of the solve, as `ttc solve` reports it).

  bench/family_bench.py --ttc build/ttc --segments 6 --ratio 4 [--mesh-tolerance TOL]
                        [--only N,M] [--out DIR] [--jobs J]

With --jobs 2 two variants run at a time (each `ttc solve` at --threads 1); rows are still
printed in the variants' order. CPU s is the solve's own user + system time, which a
loaded machine changes far less than the wall time.
"""
import argparse
import concurrent.futures
import copy
import json
import os
import subprocess
import sys
import time

from ttc_run import one_thread_when_shared, run_logged

# (name, initial psi deg, final psi deg, final phi offset deg, final lambda offset deg)
VARIANTS = [
    ("paper", 0, 90, 0, 0),
    ("psif0", 0, 0, 0, 0),
    ("psif30", 0, 30, 0, 0),
    ("psi0_30", 30, 90, 0, 0),
    ("psif45", 0, 45, 0, 0),
    ("psif60", 0, 60, 0, 0),
    ("psif120", 0, 120, 0, 0),
    ("psif150", 0, 150, 0, 0),
    ("psif180", 0, 180, 0, 0),
    ("psi0_15", 15, 90, 0, 0),
    ("psi0_45", 45, 90, 0, 0),
    ("psi0_60", 60, 90, 0, 0),
    ("psi0_60_psif0", 60, 0, 0, 0),
    ("psi0_30_psif150", 30, 150, 0, 0),
    ("dphi+0.05", 0, 90, 0.05, 0),
    ("dphi-0.05", 0, 90, -0.05, 0),
    ("dlam+0.05", 0, 90, 0, 0.05),
    ("dlam-0.05", 0, 90, 0, -0.05),
    ("dphi+0.05_dlam+0.05", 0, 90, 0.05, 0.05),
    ("dphi-0.05_dlam-0.05", 0, 90, -0.05, -0.05),
    ("dphi+0.05_dlam-0.05_psif45", 0, 45, 0.05, -0.05),
    ("dphi-0.05_dlam+0.05_psif135", 0, 135, -0.05, 0.05),
]


# verify's gated checks (src/check/verify.cc VerifyReport::Failures; propagation is
# reported, not gated): a row names those that pass and those that fail.
CHECKS = ["defects", "path constraints", "terminal constraints", "bounds",
          "dense path constraints", "local error", "model validity range"]


def verify_text(failed_line):
    # The failures are joined by spaces: match the longest check name at each place.
    rest = failed_line.replace("NOT within tolerances:", "").strip()
    fails = []
    while rest:
        name = next((c for c in sorted(CHECKS, key=len, reverse=True)
                     if rest.startswith(c)), None)
        if name is None:
            fails.append(rest)
            break
        fails.append(name)
        rest = rest[len(name):].strip()
    passes = [c for c in CHECKS if c not in fails]
    return "passes " + ", ".join(passes) + "; fails " + (", ".join(fails) or "nothing")


def start_text(msg):
    if "restarted from boundary-condition continuation" in msg:
        i = msg.find("boundary-condition continuation from the")
        tail = msg[i:].split(";")[0].split(" (segments")[0]
        steps = tail[tail.find(", ") + 2:] if ", " in tail else ""
        return "bc continuation from the paper's case: " + steps
    if "restarted from the track guess" in msg:
        return "track guess"
    tried = []
    if "track guess" in msg:
        tried.append("track guess")
    if "boundary-condition continuation" in msg:
        tried.append("bc continuation")
    return "guess" + ("; tried " + ", ".join(tried) if tried else "")


def variant_file(base, v, directory):
    name, psi0, psif, dphi, dlam = v
    j = copy.deepcopy(base)
    j["initial_conditions"]["psi_deg"] = psi0
    j["final_conditions"]["psi_deg"] = psif
    j["final_conditions"]["phi_deg"] = round(base["final_conditions"]["phi_deg"] + dphi, 6)
    j["final_conditions"]["lambda_deg"] = round(
        base["final_conditions"]["lambda_deg"] + dlam, 6)
    path = os.path.join(directory, name + ".json")
    with open(path, "w") as f:
        json.dump(j, f, indent=1)
    return path


def run_variant(args, base, mesh, v):
    """Solves and verifies one variant; returns (row, outcome) with outcome one of
    "verified", "unverified", "diagnosed", "other"."""
    problem = variant_file(base, v, args.out)
    out = os.path.join(args.out, v[0])
    os.makedirs(out, exist_ok=True)
    cmd = [args.ttc, "solve", problem, "--segments", str(args.segments), "--ratio",
           str(args.ratio), *mesh, "--out", out]
    cmd += one_thread_when_shared(args.ttc, args.jobs, cmd)
    returncode, cpu = run_logged(cmd, os.path.join(out, "solve.log"))
    try:
        with open(os.path.join(out, "solution.json")) as f:
            solution_json = json.load(f)
        status = solution_json["status"]
        v_tf = solution_json["objective"]
    except (OSError, KeyError, ValueError):
        status, v_tf = None, None
    outcome = "other"
    if status is None:
        result, v_str, iters, wall, start = (f"error (exit {returncode})", "", "", "",
                                             "")
        segments = ""
    else:
        verified = False
        if status["converged"] and status["feasible"]:
            check = subprocess.run([args.ttc, "verify", os.path.join(out, "solution.json"),
                                    "--problem", problem], capture_output=True, text=True)
            with open(os.path.join(out, "verify.txt"), "w") as f:
                f.write(check.stdout)
            verified = check.returncode == 0
            failed = [l for l in check.stdout.splitlines()
                      if l.startswith("NOT within tolerances")]
        if verified:
            result = "solved, verified"
            outcome = "verified"
        elif status["converged"] and status["feasible"]:
            # On 6/24 and 12/48 verify's dense-path and local-error checks fail for
            # the paper's case too (the mesh-accuracy issue): named, not hidden.
            result = "solved; verify " + (
                verify_text(failed[0]) if failed else f"exit {check.returncode}")
            outcome = "unverified"
        elif status["feasible"]:
            result = "feasible, not converged"
        else:
            result = "no feasible point"
            diagnosis = solution_json.get("diagnosis")
            if isinstance(diagnosis, dict):
                result += "; diagnosis: " + diagnosis.get("summary", "").replace("|", "/")
                outcome = "diagnosed"
        mesh_section = solution_json.get("mesh")
        if isinstance(mesh_section, dict) and mesh_section.get("passes"):
            segments = "/".join(str(n) for n in mesh_section["passes"][-1]["segments"])
            if not mesh_section.get("converged"):
                result += " (mesh: " + mesh_section.get("message", "").split(" (segments")[
                    0].replace("|", "/") + ")"
        else:
            segments = "/".join(str(n) for n in solution_json.get("scheme", {}).get(
                "segments", []))
        value = v_tf.get("value") if isinstance(v_tf, dict) else v_tf
        v_str = f"{value:.4f}" if isinstance(value, (int, float)) else str(value)
        iters = str(status["solver_iterations"])
        wall = f"{status['wall_time_s']:.0f}"
        start = start_text(status["message"])
    row = (f"| {v[0]} | {v[1]} | {v[2]} | {v[3]} | {v[4]} | {result} | {segments} | "
           f"{v_str} | {iters} | {wall} | {cpu:.0f} | {start} |")
    return row, outcome


def main():
    a = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    a.add_argument("--ttc", default="build/ttc")
    a.add_argument("--problem", default="problems/hl20/hl20.json")
    a.add_argument("--segments", type=int, default=6)
    a.add_argument("--ratio", type=int, default=4)
    a.add_argument("--mesh-tolerance", type=float, default=0,
                   help="refine from the mesh given to this local error (0: fixed mesh)")
    a.add_argument("--out", default="family_out")
    a.add_argument("--only", default="", help="comma-separated variant names")
    a.add_argument("--list", action="store_true", help="print the variants and stop")
    a.add_argument("--jobs", type=int, default=1, help="variants solved at a time")
    args = a.parse_args()
    with open(args.problem) as f:
        base = json.load(f)
    os.makedirs(args.out, exist_ok=True)
    by_name = {v[0]: v for v in VARIANTS}
    if args.only:  # in the order given
        unknown = [n for n in args.only.split(",") if n not in by_name]
        if unknown:
            a.error("unknown variant(s): " + ", ".join(unknown))
        chosen = [by_name[n] for n in args.only.split(",")]
    else:
        chosen = VARIANTS
    if args.list:
        for v in chosen:
            print(*v)
        return 0
    mesh = (["--mesh-tolerance", repr(args.mesh_tolerance)] if args.mesh_tolerance > 0
            else ["--fixed-mesh"])
    print(f"ttc solve VARIANT --segments {args.segments} --ratio {args.ratio} "
          f"{' '.join(mesh)}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
          f"load average {os.getloadavg()[0]:.1f} at start, {args.jobs} at a time")
    print("| variant | psi(0) | psi(tf) | dphi | dlambda | result | segments | V(tf) m/s "
          "| iterations | wall s | CPU s | start |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    counts = {"verified": 0, "unverified": 0, "diagnosed": 0, "other": 0}
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = [pool.submit(run_variant, args, base, mesh, v) for v in chosen]
        for future in futures:  # in the variants' order
            row, outcome = future.result()
            counts[outcome] += 1
            print(row, flush=True)
    solved, solved_unverified, diagnosed = (counts["verified"], counts["unverified"],
                                            counts["diagnosed"])
    print(f"\n{solved} of {len(chosen)} solved and verified; {solved_unverified} more "
          f"converged and feasible but not passed by verify; {diagnosed} with no feasible "
          "point, diagnosed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
