#!/usr/bin/env bash
# evolve experiment end to end on a tiny experiment (two cells of one TTT iteration that
# share their demonstrations, policy and critic): bad input exits 2 and overwrites nothing;
# a run killed with SIGKILL in the middle of its second cell goes on where it stopped when
# started again, without running the finished cell again; the report is complete and the
# same when made twice.
#   experiment_test.sh EVOLVE_BINARY
set -u
evolve="$1"
tmp=$(mktemp -d); trap 'pkill -KILL -f "$tmp" 2>/dev/null; rm -rf "$tmp"' EXIT
export LCM_DEFAULT_URL="udpm://239.255.76.95:$((17000 + $$ % 500))?ttl=0&recv_buf_size=8388608"
pass=0; fail=0
ok() { pass=$((pass+1)); echo "ok   $1"; }
bad() { fail=$((fail+1)); echo "FAIL $1"; }
expect_exit() {  # expect_exit NAME CODE PATTERN CMD...
  local name="$1" code="$2" pattern="$3"; shift 3
  "$@" >"$tmp/out" 2>"$tmp/err"; local rc=$?
  [ "$rc" -eq "$code" ] && grep -q -- "$pattern" "$tmp/err" && ok "$name" || { bad "$name (exit $rc)"; cat "$tmp/err"; }
}
cat > "$tmp/tiny.json" <<'JSON'
{"name": "tiny", "title": "two cells of one iteration", "record_per_task": 2, "sft_steps": 30, "critic_steps": 20,
 "critic_failures_per_task": 1, "trials": 1, "actors": 1, "critics": 1,
 "ttt": {"iterations": 1, "tasks": [0], "group": 2, "max_horizon": 48},
 "paper": {"SFT + TTT|object": "40.1 -> 70.0"},
 "cells": [{"suite": "object", "demos_per_task": 1}], "seeds": "0,1"}
JSON
res="$tmp/res"
"$evolve" experiment --help | grep -q "experiment run NAME" && ok "experiment --help" || bad "experiment --help"
expect_exit "unknown experiment" 2 "unknown experiment 'nosuch'; accepted: sft50, oneshot" "$evolve" experiment run nosuch --out "$res"
expect_exit "bad seed list" 2 "seed list 'a,b' does not parse" "$evolve" experiment run sft50 --seeds a,b --out "$res"
expect_exit "bad spec key" 2 "'iters': unknown key" sh -c "echo '{\"name\":\"x\",\"iters\":3}' > $tmp/bad.json && $evolve experiment run --spec $tmp/bad.json --out $res"

# Run; SIGKILL once the second cell's TTT run has started.
"$evolve" experiment run --spec "$tmp/tiny.json" --out "$res" > "$tmp/run1.log" 2>&1 &
pid=$!
second="$res/tiny/object_1demo_interval_s1"
# Readiness, not a fixed sleep: the second cell's run has a coordinator state to resume from.
for i in $(seq 1 600); do [ -f "$second/run/run.json" ] && [ -f "$second/run/coordinator_state.json" ] && break; sleep 0.2; done
kill -KILL $pid; wait $pid 2>/dev/null
[ -f "$res/tiny/object_1demo_interval_s0/result.json" ] && [ ! -f "$second/result.json" ] && ok "killed in the middle of the second cell" \
  || { bad "kill timing: first $(ls $res/tiny/object_1demo_interval_s0) second $(ls $second 2>&1)"; cat "$tmp/run1.log"; }
first_sum=$(md5sum < "$res/tiny/object_1demo_interval_s0/result.json")
# The stage's processes stop on their parent's death (PR_SET_PDEATHSIG): wait until none is left.
for i in $(seq 1 150); do pgrep -f -- "$second/run" > /dev/null || break; sleep 0.2; done
pgrep -f -- "$second/run" > /dev/null && bad "processes of the killed cell still running: $(pgrep -af -- "$second/run")"
"$evolve" experiment run --spec "$tmp/tiny.json" --out "$res" > "$tmp/run2.log" 2>&1 && ok "restart finishes" || { bad "restart"; cat "$tmp/run2.log"; }
grep -q "1 cell(s) run, 1 done before" "$tmp/run2.log" && ok "the finished cell is not run again" || { bad "rerun count"; cat "$tmp/run2.log"; }
[ "$(md5sum < "$res/tiny/object_1demo_interval_s0/result.json")" = "$first_sum" ] && ok "the first cell's result untouched" || bad "first result changed"
grep -q -- "--resume" "$second/result.json" && ok "the cut-off TTT run was resumed" || bad "no --resume in the second cell's commands"
python3 - "$res" <<'PY' && ok "results: both cells, the shared policy made once" || bad "results"
import json, sys, glob
res = sys.argv[1]
cells = [json.load(open(p)) for p in sorted(glob.glob(res + "/tiny/*/result.json"))]
assert [c["seed"] for c in cells] == [0, 1], cells
for c in cells:
    assert 0 <= c["sft_success"] <= 1 and 0 <= c["ttt_success"] <= 1 and len(c["tasks"]) == 10
    assert c["reward_by_iteration"] and c["cpu_s"] > 0
assert sum(1 for c in cells for cmd in c["commands"] if cmd.startswith("evolve sft")) == 1
PY
"$evolve" experiment list --spec "$tmp/tiny.json" --out "$res" | grep -c "^  done" | grep -q 2 && ok "list shows both done" || bad "list"
"$evolve" experiment report --spec "$tmp/tiny.json" --out "$res" --md "$tmp/docs/RESULTS.md" --figures "$tmp/docs/figures" > /dev/null 2>&1 && \
  cp "$tmp/docs/RESULTS.md" "$tmp/first.md" && \
  "$evolve" experiment report --spec "$tmp/tiny.json" --out "$res" --md "$tmp/docs/RESULTS.md" --figures "$tmp/docs/figures" > /dev/null 2> "$tmp/report.err" && \
  cmp -s "$tmp/first.md" "$tmp/docs/RESULTS.md" && grep -q "Cells done: 2 of 2" "$tmp/docs/RESULTS.md" && \
  grep -q "| SFT + TTT | object | .* (n = 2) | .* | 0: .*, 1: .* | 40.1 -> 70.0 |" "$tmp/docs/RESULTS.md" && \
  python3 -c "assert open('$tmp/docs/figures/results_tiny_reward.png','rb').read(8)==b'\x89PNG\r\n\x1a\n'" && \
  grep -q "^| tiny | - | [+-][0-9.]* ± [0-9.]* (n = 2) | - | - | [+-][0-9.]* (1 suite) | [+-][0-9.]* |$" "$tmp/docs/RESULTS.md" && \
  python3 -c "assert open('$tmp/docs/figures/results_glance.png','rb').read(8)==b'\x89PNG\r\n\x1a\n'" && \
  ok "report complete, the same twice, with its plots and the table at a glance" || { bad "report"; cat "$tmp/docs/RESULTS.md"; }
# A cell stopped (SIGTERM) in its TTT run and run again: its result names every attempt's
# commands, the stopped run's included, and counts its CPU; this attempt's alone apart.
sed 's/"name": "tiny"/"name": "stopped"/; s/"iterations": 1/"iterations": 2/; s/"seeds": "0,1"/"seeds": "0"/' "$tmp/tiny.json" > "$tmp/stopped.json"
stopped="$res/stopped/object_1demo_interval_s0"
"$evolve" experiment run --spec "$tmp/stopped.json" --out "$res" > "$tmp/stopped1.log" 2>&1 &
pid=$!
for i in $(seq 1 600); do [ -f "$stopped/run/coordinator_state.json" ] && break; sleep 0.2; done
kill -TERM $pid; wait $pid 2>/dev/null
"$evolve" experiment run --spec "$tmp/stopped.json" --out "$res" > "$tmp/stopped2.log" 2>&1 && python3 - "$stopped" <<'PY' && ok "a stopped and resumed cell lists both attempts' commands" || { bad "stopped cell's commands"; tail -5 "$tmp/stopped1.log" "$tmp/stopped2.log"; cat "$stopped/stages.jsonl"; }
import json, sys
cell = sys.argv[1]
stages = [json.loads(l) for l in open(cell + "/stages.jsonl")]
stopped = [s for s in stages if s["stage"] == "ttt" and s["exit"] == "stopped"]
assert len(stopped) == 1 and "--resume" not in stopped[0]["command"], stages
r = json.load(open(cell + "/result.json"))
ttt = [x for x in r["commands"] if x.startswith("evolve ttt")]
assert len(ttt) == 2 and "--resume" not in ttt[0] and "--resume" in ttt[1], r["commands"]
assert [x for x in r["commands_this_attempt"] if x.startswith("evolve ttt")] == [ttt[1]], r["commands_this_attempt"]
assert set(r["commands_this_attempt"]) <= set(r["commands"])
assert abs(r["cpu_s"] - sum(s["cpu_s"] for s in stages)) < 1e-6 and r["cpu_s"] > r["cpu_s_this_attempt"], r
PY
# The audit's mean reward of the oracle's successes and of its failures reaches each result; the
# report draws their gap where some iteration had both.
python3 - "$res" "$tmp" <<'PY' && ok "the audit's reward split in the results and, where defined, the gap plot" || bad "reward split"
import glob, json, os, sys
res, tmp = sys.argv[1:]
rows = [x for p in glob.glob(res + "/tiny/*/result.json") for x in json.load(open(p))["audit_by_iteration"]]
assert rows and all("reward_of_successes" in x and "reward_of_failures" in x for x in rows), rows
both = any(x["reward_of_successes"] is not None and x["reward_of_failures"] is not None for x in rows)
png = tmp + "/docs/figures/results_tiny_gap.png"
assert os.path.exists(png) == both, (both, rows)
assert ("results_tiny_gap.png" in open(tmp + "/docs/RESULTS.md").read()) == both
# Each task's trend, one per task the run trained, as the audit wrote it.
for p in glob.glob(res + "/tiny/*/result.json"):
    r = json.load(open(p))
    audit = json.load(open(os.path.join(os.path.dirname(p), "audit.json")))
    assert r["audit_task_trends"] == audit["task_trends"] and [t["task"] for t in r["audit_task_trends"]] == [0], r
    t = r["audit_task_trends"][0]
    assert t["first"] == t["last"] == [0, 0] and t["fooled"] is False and t["rollouts_first"] == t["rollouts_last"] > 0, t
# and the report's table of them: a row per seed, nothing fooled in one iteration
md = open(tmp + "/docs/RESULTS.md").read()
assert "| audit per task (sampled rollouts) |" in md, md
for seed in (0, 1):
    assert "| SFT + TTT (object), seed %d | 0-0 against 0-0 | 0 of 1 | 0 of 1 | none |" % seed in md, md
PY
# One iteration, two seeds: flat series (a share of 0 every iteration) drawn without a gnuplot warning.
[ ! -s "$tmp/report.err" ] && ok "report: nothing on stderr" || { bad "report wrote to stderr"; head -5 "$tmp/report.err"; }
# A critic ensemble of two members that also learned from the cell's SFT policy, scored
# offline (critic_eval) as TTT uses it: every member and the ensemble under the run's rule,
# with the policy's own failures (sampled at 0.5) in the set. Same scale as tiny: its demos and SFT are reused.
cat > "$tmp/ens.json" <<'JSON'
{"name": "ens", "record_per_task": 2, "sft_steps": 30, "critic_steps": 20, "critic_failures_per_task": 1, "trials": 1,
 "actors": 1, "critics": 1, "critic_members": 2, "critic_policy_rollouts": 1, "critic_failure_fraction": 0.5,
 "critic_policy_temperature": 0.5, "critic_eval": true, "ttt": {"iterations": 1, "tasks": [0], "group": 2, "max_horizon": 48, "critic_ensemble": "mean"},
 "cells": [{"suite": "object", "demos_per_task": 1}], "seeds": "0"}
JSON
"$evolve" experiment run --spec "$tmp/ens.json" --out "$res" > "$tmp/ens.log" 2>&1 && python3 - "$res" <<'PY' && ok "critic_eval of a two-critic ensemble that learned from the policy" || { bad "ensemble critic_eval"; cat "$tmp/ens.log"; }
import json, sys, glob
res = sys.argv[1]
c = json.load(open(res + "/ens/object_1demo_interval_s0/result.json"))
cmds = c["commands"]
assert not any(x.startswith("evolve sft") or x.startswith("evolve demos") for x in cmds), "the SFT policy is tiny's"
trains = [x for x in cmds if x.startswith("evolve critic-train")]
assert len(trains) == 2 and all("--policy " in x and "--failure-fraction 0.5" in x and "--policy-temperature 0.5" in x for x in trains), trains
ce = [x for x in cmds if x.startswith("evolve critic-eval")]
assert len(ce) == 1 and "_m1.ckpt" in ce[0] and "--ensemble mean" in ce[0] and "--policy " in ce[0], ce
assert c["critic_eval"]["scorer"].startswith("ensemble mean"), c["critic_eval"]
assert 0 <= c["critic_eval"]["f1"] <= 1
ev = glob.glob(res + "/shared/*/critic_object_2_pol1_object_1of2_T0.5_ff0.5_x2_mean_eval_object_1of2_on_object.json")
assert len(ev) == 1, glob.glob(res + "/shared/*/*eval*")
kinds = json.load(open(ev[0]))["strategies"][0]["false_positives_by_kind"]
assert "policy" in kinds, kinds
PY
# The demonstration anchor (demo_loss): the runner points it at the cell's own SFT
# demonstrations, evolve ttt writes their frames into the run directory, and the learner
# (which links no HDF5) reads them and adds the anchor's loss to every GRPO step.
sed 's/"name": "tiny"/"name": "anchor"/; s/"0,1"/"0"/; s/"max_horizon": 48}/"max_horizon": 48, "demo_loss": 0.5, "demo_frames": 64}/' "$tmp/tiny.json" > "$tmp/anchor.json"
"$evolve" experiment run --spec "$tmp/anchor.json" --out "$res" > "$tmp/anchor.log" 2>&1 && python3 - "$res" <<'PY' && ok "demo_loss: the learner anchors every step to the cell's SFT demonstrations" || { bad "demo anchor"; cat "$tmp/anchor.log"; }
import json, sys, glob, os
res = sys.argv[1]
cell = res + "/anchor/object_1demo_interval_s0"
c = json.load(open(cell + "/config.json"))
assert c["demo_loss"] == 0.5 and c["demo_per_task"] == 1 and c["demo_data"].endswith("demos_object_2.hdf5"), c
sft = [x for x in json.load(open(res + "/tiny/object_1demo_interval_s0/result.json"))["commands"] if x.startswith("evolve sft")]
assert ("--data " + c["demo_data"]) in sft[0], (sft, c["demo_data"])
frames = open(cell + "/run/demo_anchor.bin", "rb").read()
assert frames[:4] == b"EVDA" and len(frames) > 64 * 64 * 64 * 3 * 2, len(frames)
learner = [json.load(open(p)) for p in glob.glob(cell + "/run/processes/learner*.json")]
k = learner[0]["counters"]
assert k["demo_anchor_steps"] == k["updates"] and (k["updates"] == 0 or k["demo_anchor_loss"] > 0), k
PY
# Another SFT width (sft_hidden): its own policy beside the pinned one, named for the width.
sed 's/"name": "tiny"/"name": "wide", "sft_hidden": 32/; s/"0,1"/"0"/' "$tmp/tiny.json" > "$tmp/wide.json"
"$evolve" experiment run --spec "$tmp/wide.json" --out "$res" > "$tmp/wide.log" 2>&1 && python3 - "$res" <<'PY' && ok "sft_hidden: a policy of that width under its own name" || { bad "sft_hidden"; cat "$tmp/wide.log"; }
import json, sys, glob
res = sys.argv[1]
sft = [x for x in json.load(open(res + "/wide/object_1demo_interval_s0/result.json"))["commands"] if x.startswith("evolve sft")]
assert len(sft) == 1 and "--hidden 32" in sft[0] and "sft_object_1of2_h32.partial.ckpt" in sft[0], sft
assert glob.glob(res + "/shared/*/sft_object_1of2.ckpt") and glob.glob(res + "/shared/*/sft_object_1of2_h32.ckpt")
PY
# The policy kept part way (checkpoint_every): evolve ttt evaluates each kept point as it does
# the end, and the result lists them in order, the end last.
sed 's/"name": "tiny"/"name": "kept"/; s/"0,1"/"0"/; s/"iterations": 1,/"iterations": 2, "checkpoint_every": 1,/' "$tmp/tiny.json" > "$tmp/kept.json"
"$evolve" experiment run --spec "$tmp/kept.json" --out "$res" > "$tmp/kept.log" 2>&1 && python3 - "$res" <<'PY' && ok "checkpoint_every: the kept policy evaluated, by iteration in the result" || { bad "checkpoint_every"; cat "$tmp/kept.log"; }
import json, sys, os
res = sys.argv[1]
cell = res + "/kept/object_1demo_interval_s0"
r = json.load(open(cell + "/result.json"))
by = r["ttt_by_iteration"]
assert [b["iterations"] for b in by] == [1, 2], by
assert by[1]["success"] == r["ttt_success"] and len(by[0]["tasks"]) == 10, by
assert by[0]["success"] == json.load(open(cell + "/run/eval_iter_0001.json"))["success_rate"]
assert os.path.exists(cell + "/run/policy_iter_0001.ckpt") and os.path.exists(cell + "/run/policy_iter_0002.ckpt")
PY
"$evolve" experiment report --spec "$tmp/kept.json" --out "$res" --md "$tmp/kept.md" --figures "$tmp/kept_figures" > /dev/null 2>&1 && \
  python3 -c "assert open('$tmp/kept_figures/results_kept_kept.png','rb').read(8)==b'\x89PNG\r\n\x1a\n'" && \
  grep -q "results_kept_kept.png" "$tmp/kept.md" && grep -q "where the run kept its policy part way" "$tmp/kept.md" && \
  ok "report: the kept policy's success by iteration, plotted" || { bad "kept plot"; cat "$tmp/kept.md"; }
# Writes the result of kept's cell $1: seed 0's object result with the Python statements $2
# applied to it (r), for the report tests below (the report's arithmetic is what is tested).
derive_kept_result() {
  python3 - "$res" "$1" "$2" <<'PY'
import json, os, sys
res, cell, edits = sys.argv[1:4]
r = json.load(open(res + "/kept/object_1demo_interval_s0/result.json"))
exec(edits)
r["cell"] = cell
os.makedirs(res + "/kept/" + cell, exist_ok=True)
json.dump(r, open(res + "/kept/" + cell + "/result.json", "w"))
PY
}
# Two seeds: each seed's line and their mean, in the plot and as a table. Seed 1's result is
# seed 0's with other kept figures written in.
derive_kept_result object_1demo_interval_s1 \
  'r["seed"], r["sft_success"], r["ttt_success"] = 1, 0.5, 0.7
r["ttt_by_iteration"][0]["success"], r["ttt_by_iteration"][1]["success"] = 0.6, 0.7'
sed 's/"seeds": "0"/"seeds": "0,1"/' "$tmp/kept.json" > "$tmp/kept2.json"
"$evolve" experiment report --spec "$tmp/kept2.json" --out "$res" --md "$tmp/kept2.md" --figures "$tmp/kept_figures" > /dev/null 2>&1 && \
  python3 - "$res" "$tmp/kept2.md" <<'PY' && ok "report: every seed's kept policy and their mean, as a table" || { bad "kept table"; cat "$tmp/kept2.md"; }
import json, sys
res, md = sys.argv[1], open(sys.argv[2]).read()
r = json.load(open(res + "/kept/object_1demo_interval_s0/result.json"))
s0 = [100 * r["sft_success"]] + [100 * b["success"] for b in r["ttt_by_iteration"]]
s1 = [50.0, 60.0, 70.0]
assert "| kept policy, success % | SFT | 1 it. | 2 it. |" in md, md
for name, v in (("seed 0", s0), ("seed 1", s1), ("mean of 2 seeds", [(a + b) / 2 for a, b in zip(s0, s1)])):
    row = "| SFT + TTT (object), " + name + " | " + " | ".join("%.1f" % x for x in v) + " |"
    assert row in md, (row, md)
PY
# Two suites: a kept plot for each (each on its own scale), none for both. The goal cell's
# result is seed 0's object one with its suite renamed.
derive_kept_result goal_1demo_interval_s0 'r["suite"] = "goal"'
sed 's/"cells": \[{"suite": "object", "demos_per_task": 1}\]/"cells": [{"suite": "object", "demos_per_task": 1}, {"suite": "goal", "demos_per_task": 1}]/' "$tmp/kept.json" > "$tmp/kept3.json"
grep -q '"goal"' "$tmp/kept3.json" || bad "kept3.json: the sed did not add the goal cell"
"$evolve" experiment report --spec "$tmp/kept3.json" --out "$res" --md "$tmp/kept3.md" --figures "$tmp/kept3_figures" > /dev/null 2>&1 && \
  python3 - "$tmp/kept3_figures" "$tmp/kept3.md" <<'PY' && ok "report: a kept plot per suite" || { bad "kept plot per suite"; ls "$tmp/kept3_figures"; cat "$tmp/kept3.md"; }
import os, sys
figures, md = sys.argv[1], open(sys.argv[2]).read()
for suite in ("object", "goal"):
    png = "results_kept_kept_%s.png" % suite
    assert open(os.path.join(figures, png), "rb").read(8) == b"\x89PNG\r\n\x1a\n", png
    assert png in md, (png, md)
assert not os.path.exists(os.path.join(figures, "results_kept_kept.png")) and "results_kept_kept.png" not in md
assert "| SFT + TTT (goal), seed 0 |" in md and "| SFT + TTT (object), seed 0 |" in md, md
PY
# An experiment that continues another's finished run to more iterations (kept: 2, here 3)
# starts from a copy of its run directory: the first two iterations are not run again, the
# old end's evaluation is the kept point's, and the result says where it came from. One
# whose run is another (here another lr) is refused, naming the key.
sed 's/"name": "kept"/"name": "kept_more", "continues": "kept"/; s/"iterations": 2,/"iterations": 3,/' "$tmp/kept.json" > "$tmp/kept_more.json"
"$evolve" experiment run --spec "$tmp/kept_more.json" --out "$res" > "$tmp/kept_more.log" 2>&1 && python3 - "$res" <<'PY' && ok "continues: a finished run taken on to more iterations" || { bad "continues"; cat "$tmp/kept_more.log"; }
import json, sys
res = sys.argv[1]
r = json.load(open(res + "/kept_more/object_1demo_interval_s0/result.json"))
k = json.load(open(res + "/kept/object_1demo_interval_s0/result.json"))
assert r["continued_from"] == "kept/object_1demo_interval_s0" and r["continued_from_iterations"] == 2, r.get("continued_from")
assert [b["iterations"] for b in r["ttt_by_iteration"]] == [1, 2, 3], r["ttt_by_iteration"]
assert r["ttt_by_iteration"][0] == k["ttt_by_iteration"][0]
assert r["ttt_by_iteration"][1]["success"] == k["ttt_success"], "the old end's evaluation is the kept point's"
assert len(r["reward_by_iteration"]) == 3 and r["reward_by_iteration"][:2] == k["reward_by_iteration"], r["reward_by_iteration"]
ttt = [x for x in r["commands"] if x.startswith("evolve ttt")]
assert len(ttt) == 1 and "--resume" in ttt[0], ttt
assert any(x.startswith("evolve ttt") for x in r["continued_from_commands"])
assert len(r["audit_by_iteration"]) == 3, "the audit covers every iteration"
# The audit took the first two iterations' replays from the source's file of replays.
import re
log = open(res + "/kept_more/object_1demo_interval_s0/logs/audit.log").read()
m = re.search(r"replays: (\d+) of (\d+) rollouts replayed before", log)
assert m and 0 < int(m.group(1)) < int(m.group(2)), log[-2000:]
# Not run again: the first two iterations' metrics lines are the source's, timings included.
m = open(res + "/kept_more/object_1demo_interval_s0/run/metrics.jsonl").read().splitlines()
assert m[:2] == open(res + "/kept/object_1demo_interval_s0/run/metrics.jsonl").read().splitlines(), m
PY
"$evolve" experiment list --spec "$tmp/kept_more.json" --out "$res" | grep -q "object_1demo_interval_s0 .*(continued from kept/object_1demo_interval_s0)" \
  && ok "list names the run a cell continued" || bad "list of the continued cell"
sed 's/"name": "kept_more"/"name": "kept_lr"/; s/"iterations": 3,/"iterations": 3, "lr": 0.002,/' "$tmp/kept_more.json" > "$tmp/kept_lr.json"
expect_exit "continues: another run refused" 1 "not this run with fewer iterations (2 against 3; differing: config.lr)" "$evolve" experiment run --spec "$tmp/kept_lr.json" --out "$res"
# A clone has a result's result.json but not its run directory: the continuing cell runs from
# the start, and (synchronous: a run is a function of its seeds) ends where the continued one did.
mv "$res/kept_more" "$tmp/kept_more_continued" && mv "$res/kept/object_1demo_interval_s0/run" "$tmp/kept_run"
"$evolve" experiment run --spec "$tmp/kept_more.json" --out "$res" > "$tmp/clone.log" 2>&1 && python3 - "$res" "$tmp" <<'PY' && ok "continues: no run directory here, so run from the start to the same end" || { bad "continues without a run directory"; cat "$tmp/clone.log"; }
import json, sys
res, tmp = sys.argv[1], sys.argv[2]
log = open(tmp + "/clone.log").read()
assert "kept/object_1demo_interval_s0 has a result but no run directory here" in log and "runs from the start" in log, log[-2000:]
r = json.load(open(res + "/kept_more/object_1demo_interval_s0/result.json"))
c = json.load(open(tmp + "/kept_more_continued/object_1demo_interval_s0/result.json"))
assert "continued_from" not in r, r.get("continued_from")
ttt = [x for x in r["commands"] if x.startswith("evolve ttt")]
assert len(ttt) == 1 and "--resume" not in ttt[0], ttt
assert [b["iterations"] for b in r["ttt_by_iteration"]] == [1, 2, 3], r["ttt_by_iteration"]
assert [b["success"] for b in r["ttt_by_iteration"]] == [b["success"] for b in c["ttt_by_iteration"]], (r["ttt_by_iteration"], c["ttt_by_iteration"])
assert r["reward_by_iteration"] == c["reward_by_iteration"], (r["reward_by_iteration"], c["reward_by_iteration"])
PY
mv "$tmp/kept_run" "$res/kept/object_1demo_interval_s0/run"
# A per-suite execution (TttConfig "execution" as an object of suite: words): the cell's run
# and its SFT evaluation act that way (an evaluation of its own, named for it), no audit
# (evolve audit cannot replay one plan per 8 steps), the result says the execution.
sed 's/"name": "tiny"/"name": "exec"/; s/"0,1"/"0"/; s/"max_horizon": 48}/"max_horizon": 48, "execution": {"object": ["0.5"], "long": ["off\/4"]}}/' "$tmp/tiny.json" > "$tmp/exec.json"
"$evolve" experiment run --spec "$tmp/exec.json" --out "$res" > "$tmp/exec.log" 2>&1 && python3 - "$res" <<'PY' && ok "execution per suite: the run and its start evaluated that way, no audit" || { bad "execution per suite"; cat "$tmp/exec.log"; }
import json, sys, glob, os
res = sys.argv[1]
cell = res + "/exec/object_1demo_interval_s0"
r = json.load(open(cell + "/result.json"))
assert r["execution"] == "0.5" and r["audit_by_iteration"] == [], r.get("execution")
assert json.load(open(cell + "/config.json"))["execution"] == ["0.5"]
ev = [x for x in r["commands"] if x.startswith("evolve eval")]
assert len(ev) == 1 and "--execution 0.5" in ev[0] and "_exec_0.5.partial.json" in ev[0], ev
assert not any(x.startswith("evolve audit") for x in r["commands"]) and not os.path.exists(cell + "/audit.json")
after = json.load(open(cell + "/run/eval_after.json"))
assert after.get("ensemble_decay") == 0.5 and after["execute_steps"] == 1, after
PY
# An experiment whose cell is the very run of a finished cell of another (twin: tiny under
# another name) takes that cell's figures and runs no TTT; ens above (other critics) ran its own.
sed 's/"name": "tiny"/"name": "twin"/; s/"0,1"/"0"/' "$tmp/tiny.json" > "$tmp/twin.json"
"$evolve" experiment run --spec "$tmp/twin.json" --out "$res" > "$tmp/twin.log" 2>&1 && python3 - "$res" <<'PY' && ok "a cell that is another experiment's run is not run again" || { bad "reuse of the same run"; cat "$tmp/twin.log"; }
import json, sys
res = sys.argv[1]
t = json.load(open(res + "/twin/object_1demo_interval_s0/result.json"))
s = json.load(open(res + "/tiny/object_1demo_interval_s0/result.json"))
e = json.load(open(res + "/ens/object_1demo_interval_s0/result.json"))
assert t["reused_from"] == "tiny/object_1demo_interval_s0", t.get("reused_from")
assert t["experiment"] == "twin" and t["run_key"] == s["run_key"]
for k in ("sft_success", "ttt_success", "tasks", "reward_by_iteration", "audit_by_iteration", "commands"):
    assert t[k] == s[k], k
assert not any(x.startswith("evolve ttt") for x in t["commands_this_attempt"]), t["commands_this_attempt"]
assert "reused_from" not in e and e["run_key"] != s["run_key"], "ens has other critics: its own run"
assert any(x.startswith("evolve ttt") for x in e["commands"])
PY
[ ! -d "$res/twin/object_1demo_interval_s0/run" ] && ok "no run directory for the reused cell" || bad "the reused cell ran"
"$evolve" experiment list --spec "$tmp/twin.json" --out "$res" | grep -q "(the run of tiny/object_1demo_interval_s0)" \
  && ok "list names the run a cell took" || bad "list of the reused cell"
"$evolve" experiment report --spec "$tmp/twin.json" --out "$res" --md "$tmp/twin.md" --figures "$tmp/twin_figures" > /dev/null 2>&1 && \
  grep -q "| 0: [0-9.]* (= tiny) |" "$tmp/twin.md" && grep -q "^(= X): the same TTT run" "$tmp/twin.md" && \
  ok "the report marks the reused run" || { bad "report of the reused run"; cat "$tmp/twin.md"; }
# An output folder holding another experiment named tiny: refused, nothing overwritten.
sed 's/"0,1"/"7"/' "$tmp/tiny.json" > "$tmp/other.json"
before=$(find "$res/tiny" -name result.json -exec md5sum {} + | sort)
expect_exit "another experiment's folder" 2 "holds cells of another experiment named tiny" "$evolve" experiment run --spec "$tmp/other.json" --out "$res"
[ "$(find "$res/tiny" -name result.json -exec md5sum {} + | sort)" = "$before" ] && ok "nothing overwritten" || bad "results changed"
# --slurm against a squeue that fails now and then (a busy slurmctld, seen in CI with three
# Slurm clusters on two cores): the runner asks again instead of reading an empty answer as
# "every job has finished". sbatch and squeue are fakes on PATH (the I/O boundary only);
# the cell itself runs for real.
fake="$tmp/fakeslurm"; mkdir -p "$fake"
cat > "$fake/sbatch" <<'SH'
#!/usr/bin/env bash
# sbatch --parsable --job-name=X --output=DIR/slurm-%j.out --wrap 'CMD': runs CMD in the background.
out=""; wrap=""
for a in "$@"; do case "$a" in --output=*) out="${a#--output=}";; esac; done
while [ $# -gt 0 ]; do [ "$1" = "--wrap" ] && wrap="$2"; shift; done
id=$(( $(cat "$FAKE_SLURM/next" 2>/dev/null || echo 100) + 1 )); echo $id > "$FAKE_SLURM/next"
setsid bash -c "$wrap" > "${out//%j/$id}" 2>&1 < /dev/null &
echo $! > "$FAKE_SLURM/job_$id"
echo "$id"
SH
cat > "$fake/squeue" <<'SH'
#!/usr/bin/env bash
# squeue -h -o %i -j IDS: fails on calls 1-3 and on every 4th after, else lists the live jobs.
n=$(( $(cat "$FAKE_SLURM/calls" 2>/dev/null || echo 0) + 1 )); echo $n > "$FAKE_SLURM/calls"
if [ $n -le 3 ] || [ $((n % 4)) -eq 0 ]; then exit 1; fi
ids=""; while [ $# -gt 0 ]; do [ "$1" = "-j" ] && ids="$2"; shift; done
for id in ${ids//,/ }; do kill -0 "$(cat "$FAKE_SLURM/job_$id")" 2>/dev/null && echo "$id"; done
exit 0
SH
chmod +x "$fake/sbatch" "$fake/squeue"
sed 's/"0,1"/"3"/' "$tmp/tiny.json" > "$tmp/one.json"
FAKE_SLURM="$fake" PATH="$fake:$PATH" "$evolve" experiment run --spec "$tmp/one.json" --out "$tmp/res_slurm" --slurm > "$tmp/slurm.log" 2>&1 \
  && [ -f "$tmp/res_slurm/tiny/object_1demo_interval_s3/result.json" ] && [ "$(cat "$fake/calls")" -gt 3 ] \
  && ok "--slurm waits through failing squeue calls" || { bad "--slurm with a failing squeue"; cat "$tmp/slurm.log"; }
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
