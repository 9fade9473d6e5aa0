#!/usr/bin/env python3
"""How much arithmetic Ceres' J^T J costs for a transcription's Jacobian pattern, and how
much any other layout of its residual blocks could save (docs/sparsity.md, "What a
layout of the blocks could save in J^T J").

  ttc size --segments 12 --ratio 4 --mtx J.mtx
  bench/jtj_arithmetic.py J.mtx

Reads the structural pattern `ttc size --mtx` writes and its `.labels.csv` (rows named
`kind/group/index:quantity`, columns `state[parameter block]`). Ceres' SPARSE_NORMAL_CHOLESKY
forms J^T J from the block-sparse Jacobian: for every residual block, the products of
its dense cells, rows x c_i x c_j multiply-adds for each pair i <= j of its parameter
blocks, explicit zeros included. Three counts of the upper triangle:

- blocks as they are: each residual block's rows times the pairs of every parameter block
  that any of its rows touches (what Ceres does);
- rows grouped: each residual block split into groups of rows that touch the same
  parameter blocks (the best a split of the residual blocks could do);
- element by element: each row's own nonzeros (a floor no block layout reaches).

A count, not a timing: Ceres' kernels and CHOLMOD's factorization decide the time.
"""
import argparse
import collections
import re


def read_labels(path):
    rows, cols = {}, {}
    with open(path) as f:
        next(f)  # axis,index,label
        for line in f:
            axis, index, label = line.rstrip('\n').split(',', 2)
            (rows if axis == 'row' else cols)[int(index)] = label
    return rows, cols


def read_pattern(path):
    """Column indices of each row's structural nonzeros (1-based, as in the file)."""
    row_columns = collections.defaultdict(set)
    with open(path) as f:
        for line in f:
            if not line.startswith('%'):
                break  # the size line
        for line in f:
            i, j, _ = line.split()
            row_columns[int(i)].add(int(j))
    return row_columns


def parameter_block(column_label):
    match = re.search(r'\[(.*)\]', column_label)
    return match.group(1) if match else column_label


def residual_kind(row_label):
    block = row_label.split(':')[0]
    parts = block.split('/')
    return '/'.join(parts[:2]) if parts[0] in ('defect', 'bound') else parts[0]


def pairs(width):
    return width * (width + 1) / 2


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('mtx', help='Matrix Market pattern from `ttc size --mtx`')
    args = parser.parse_args()
    rows, cols = read_labels(args.mtx + '.labels.csv')
    row_columns = read_pattern(args.mtx)
    block_size = collections.Counter(parameter_block(label) for label in cols.values())

    rows_of_block = collections.defaultdict(list)
    for row, label in rows.items():
        rows_of_block[label.split(':')[0]].append(row)

    counts = collections.defaultdict(lambda: [0.0, 0.0, 0.0])  # kind -> three counts
    for block, block_rows in rows_of_block.items():
        kind = residual_kind(rows[block_rows[0]])
        touched = collections.Counter()
        for row in block_rows:
            touched[frozenset(parameter_block(cols[c]) for c in row_columns[row])] += 1
        union = frozenset().union(*touched)
        width = sum(block_size[p] for p in union)
        counts[kind][0] += len(block_rows) * pairs(width)
        for group, n in touched.items():
            counts[kind][1] += n * pairs(sum(block_size[p] for p in group))
        counts[kind][2] += sum(pairs(len(row_columns[row])) for row in block_rows)

    total = [sum(c[k] for c in counts.values()) for k in range(3)]
    print(f'{len(rows)} rows, {len(cols)} columns, '
          f'{sum(len(c) for c in row_columns.values())} structural nonzeros')
    print('| residual blocks | as they are (M) | rows grouped (M) | element by element (M) |')
    print('| --- | ---: | ---: | ---: |')
    for kind in sorted(counts, key=lambda k: -counts[k][0]):
        c = counts[kind]
        print(f'| {kind} | {c[0] / 1e6:.2f} | {c[1] / 1e6:.2f} | {c[2] / 1e6:.2f} |')
    print(f'| all | {total[0] / 1e6:.2f} | {total[1] / 1e6:.2f} ({total[1] / total[0]:.2f}x) '
          f'| {total[2] / 1e6:.2f} ({total[2] / total[0]:.2f}x) |')


if __name__ == '__main__':
    main()
