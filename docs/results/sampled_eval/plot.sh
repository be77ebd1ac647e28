#!/usr/bin/env bash
# Draws docs/figures/long_argmax_vs_sampled.png from the evaluations in this folder (gnuplot):
# per long task, the 1-demo SFT policy and the policy after oracle-reward TTT (seed 0), each
# evaluated argmax and sampled at temperature 1.0 (what TTT trains on), 50 init states per task.
set -eu
cd "$(dirname "$0")"
dat=$(mktemp); trap 'rm -f "$dat"' EXIT
python3 - "$dat" <<'PY'
import json, sys
cols = ['long_sft_1of10_argmax.json', 'long_sft_1of10_t1.0.json', 'long_oracle_s0_ttt_argmax.json', 'long_oracle_s0_ttt_t1.0.json']
tasks = [json.load(open(c))['tasks'] for c in cols]
with open(sys.argv[1], 'w') as out:
    for i in range(len(tasks[0])):
        out.write('%d %s\n' % (i, ' '.join('%.1f' % (100 * t[i]['success_rate']) for t in tasks)))
PY
gnuplot <<GP
set terminal pngcairo size 900,420 font "sans,10"
set output "../../figures/long_argmax_vs_sampled.png"
set title "long, 1 demo per task: argmax against sampled (T = 1.0) success, before and after oracle-reward TTT (seed 0)"
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.85 border -1
set boxwidth 0.9
set yrange [0:100]
set ylabel "success (%)"
set xlabel "task"
set key top left
plot "$dat" using 2:xtic(1) title "SFT argmax", "" using 3 title "SFT sampled", "" using 4 title "after TTT argmax", "" using 5 title "after TTT sampled"
GP
echo "wrote docs/figures/long_argmax_vs_sampled.png"
