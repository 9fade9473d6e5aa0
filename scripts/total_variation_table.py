#!/usr/bin/env python3
"""The chatter of solutions side by side (issue 14 item 3): total variation of the body
rates over their nodes and of every control over its points, from `ttc verify FILE
--json` reports.

  scripts/total_variation_table.py LABEL=verify.json [LABEL=verify.json ...]

Prints a Markdown table: one row per quantity (wx, wy, wz in rad/s, controls in rad),
one column per report, and the local error and segments of each for context.
"""
import json
import sys

BODY_RATES = ["wx", "wy", "wz"]


def main(argv):
    if len(argv) < 2 or any("=" not in a for a in argv[1:]):
        sys.exit(__doc__)
    columns = []
    for arg in argv[1:]:
        label, path = arg.split("=", 1)
        with open(path) as f:
            report = json.load(f)
        columns.append((label, report))
    names = []
    for _, report in columns:
        for v in report["total_variation"]:
            if (v["name"] in BODY_RATES or v["group"] == "controls") and v["name"] not in names:
                names.append(v["name"])
    print("| quantity | " + " | ".join(label for label, _ in columns) + " |")
    print("| --- |" + " ---: |" * len(columns))
    for name in names:
        cells = []
        for _, report in columns:
            value = next((v["total_variation"] for v in report["total_variation"]
                          if v["name"] == name), None)
            cells.append("-" if value is None else f"{value:.4g}")
        print(f"| TV({name}) | " + " | ".join(cells) + " |")
    cells = []
    for _, report in columns:
        local = report.get("local_error", {})
        cells.append(f"{local.get('max_scaled', float('nan')):.2g}")
    print("| largest local error | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv)
