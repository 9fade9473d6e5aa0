#!/usr/bin/python3
"""Independent check of a Matrix Market file written by `ttc size --mtx`: SciPy reads it,
and its shape and nonzero count must match what `ttc size --json` reported."""
import json
import sys

import scipy.io

mtx_path, size_json_path = sys.argv[1], sys.argv[2]
with open(size_json_path) as f:
    size = json.load(f)
m = scipy.io.mmread(mtx_path).tocsr()
expected_nnz = size["ceres"]["jacobian_structural_nonzeros"]
expected_cols = size["ceres"]["free_parameters"]
expected_rows = size["ceres"]["residuals"]
ok = m.shape == (expected_rows, expected_cols) and m.nnz == expected_nnz
# Labels: one per row and per column.
rows = cols = 0
with open(mtx_path + ".labels.csv") as f:
    next(f)
    for line in f:
        axis = line.split(",", 1)[0]
        rows += axis == "row"
        cols += axis == "column"
ok = ok and rows == m.shape[0] and cols == m.shape[1]
print(f"scipy read {m.shape[0]} x {m.shape[1]}, nnz {m.nnz}; size reported "
      f"{expected_rows} x {expected_cols}, nnz {expected_nnz}; labels {rows} rows, {cols} columns")
sys.exit(0 if ok else 1)
