#!/usr/bin/env python3
"""Prints the README's table of temporal ensembling from summary.json (success %, and per
task where asked): one row per policy, one column per evaluation mode."""
import json
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
rows = json.load(open(os.path.join(here, "summary.json")))
policies = [("spatial1", "spatial, 1 demo"), ("object1", "object, 1 demo"), ("goal1", "goal, 1 demo"),
            ("long1", "long, 1 demo"), ("spatial50", "spatial, 50 demos"), ("object50", "object, 50 demos"),
            ("goal50", "goal, 50 demos"), ("long50", "long, 50 demos"), ("long50s1", "long, 50 demos, SFT seed 1")]
modes = [("", "plain chunks"), ("_e1_d0", "D = 0"), ("_e1_d05", "D = 0.5"), ("_e1_d1", "D = 1"), ("_e1_d2", "D = 2")]


def cell(key):
    r = rows.get(key)
    return "-" if r is None else "%.1f" % (100 * r["success_rate"])


print("| SFT policy | " + " | ".join(m for _, m in modes) + " |")
print("|---" * (len(modes) + 1) + "|")
for key, label in policies:
    base = rows.get(key)
    cells = []
    for suffix, _ in modes:
        c = cell(key + suffix)
        if suffix and base and key + suffix in rows:
            c += " (%+.1f)" % (100 * (rows[key + suffix]["success_rate"] - base["success_rate"]))
        cells.append(c)
    print("| %s | %s |" % (label, " | ".join(cells)))
print()
print("| after TTT (1 demo: spatial and goal reward_peak, object epochs 2, long interval; long 50 demos) | seed 0 | seed 1 | seed 2 | mean |")
print("|---|---|---|---|---|")
for key, suffix, label in [("spatialttt", "_e1_d05", "spatial"), ("objttt", "_e1_d0", "object"), ("goalttt", "_e1_d0", "goal"),
                            ("long1ttt", "_e1_d05", "long, 1 demo"), ("longttt", "_e1_d1", "long, 50 demos")]:
    for s, name in [("", "plain chunks"), (suffix, "D = " + {"_e1_d0": "0", "_e1_d05": "0.5", "_e1_d1": "1"}[suffix])]:
        vals = [rows.get("%s%d%s" % (key, i, s), {}).get("success_rate") for i in range(3)]
        shown = ["-" if v is None else "%.1f" % (100 * v) for v in vals]
        mean = "-" if None in vals else "%.1f" % (100 * sum(vals) / 3)
        print("| %s, %s | %s | %s |" % (label, name, " | ".join(shown), mean))
if "-v" in sys.argv:
    for k in sorted(rows):
        print(k, " ".join("%3.0f" % (100 * t) for t in rows[k]["tasks"]))
