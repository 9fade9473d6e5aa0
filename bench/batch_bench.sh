#!/usr/bin/env bash
# Throughput of `ttc batch` (issue 17, item 8), run by hand, not by ctest:
#   bench/batch_bench.sh [TTC] [SEGMENTS] [RATIO] [COUNT]
# (defaults build/ttc, 6, 4, 20). Derives a scenario file from
# problems/hl20/dispersed.json in a temporary folder (the same nominal scenario and
# draws, COUNT scenarios in all, the mesh SEGMENTS/SEGMENTS*RATIO, --fixed-mesh) and
# runs it, one run after the other:
#   cold --jobs 1, cold --jobs 2, --jobs 2 --warm-start, and
#   --backend slurm --array-concurrency 2 when `sinfo` shows an idle node
#   (scripts/slurm-local.sh start, as root; stop it afterwards).
# Prints a markdown table: wall time, scenarios per minute, ok count, iterations and
# the sum of the solve times; then how far the warm-started V(tf) is from the cold one
# and whether the cold runs agree bit for bit. The batch folders are kept under
# $BENCH_DIR (default a fresh mktemp folder) for `ttc plot` or a closer look.
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
ttc=$(realpath "${1:-$here/build/ttc}")
segments=${2:-6}
ratio=${3:-4}
count=${4:-20}
dir=${BENCH_DIR:-$(mktemp -d /tmp/ttc-batch-bench.XXXXXX)}
mkdir -p "$dir"

python3 - "$here/problems/hl20/dispersed.json" "$dir/scenarios.json" "$segments" \
  "$ratio" "$count" <<'EOF'
import json, os, sys
source, target, segments, ratio, count = sys.argv[1:6]
s = json.load(open(source))
s["base"] = os.path.join(os.path.dirname(os.path.abspath(source)), s["base"])
s["solve_options"] = ["--segments", segments, "--ratio", ratio, "--fixed-mesh"]
drawn = int(count) - len(s.get("scenarios", []))
if drawn < 1:
    sys.exit("COUNT must exceed the listed scenarios")
s["dispersions"]["count"] = drawn
json.dump(s, open(target, "w"), indent=2)
EOF

summary() {  # summary NAME WALL_SECONDS FOLDER
  python3 - "$@" <<'EOF'
import json, sys
name, wall, folder = sys.argv[1], float(sys.argv[2]), sys.argv[3]
rows = json.load(open(folder + "/index.json"))["rows"]
ok = sum(r["status"] == "ok" and r["feasible"] for r in rows)
warm = sum(r["warm_started_from"] != "" for r in rows)
print("| %s | %.0f s | %.1f | %d/%d | %d | %d | %.0f s |" % (
    name, wall, 60.0 * len(rows) / wall, ok, len(rows), warm,
    sum(r["iterations"] for r in rows), sum(r["wall_time_s"] for r in rows)))
EOF
}

run() {  # run NAME FOLDER ARGS...
  local name=$1 folder=$2
  shift 2
  rm -rf "$folder"
  local start end
  start=$(date +%s.%N)
  nice "$ttc" batch "$dir/scenarios.json" --out "$folder" "$@" > "$folder.log" 2>&1 ||
    { echo "$name: ttc batch failed, see $folder.log" >&2; return 1; }
  end=$(date +%s.%N)
  summary "$name" "$(echo "$end - $start" | bc)" "$folder" >> "$dir/table.md"
}

echo "ttc batch bench: $count scenarios, $segments/$((segments * ratio)) fixed mesh," \
  "$(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%FT%TZ)"
echo "folder: $dir"
{
  echo "| run | wall | scenarios/min | ok and feasible | warm-started | solver iterations (sum) | sum of solve times |"
  echo "|---|---|---|---|---|---|---|"
} > "$dir/table.md"
run "--jobs 1" "$dir/jobs1" --jobs 1
run "--jobs 2" "$dir/jobs2" --jobs 2
run "--jobs 2 --warm-start" "$dir/warm" --jobs 2 --warm-start
if sinfo -h -o '%t' 2>/dev/null | grep -q idle; then
  run "--backend slurm --array-concurrency 2" "$dir/slurm" --backend slurm \
    --array-concurrency 2
else
  echo "| --backend slurm | not run: no idle Slurm node (scripts/slurm-local.sh start) |" \
    >> "$dir/table.md"
fi
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
cat "$dir/table.md"

# Warm against cold, scenario by scenario; and the cold runs against each other.
python3 - "$dir" <<'EOF'
import json, os, statistics, sys
d = sys.argv[1]
def rows(name):
    path = os.path.join(d, name, "index.json")
    if not os.path.exists(path):
        return None
    return {r["id"]: r for r in json.load(open(path))["rows"]}
cold, warm = rows("jobs1"), rows("warm")
both = [i for i in cold if cold[i]["v_tf"] is not None and warm[i]["v_tf"] is not None]
dv = [warm[i]["v_tf"] - cold[i]["v_tf"] for i in both]
print("warm - cold V(tf) over %d scenarios: min %+.4f, max %+.4f, median |dV| %.4f m/s"
      % (len(dv), min(dv), max(dv), statistics.median(abs(x) for x in dv)))
print("iterations: cold %d, warm %d" % (sum(cold[i]["iterations"] for i in cold),
                                        sum(warm[i]["iterations"] for i in warm)))
for other in ("jobs2", "slurm"):
    o = rows(other)
    if o is None:
        continue
    same = sum(o[i]["v_tf"] == cold[i]["v_tf"] and o[i]["status"] == cold[i]["status"]
               for i in cold)
    print("%s against --jobs 1: %d/%d scenarios with the same status and V(tf) bit for bit"
          % (other, same, len(cold)))
failed = [i for i in cold if cold[i]["status"] != "ok" or not cold[i]["feasible"]]
print("failed (cold --jobs 1): " + (", ".join(failed) if failed else "none"))
EOF
