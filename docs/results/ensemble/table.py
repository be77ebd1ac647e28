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
block1 = [("spatial50b1", "spatial, 50 demos, block 1"), ("object50b1", "object, 50 demos, block 1"),
          ("goal50b1", "goal, 50 demos, block 1"), ("long50b1", "long, 50 demos, block 1")]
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
# The decay chosen on the validation states: the mode with the highest validation rate (a tie
# goes to the cheaper mode: plain chunks, then the smaller decay), then its rate on the
# evaluation states, which played no part in the choice.
val_modes = [("", "plain"), ("_e1_d0", "D 0"), ("_e1_d05", "D 0.5"), ("_e1_d1", "D 1")]


def choice_table(header, keys, field, rate_format, bold):
    """One row per policy of `keys` with every validation row: the validation rates in field
    `field`, the mode with the highest (a tie to the cheaper), and the evaluation states under
    it against plain chunks."""
    out = []
    for key, label in keys:
        val = [rows.get("val_" + key + m) for m, _ in val_modes]
        if None in val:
            continue
        rates = [v[field] for v in val]
        best = max(range(len(val_modes)), key=lambda i: (rates[i], -i))
        suffix, name = val_modes[best]
        test, plain = rows.get(key + suffix), rows.get(key)
        t = "-" if test is None else (bold % (100 * test["success_rate"]))
        p = "-" if plain is None else "%.1f" % (100 * plain["success_rate"])
        d = "-" if test is None or plain is None else "%+.1f" % (100 * (test["success_rate"] - plain["success_rate"]))
        out.append("| %s | %s | %s | %s | %s | %s |" % (label, " / ".join(rate_format % (100 * v) for v in rates), name, t, p, d))
    if out:
        print()
        print(header)
        print("|---|---|---|---|---|---|")
        print("\n".join(out))


choice_table("| SFT policy | validation states: plain / D 0 / D 0.5 / D 1 | chosen | evaluation states, chosen | plain | difference |",
             policies, "success_rate", "%.1f", "%.1f")
# One mode for every SFT policy (evolve eval --ensemble auto): the one with the highest mean
# validation rate over the policies measured, then the evaluation states under it.
complete = [key for key, _ in policies if all(("val_" + key + m) in rows for m, _ in val_modes)]
if complete:
    means = [sum(rows["val_" + k + m]["success_rate"] for k in complete) / len(complete) for m, _ in val_modes]
    best = max(range(len(val_modes)), key=lambda i: (means[i], -i))
    print()
    print("mean over %d policies on the validation states: %s; chosen for every SFT policy: %s" % (
        len(complete), ", ".join("%s %.1f" % (n, 100 * v) for (_, n), v in zip(val_modes, means)), val_modes[best][1]))
    test = [rows.get(k + val_modes[best][0]) for k in complete]
    plain = [rows.get(k) for k in complete]
    if None not in test and None not in plain:
        print("on the evaluation states: %.1f under it against %.1f plain (mean over the same policies)" % (
            100 * sum(t["success_rate"] for t in test) / len(test), 100 * sum(p["success_rate"] for p in plain) / len(plain)))
# evolve sft's own choice (--execution-trials 10, the default): the first 10 validation
# states of each task, the mode with the highest rate, a tie to the cheaper; then the
# evaluation states under it: what `evolve sft` and `evolve eval` with no flags give.
choice_table("| SFT policy | validation, 10 states per task: whole chunks / D 0 / D 0.5 / D 1 | evolve sft chooses | evaluation states, "
             "defaults | whole chunks | difference |", policies + block1, "success_first10", "%.0f", "**%.1f**")
if "-v" in sys.argv:
    for k in sorted(rows):
        print(k, " ".join("%3.0f" % (100 * t) for t in rows[k]["tasks"]))
