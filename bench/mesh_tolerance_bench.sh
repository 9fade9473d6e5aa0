#!/usr/bin/env bash
# The accuracy issue's convergence table (docs/mesh-refinement.md): the HL-20 refined to
# each local-error tolerance on both schemes (the standard scheme refines its single
# grid), beside the paper's fixed 12/48 mesh. One solve per row, run one after another
# so that rows do not compete for the cores; each row's wall time is the solve's own.
#
#   bench/mesh_tolerance_bench.sh [--ttc BUILD/ttc] [--tolerances "1e-3 1e-4"]
#       [--schemes "two-timescale standard"] [--start "6 4"] [--time-limit S] [--out DIR]
#       [--chain] [--extra "ARGS"]
#
# --chain: continuation in the tolerance. Each row after a scheme's first starts from the
# previous row's solution (`--warm-start`, its refined mesh) instead of the start mesh,
# so a tight tolerance does not repeat the passes of the looser one.
# --extra: more `ttc solve` arguments for every refined row (e.g. "--smooth-steps 0").
#
# Prints a Markdown table: scheme, tolerance, segments per group, V(tf), largest local
# error, converged, feasible, `ttc verify` exit code, iterations, wall time.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
ttc="$here/build/ttc"
tolerances="1e-3 1e-4 1e-5 1e-6"
schemes="two-timescale standard"
start="6 4"
time_limit=""
out=""
chain=0
extra=""
while [ $# -gt 0 ]; do
  case "$1" in
    --ttc) ttc="$2"; shift 2 ;;
    --tolerances) tolerances="$2"; shift 2 ;;
    --schemes) schemes="$2"; shift 2 ;;
    --start) start="$2"; shift 2 ;;
    --time-limit) time_limit="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --chain) chain=1; shift ;;
    --extra) extra="$2"; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
[ -x "$ttc" ] || { echo "no ttc binary at $ttc (build first, or --ttc)" >&2; exit 2; }
[ -n "$out" ] || out="$(mktemp -d)"
mkdir -p "$out"
read -r segments ratio <<<"$start"
problem="$here/problems/hl20/hl20.json"

row() {  # row NAME SCHEME TOLERANCE ARGS...: one solve, one table row
  local name="$1" scheme="$2" tolerance="$3"; shift 3
  local dir="$out/$name" limit=()
  [ -n "$time_limit" ] && limit=(--time-limit "$time_limit")
  local solve_rc=0 verify_rc=0
  "$ttc" solve "$problem" --scheme "$scheme" "$@" "${limit[@]}" --quiet --out "$dir" \
    >"$out/$name.log" 2>&1 || solve_rc=$?
  if [ -f "$dir/solution.json" ]; then
    "$ttc" verify "$dir/solution.json" >"$out/$name.verify" 2>&1 || verify_rc=$?
  else
    verify_rc=-
  fi
  python3 - "$dir/solution.json" "$scheme" "$tolerance" "$solve_rc" "$verify_rc" <<'PY'
import json, sys
path, scheme, tolerance, solve_rc, verify_rc = sys.argv[1:]
try:
    d = json.load(open(path))
except OSError:
    print(f"| {scheme} | {tolerance} | - | - | - | - | - | - | - | - | solve exit {solve_rc}, no file |")
    sys.exit(0)
segments = "/".join(str(g["segments"]) for g in d["scheme"]["groups"])
mesh = d.get("mesh", {})
local = mesh.get("max_local_error")
if local is None and "accuracy" in d:
    local = d["accuracy"].get("max_scaled")
status = d["status"]
print(f"| {scheme} | {tolerance} | {segments} | {d['objective']['value']:.4f} | "
      f"{'-' if local is None else format(local, '.3g')} | "
      f"{mesh.get('converged', '-')} | {status['feasible']} | {verify_rc} | "
      f"{status['solver_iterations']} | {status['wall_time_s']:.1f} | solve exit {solve_rc} |")
PY
}

echo "ttc: $ttc ($(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo '?')), $(date -u +%F\ %T) UTC, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "| scheme | tolerance | segments | V(tf) m/s | largest local error | mesh converged | feasible | verify exit | iterations | wall s | |"
echo "| --- | --- | --- | ---: | ---: | --- | --- | --- | ---: | ---: | --- |"
row fixed-12-48 two-timescale "fixed" --segments 12 --ratio 4 --fixed-mesh
read -r -a extra_args <<<"$extra"
for scheme in $schemes; do
  previous=""
  for tol in $tolerances; do
    if [ "$chain" = 1 ] && [ -n "$previous" ] && [ -f "$out/$previous/solution.json" ]; then
      mesh_args=(--warm-start "$out/$previous/solution.json")
    elif [ "$scheme" = standard ]; then
      mesh_args=(--segments "$((segments * ratio))")
    else
      mesh_args=(--segments "$segments" --ratio "$ratio")
    fi
    row "$scheme-$tol" "$scheme" "$tol" "${mesh_args[@]}" --mesh-tolerance "$tol" \
      "${extra_args[@]}"
    previous="$scheme-$tol"
  done
done
echo "solutions and logs: $out"
