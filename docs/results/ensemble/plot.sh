#!/bin/bash
# Draws docs/figures/temporal_ensembling.png from summary.json (gnuplot): success per policy,
# the plain chunks against temporal ensembling at four decays.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
dat=$(mktemp); trap 'rm -f "$dat"' EXIT
python3 - "$here/summary.json" > "$dat" <<'PY'
import json, sys
rows = json.load(open(sys.argv[1]))
policies = [("spatial1", "spatial 1 demo"), ("object1", "object 1 demo"), ("goal1", "goal 1 demo"),
            ("long1", "long 1 demo"), ("spatial50", "spatial 50"), ("object50", "object 50"), ("goal50", "goal 50"),
            ("long50", "long 50"), ("long50s1", "long 50, SFT seed 1")]
for key, label in policies:
    cells = [rows.get(key + suffix, {}).get("success_rate") for suffix in ("", "_e1_d0", "_e1_d05", "_e1_d1", "_e1_d2")]
    print('"%s" %s' % (label, " ".join("NaN" if c is None else "%.1f" % (100 * c) for c in cells)))
PY
gnuplot <<GP
set terminal pngcairo size 1200,480 font "sans,10"
set output "$root/docs/figures/temporal_ensembling.png"
set title "evolve eval: plain 8-step chunks against temporal ensembling (--execute 1 --ensemble D), 50 init states per task"
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.85 border -1
set ylabel "success (%)"
set yrange [0:100]
set key below horizontal
set grid ytics
set xtics noenhanced
set xtics rotate by -20
plot "$dat" using 2:xtic(1) title "plain chunks", '' using 3 title "D = 0 (mean)", '' using 4 title "D = 0.5", \
     '' using 5 title "D = 1", '' using 6 title "D = 2"
GP
echo "wrote $root/docs/figures/temporal_ensembling.png"
