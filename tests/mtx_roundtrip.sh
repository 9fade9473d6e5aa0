#!/usr/bin/env bash
# `ttc size --mtx` files read back by SciPy (an independent reader) for several schemes.
set -euo pipefail
ttc=$1
out=$2/mtx_roundtrip
mkdir -p "$out"
for scheme in "--scheme standard --segments 48" "--scheme two-timescale --segments 12 --ratio 4" \
              "--scheme two-timescale --segments 10 --ratio 3"; do
  name=$(echo "$scheme" | tr -c 'a-z0-9' '_')
  "$ttc" size $scheme --json --mtx "$out/$name.mtx" > "$out/$name.json"
  /usr/bin/python3 "$(dirname "$0")/read_mtx.py" "$out/$name.mtx" "$out/$name.json"
done
