#!/usr/bin/env bash
# The fixed-mesh HL-20 solve against the same solve built from the issues' baseline commit
# (issue 16 item 5): alternated runs in one period, best of N each, and the ratio.
#
#   bench/baseline_bench.sh [--ttc build/ttc] [--base-ttc PATH] [--runs 3]
#                           [--segments 12] [--ratio 4] [--out DIR]
#
# The baseline binary is built from BASE_COMMIT (default 5768cf2) in a worktree under
# DIR unless --base-ttc names one. Each binary reads the problem file of its own commit
# (today's file has keys the baseline's strict reader rejects); the two files describe
# the same problem. Today's binary solves with --fixed-mesh (the baseline has no mesh
# refinement: it always solves the given mesh). Wall and CPU (user + sys) seconds are
# the `time` of the whole `ttc solve` process; V(tf), iterations and feasibility come
# from each solution file.
set -euo pipefail
cd "$(dirname "$0")/.."

ttc=build/ttc
base_ttc=""
runs=3
segments=12
ratio=4
out=""
base_commit="${BASE_COMMIT:-5768cf2}"
while [ $# -gt 0 ]; do
  case "$1" in
    --ttc) ttc="$2"; shift 2 ;;
    --base-ttc) base_ttc="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    --segments) segments="$2"; shift 2 ;;
    --ratio) ratio="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    *) echo "baseline_bench.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
out="${out:-$(mktemp -d /tmp/baseline_bench.XXXXXX)}"
mkdir -p "$out"
ttc="$(realpath "$ttc")"
[ -x "$ttc" ] || { echo "baseline_bench.sh: no ttc binary at $ttc" >&2; exit 2; }

if [ -z "$base_ttc" ]; then
  tree="$out/base-src"
  if [ ! -x "$tree/build/ttc" ]; then
    echo "building $base_commit in $tree (once)" >&2
    rm -rf "$tree"
    git worktree add --detach "$tree" "$base_commit" >/dev/null
    cmake -S "$tree" -B "$tree/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build "$tree/build" -j2 --target ttc >/dev/null
  fi
  base_ttc="$tree/build/ttc"
fi
base_ttc="$(realpath "$base_ttc")"
git show "$base_commit:problems/hl20/hl20.json" >"$out/hl20_base.json"
cp problems/hl20/hl20.json "$out/hl20_new.json"

# run LABEL BINARY PROBLEM EXTRA...: one solve; appends "label wall cpu" to times.txt.
run() {
  local label="$1" binary="$2" problem="$3"; shift 3
  local dir="$out/$label-$i"
  rm -rf "$dir"
  local start end
  start=$(date +%s.%N)
  # CPU time of the child from bash's `times` would include earlier children; use
  # /proc-free GNU time if present, else bash's TIMEFORMAT.
  local cpu
  cpu=$( { TIMEFORMAT='%U %S'; time "$binary" solve "$problem" --segments "$segments" \
             --ratio "$ratio" --out "$dir" --quiet "$@" >/dev/null 2>"$dir.stderr" || true; } 2>&1 )
  end=$(date +%s.%N)
  echo "$label $(echo "$end - $start" | bc) $(echo "$cpu" | awk '{print $1 + $2}') $dir" \
    >>"$out/times.txt"
}

: >"$out/times.txt"
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
for i in $(seq 1 "$runs"); do
  run base "$base_ttc" "$out/hl20_base.json"
  run new "$ttc" "$out/hl20_new.json" --fixed-mesh
done
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)" >&2

python3 - "$out/times.txt" "$segments" "$ratio" "$base_commit" <<'EOF'
import json, sys
rows = {}
for line in open(sys.argv[1]):
    label, wall, cpu, d = line.split()
    s = json.load(open(d + "/solution.json"))
    rows.setdefault(label, []).append(dict(
        wall=float(wall), cpu=float(cpu), v=s["objective"]["value"],
        it=s["status"]["solver_iterations"], feasible=s["status"]["feasible"],
        converged=s["status"]["converged"]))
print(f"fixed {sys.argv[2]}/{int(sys.argv[2]) * int(sys.argv[3])} solve, "
      f"{len(rows['new'])} alternated runs each")
print("| build | run | wall s | CPU s | iterations | V(tf) m/s | feasible | converged |")
print("|---|---|---:|---:|---:|---:|---|---|")
for label, name in (("base", sys.argv[4]), ("new", "this tree")):
    for k, r in enumerate(rows[label]):
        print(f"| {name} | {k + 1} | {r['wall']:.1f} | {r['cpu']:.1f} | {r['it']} | "
              f"{r['v']:.4f} | {r['feasible']} | {r['converged']} |")
best = {l: (min(r["wall"] for r in rs), min(r["cpu"] for r in rs)) for l, rs in rows.items()}
print(f"\nbest wall: {sys.argv[4]} {best['base'][0]:.1f} s, this tree {best['new'][0]:.1f} s, "
      f"ratio {best['new'][0] / best['base'][0]:.3f}")
print(f"best CPU:  {sys.argv[4]} {best['base'][1]:.1f} s, this tree {best['new'][1]:.1f} s, "
      f"ratio {best['new'][1] / best['base'][1]:.3f}")
EOF
