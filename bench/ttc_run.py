"""Shared by the bench scripts: one `ttc` command run with its log and its CPU time, and
the figures of the solution file it wrote."""
import functools
import json
import math
import os
import subprocess


def run_logged(cmd, log_path, env=None):
    """Runs cmd with stdout and stderr to log_path, in this process's environment plus
    `env` (a dict, if given); returns (exit code, CPU s), the CPU its process used (user
    + system), which a loaded machine changes far less than the wall time."""
    environment = dict(os.environ, **env) if env else None
    with open(log_path, "w") as log_file:
        proc = subprocess.Popen(cmd, stdout=log_file, stderr=subprocess.STDOUT,
                                env=environment)
        _, wait_status, usage = os.wait4(proc.pid, 0)
    return os.waitstatus_to_exitcode(wait_status), usage.ru_utime + usage.ru_stime


def solution_summary(path):
    """A solution file's figures as a dict (v_tf, final_time, converged, feasible,
    iterations, first_order = max(stationarity, complementarity) and active_tolerance
    of its optimality section, NaN without one), or None when it cannot be read."""
    try:
        with open(path) as f:
            s = json.load(f)
        status = s["status"]
        optimality = s.get("optimality", {})
        return {
            "v_tf": s["objective"]["value"], "final_time": s["final_time"],
            "converged": status["converged"], "feasible": status["feasible"],
            "iterations": status["solver_iterations"],
            "first_order": max(optimality.get("stationarity", math.nan),
                               optimality.get("complementarity", math.nan)),
            "active_tolerance": optimality.get("active_tolerance", math.nan)}
    except (OSError, KeyError, TypeError, ValueError):
        return None


@functools.lru_cache(maxsize=None)
def knows_threads(ttc):
    """Whether this ttc binary's `solve` has --threads (issue 16's baseline 5768cf2 has
    not)."""
    try:
        out = subprocess.run([ttc, "solve", "--help"], capture_output=True, text=True,
                             timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return "--threads" in out.stdout + out.stderr


def one_thread_when_shared(ttc, jobs, options):
    """["--threads", "1"] when `jobs` solves share the machine and the options do not
    name --threads: `ttc solve` defaults to two evaluation threads (the output is the
    same at any count), and two of those at a time on two cores would time each other."""
    if jobs > 1 and not any(o.startswith("--threads") for o in options) \
            and knows_threads(ttc):
        return ["--threads", "1"]
    return []
