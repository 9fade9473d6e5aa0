#!/usr/bin/env python3
"""Turns sparsity_bench's JSON output into the Markdown tables of docs/sparsity.md.

  ./build/bench/sparsity_bench --benchmark_repetitions=5 \\
      --benchmark_report_aggregates_only=true \\
      --benchmark_out=sparsity.json --benchmark_out_format=json
  python3 scripts/sparsity_table.py sparsity.json [--time cpu|real]

Times are the medians of the repetitions (CPU time by default: on a shared machine it
leaves out the time spent waiting for a core; Ceres' linear solver time is its own wall
clock either way). Counts are the same in every repetition.
"""
import argparse
import json
import math
import re
import sys

BACKENDS = [("SuiteSparse", "SuiteSparse"), ("Eigen", "Eigen"), ("CXSparse", "CXSparse")]
# ceres::SparseLinearAlgebraLibraryType values
CERES_LIBRARY = {0: "SuiteSparse", 2: "Eigen", 1: "CXSparse"}
UNIT = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}


def load(path, time_key):
    with open(path) as f:
        data = json.load(f)
    runs = {}
    repetitions = None
    for b in data["benchmarks"]:
        if b.get("aggregate_name") != "median":
            continue
        repetitions = b.get("repetitions", repetitions)
        name = b["run_name"]
        kind = name.split("/")[0][len("BM_"):]
        args = {k: int(v) for k, v in re.findall(r"(\w+):(\d+)", name)}
        args.pop("iterations", None)
        key = (kind, args["slow"], args["ratio"], args.get("pattern", args.get("library")))
        # Manual time (Ceres' own timer) is reported as real time.
        t = b["real_time"] if "manual_time" in name else b[time_key]
        runs[key] = dict(b, ms=t * UNIT[b["time_unit"]])
    return data.get("context", {}), runs, repetitions


def scheme(slow, ratio):
    return (f"standard {slow}" if ratio == 1
            else f"two-timescale {slow}/{slow * ratio}")


def meshes(runs):
    seen = []
    for kind, slow, ratio, _ in runs:
        if kind == "Jacobian" and (slow, ratio) not in seen:
            seen.append((slow, ratio))
    return seen


def thousands(x):
    return f"{int(round(x)):,}"


def ms(x):
    return "-" if x is None else (f"{x:.3g}" if x < 100 else f"{x:.0f}")


def get(runs, kind, slow, ratio, third=None, field="ms"):
    r = runs.get((kind, slow, ratio, third))
    return None if r is None else r.get(field)


def fit_exponent(xs, ys):
    """Least-squares slope of log y against log x."""
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    return (sum((a - mx) * (b - my) for a, b in zip(lx, ly)) /
            sum((a - mx) ** 2 for a in lx))


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("json")
    p.add_argument("--time", choices=["cpu", "real"], default="cpu")
    a = p.parse_args()
    context, runs, repetitions = load(a.json, a.time + "_time")
    out = []
    w = out.append
    w(f"Medians of {repetitions} repetitions, {a.time} time, ms; "
      f"{context.get('num_cpus', '?')} CPUs, {context.get('date', '')}.\n")

    w("### Sizes (structural pattern; Ceres' stored block-dense pattern in brackets)\n")
    w("| scheme | rows | cols | paper's dense count | Jacobian nnz | J^T J nnz (upper) "
      "| L nnz SuiteSparse / Eigen / CXSparse | fill nnz(L)/nnz(J^T J) "
      "| factor flops (millions) SuiteSparse / Eigen / CXSparse |")
    w("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for slow, ratio in meshes(runs):
        j = runs[("Jacobian", slow, ratio, None)]
        row = [scheme(slow, ratio), thousands(j["rows"]), thousands(j["cols"]),
               thousands(j["paper_dense"]),
               f"{thousands(j['jac_nnz'])} ({thousands(j['jac_stored'])})"]
        jtj = [get(runs, "FactorSuiteSparse", slow, ratio, p, "jtj_nnz") for p in (0, 1)]
        row.append(f"{thousands(jtj[0])} ({thousands(jtj[1])})")
        lnz = [get(runs, "Factor" + b, slow, ratio, 0, "L_nnz") for b, _ in BACKENDS]
        row.append(" / ".join(thousands(x) for x in lnz))
        fills = [get(runs, "Factor" + b, slow, ratio, 0, "fill") for b, _ in BACKENDS]
        stored = [get(runs, "Factor" + b, slow, ratio, 1, "fill") for b, _ in BACKENDS]
        row.append(f"{min(fills):.3f}-{max(fills):.3f} ({min(stored):.3f}-{max(stored):.3f})")
        flops = [get(runs, "Factor" + b, slow, ratio, 0, "flops") for b, _ in BACKENDS]
        row.append("-" if None in flops else " / ".join(f"{x / 1e6:.3g}" for x in flops))
        w("| " + " | ".join(row) + " |")
    w("")

    w("### Times (ms): evaluation, and J^T J + D factored once\n")
    w("Analyze: ordering + symbolic analysis (once per solve). Factor: numeric "
      "refactorization (every iteration). Columns per back end: SuiteSparse / Eigen / "
      "CXSparse. Ceres: `Solver::Summary::linear_solver_time_in_seconds` per "
      "Levenberg-Marquardt iteration, SPARSE_NORMAL_CHOLESKY, one thread.\n")
    w("| scheme | residuals | Jacobian | analyze (structural) | factor (structural) "
      "| factor (Ceres' stored pattern) | Ceres linear solver / iteration |")
    w("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for slow, ratio in meshes(runs):
        def three(prefix, third):
            return " / ".join(ms(get(runs, prefix + b, slow, ratio, third))
                              for b, _ in BACKENDS)
        ceres = " / ".join(ms(get(runs, "CeresLinearSolver", slow, ratio, lib))
                           for lib in (0, 2, 1))
        w(f"| {scheme(slow, ratio)} | {ms(get(runs, 'Residuals', slow, ratio))} "
          f"| {ms(get(runs, 'Jacobian', slow, ratio))} | {three('Analyze', 0)} "
          f"| {three('Factor', 0)} | {three('Factor', 1)} | {ceres} |")
    w("")

    if ("Jacobian", 12, 4, None) in runs and ("Jacobian", 48, 1, None) in runs:
        w("### Two-timescale 12/48 over standard 48 (same fine grid)\n")
        w("| quantity | standard 48 | 12/48 | ratio 12/48 : 48 |")
        w("| --- | ---: | ---: | ---: |")

        def line(label, f, fmt):
            s, t = f(48, 1), f(12, 4)
            if s is None or t is None:
                return
            w(f"| {label} | {fmt(s)} | {fmt(t)} | {t / s:.3f} |")

        line("paper's dense count", lambda s, r: get(runs, "Jacobian", s, r, None,
                                                     "paper_dense"), thousands)
        line("Jacobian structural nnz", lambda s, r: get(runs, "Jacobian", s, r, None,
                                                         "jac_nnz"), thousands)
        line("Jacobian stored by Ceres", lambda s, r: get(runs, "Jacobian", s, r, None,
                                                          "jac_stored"), thousands)
        line("J^T J nnz (upper, structural)",
             lambda s, r: get(runs, "FactorSuiteSparse", s, r, 0, "jtj_nnz"), thousands)
        for b, _ in BACKENDS:
            line(f"L nnz, {b}", lambda s, r, b=b: get(runs, "Factor" + b, s, r, 0, "L_nnz"),
                 thousands)
        if get(runs, "FactorEigen", 48, 1, 0, "flops") is not None:
            for b, _ in BACKENDS:
                line(f"factor flops, {b}",
                     lambda s, r, b=b: get(runs, "Factor" + b, s, r, 0, "flops"), thousands)
        for b, _ in BACKENDS:
            line(f"factor time, {b} (ms)",
                 lambda s, r, b=b: get(runs, "Factor" + b, s, r, 0), ms)
        for lib in (0, 2, 1):
            line(f"Ceres linear solver, {CERES_LIBRARY[lib]} (ms)",
                 lambda s, r, lib=lib: get(runs, "CeresLinearSolver", s, r, lib), ms)
        line("residuals (ms)", lambda s, r: get(runs, "Residuals", s, r), ms)
        line("Jacobian (ms)", lambda s, r: get(runs, "Jacobian", s, r), ms)
        w("")

    ladders = {"two-timescale x/4x": [m for m in meshes(runs) if m[1] == 4 and m[0] >= 12],
               "standard": [m for m in meshes(runs) if m[1] == 1]}
    w("### Growth along the ladders: exponent b of y ~ (fine segments)^b\n")
    w("| ladder | meshes | Jacobian nnz | L nnz (SuiteSparse) | factor flops (SuiteSparse) "
      "| Jacobian time | factor time SuiteSparse / Eigen / CXSparse "
      "| Ceres linear solver SuiteSparse / Eigen / CXSparse |")
    w("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for label, ms_ in ladders.items():
        ms_ = sorted(ms_, key=lambda m: m[0] * m[1])
        if len(ms_) < 2:
            continue
        fine = [s * r for s, r in ms_]

        def b(f):
            ys = [f(s, r) for s, r in ms_]
            return "-" if any(y is None for y in ys) else f"{fit_exponent(fine, ys):.2f}"

        w(f"| {label} | {', '.join(str(x) for x in fine)} fine "
          f"| {b(lambda s, r: get(runs, 'Jacobian', s, r, None, 'jac_nnz'))} "
          f"| {b(lambda s, r: get(runs, 'FactorSuiteSparse', s, r, 0, 'L_nnz'))} "
          f"| {b(lambda s, r: get(runs, 'FactorSuiteSparse', s, r, 0, 'flops'))} "
          f"| {b(lambda s, r: get(runs, 'Jacobian', s, r))} "
          f"| {' / '.join(b(lambda s, r, k=k: get(runs, 'Factor' + k, s, r, 0)) for k, _ in BACKENDS)} "
          f"| {' / '.join(b(lambda s, r, l=l: get(runs, 'CeresLinearSolver', s, r, l)) for l in (0, 2, 1))} |")
    print("\n".join(out))


if __name__ == "__main__":
    sys.exit(main())
