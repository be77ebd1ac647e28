#!/usr/bin/env bash
# The evolve front door end to end: each command's output, and bad input ending with a
# clear message, a non-zero exit and nothing half-written.
#   evolve_cli_test.sh EVOLVE_BINARY LCM_SPY_LAUNCHER
set -u
evolve="$1"; spy="$2"
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
pass=0; fail=0
ok() { pass=$((pass+1)); echo "ok   $1"; }
bad() { fail=$((fail+1)); echo "FAIL $1"; }
# expect_fail NAME PATTERN CMD...: CMD exits non-zero and stderr matches PATTERN
expect_fail() {
  local name="$1" pattern="$2"; shift 2
  if "$@" >"$tmp/out" 2>"$tmp/err"; then bad "$name (exit 0)"; return; fi
  grep -q -- "$pattern" "$tmp/err" && ok "$name" || { bad "$name: stderr lacks '$pattern'"; cat "$tmp/err"; }
}

"$evolve" --help | grep -q "demos" && ok "evolve --help" || bad "evolve --help"
for c in suites render demos replay sft eval critic-train critic-eval audit doctor; do "$evolve" $c --help | grep -q -- "--" && ok "$c --help" || bad "$c --help"; done
"$evolve" suites | grep -q "open the bottom drawer of the cabinet" && ok "suites table" || bad "suites table"
"$evolve" suites --json > "$tmp/s.json" && python3 -c "import json,sys; d=json.load(open('$tmp/s.json')); assert [s['name'] for s in d]==['spatial','object','goal','long']; assert all(len(s['tasks'])==10 for s in d); assert [s['max_steps'] for s in d]==[220,280,300,520]" && ok "suites --json" || bad "suites --json"

"$evolve" render --suite goal --task 7 --camera eye_in_hand --size 64 --out "$tmp/r.png" >/dev/null && \
  python3 -c "d=open('$tmp/r.png','rb').read(); assert d[:8]==b'\x89PNG\r\n\x1a\n' and int.from_bytes(d[16:20],'big')==64" && ok "render png" || bad "render png"
[ ! -e "$tmp/r.partial.png" ] && ok "render leaves no partial file" || bad "render partial"
# llvmpipe rasterises in the calling thread by default (egl_context.h): the pixels are those of its helper threads.
for cam in agentview eye_in_hand; do
  "$evolve" render --suite spatial --task 4 --camera $cam --size 128 --out "$tmp/t0.png" >/dev/null && \
    LP_NUM_THREADS=2 "$evolve" render --suite spatial --task 4 --camera $cam --size 128 --out "$tmp/t2.png" >/dev/null && \
    cmp -s "$tmp/t0.png" "$tmp/t2.png" && ok "render in one thread, same pixels ($cam)" || bad "render threads change $cam's pixels"
done
expect_fail "unknown suite" "accepted: spatial, object, goal, long" "$evolve" render --suite libero --task 0 --out "$tmp/x.png"
expect_fail "task out of range" "must be in \[0, 9\], got 12" "$evolve" render --suite goal --task 12 --out "$tmp/x.png"
expect_fail "impossible size" "must be in \[8, 2048\], got 0" "$evolve" render --suite goal --task 1 --size 0 --out "$tmp/x.png"
expect_fail "bad camera" "agentview or eye_in_hand" "$evolve" render --suite goal --task 1 --camera top --out "$tmp/x.png"
expect_fail "unwritable folder" "does not exist" "$evolve" render --suite goal --task 1 --out "$tmp/no/such/x.png"
expect_fail "wrong extension" "must end with .png" "$evolve" render --suite goal --task 1 --out "$tmp/x.jpg"
expect_fail "unknown flag" "unknown flag --colour" "$evolve" render --suite goal --task 1 --colour red --out "$tmp/x.png"
expect_fail "unknown command" "unknown command" "$evolve" frobnicate

"$evolve" demos --suite object --tasks 1,6 --per-task 2 --size 64 --out "$tmp/d.hdf5" > "$tmp/demos.txt" 2>"$tmp/demos.err" && \
  grep -q "wrote 4 demonstrations" "$tmp/demos.txt" && grep -q "expert success per task" "$tmp/demos.txt" && ok "demos" || { bad "demos"; cat "$tmp/demos.txt" "$tmp/demos.err"; }
grep -q "demos object \[" "$tmp/demos.err" && ok "demos progress bar" || bad "demos progress bar"
[ ! -e "$tmp/d.hdf5.partial" ] && ok "demos leaves no partial file" || bad "demos partial"
"$evolve" replay --data "$tmp/d.hdf5" --demo 3 --out "$tmp/v.mp4" >/dev/null && [ -s "$tmp/v.mp4" ] && \
  python3 -c "d=open('$tmp/v.mp4','rb').read(64); assert b'ftyp' in d" && ok "replay mp4" || bad "replay mp4"
expect_fail "replay missing file" "cannot open" "$evolve" replay --data "$tmp/none.hdf5" --out "$tmp/v2.mp4"
echo "junk" > "$tmp/junk.hdf5"
expect_fail "replay malformed file" "not an HDF5 file" "$evolve" replay --data "$tmp/junk.hdf5" --out "$tmp/v2.mp4"
expect_fail "replay demo out of range" "must be in \[0, 3\], got 4" "$evolve" replay --data "$tmp/d.hdf5" --demo 4 --out "$tmp/v2.mp4"
[ ! -e "$tmp/v2.mp4" ] && [ ! -e "$tmp/v2.partial.mp4" ] && ok "failed replay writes nothing" || bad "failed replay wrote"
expect_fail "demos bad per-task" "must be in \[1, 300\]" "$evolve" demos --suite goal --per-task 0 --out "$tmp/e.hdf5"
expect_fail "demos bad tasks" "--tasks must be" "$evolve" demos --suite goal --tasks 3,x --out "$tmp/e.hdf5"
expect_fail "demos bad action noise" "must be in \[0, 1\]" "$evolve" demos --suite goal --action-noise 2 --out "$tmp/e.hdf5"
expect_fail "demos bad physics" "iterations takes an integer in \[1, 1000\]" "$evolve" demos --suite goal --physics iterations=0 --out "$tmp/e.hdf5"

"$evolve" sft --data "$tmp/d.hdf5" --steps 3 --batch 4 --execution-trials 1 --out "$tmp/p.ckpt" > "$tmp/sft.txt" 2>&1 && grep -q "wrote" "$tmp/sft.txt" && ok "sft" || { bad "sft"; cat "$tmp/sft.txt"; }
# The execution chosen after training, on validation states of the data's two tasks: five modes, one recorded.
[ "$(grep -c "^sft: validation states, " "$tmp/sft.txt")" = 5 ] && \
  grep -q "^sft: evolve eval runs each task as chosen on 1 validation states per task (tasks 1 [^;]*; 6 [^;]*; over the suite the best is .*)" "$tmp/sft.txt" && \
  [ ! -e "$tmp/p.partial.ckpt" ] && [ -z "$(ls "$tmp" | grep execution_)" ] && \
  ok "sft chooses the execution on validation states and leaves no trial files" || { bad "sft execution choice"; cat "$tmp/sft.txt"; ls "$tmp"; }
# The suite's choice for every task (--execution-choice suite), and a mixed choice followed per task.
"$evolve" sft --data "$tmp/d.hdf5" --steps 3 --batch 4 --execution-trials 1 --execution-choice suite --out "$tmp/psuite.ckpt" > "$tmp/sfts.txt" 2>&1 && \
  grep -q "^sft: evolve eval runs it with .* by default (chosen on 1 validation states per task)" "$tmp/sfts.txt" && \
  ! grep -q '"tasks":{"object_' "$tmp/psuite.ckpt" && grep -q '"tasks":{"object_' "$tmp/p.ckpt" && \
  ok "sft --execution-choice suite records one choice, task (the default) one per task" || { bad "sft --execution-choice"; cat "$tmp/sfts.txt"; }
expect_fail "sft bad execution margin" "must be in \[0, 1\]" "$evolve" sft --data "$tmp/d.hdf5" --steps 1 --execution-margin 2 --out "$tmp/px.ckpt"
expect_fail "sft bad execution choice" "--execution-choice must be task or suite, got 'each'" "$evolve" sft --data "$tmp/d.hdf5" --steps 1 --execution-choice each --out "$tmp/px.ckpt"
grep -q "4 demonstrations (4 labelled by the expert's commands, 0 by executed actions)" "$tmp/sft.txt" && ok "sft labels from expert_actions" || { bad "sft labels"; cat "$tmp/sft.txt"; }
"$evolve" sft --data "$tmp/d.hdf5" --steps 2 --batch 4 --depth 2 --hidden 32 --labels executed --execution-trials 0 --out "$tmp/p2.ckpt" > "$tmp/sft2.txt" 2>&1 && \
  ! grep -q "validation states" "$tmp/sft2.txt" && \
  grep -q "0 labelled by the expert's commands, 4 by executed" "$tmp/sft2.txt" && \
  "$evolve" eval --policy "$tmp/p2.ckpt" --suite object --trials 1 > /dev/null 2>&1 && ok "sft --depth 2 --labels executed, and eval loads it" || { bad "sft --depth"; cat "$tmp/sft2.txt"; }
"$evolve" sft --data "$tmp/d.hdf5" --steps 2 --batch 4 --hidden 32 --image 32 --execution-trials 0 --out "$tmp/p32.ckpt" > /dev/null 2>&1 && \
  "$evolve" eval --policy "$tmp/p32.ckpt" --suite object --tasks 0 --trials 1 > /dev/null 2>&1 && \
  [ "$(grep -a -o -m1 "image=[0-9]*" "$tmp/p32.ckpt" | head -1)" = image=32 ] && ok "sft --image 32: recorded, and eval runs it" || bad "sft --image 32"
expect_fail "sft image not a divisor" "--image 48: image size 64 is not a multiple of 48" "$evolve" sft --data "$tmp/d.hdf5" --image 48 --out "$tmp/q.ckpt"
expect_fail "sft bad labels" "must be auto, expert or executed, got 'clean'" "$evolve" sft --data "$tmp/d.hdf5" --labels clean --out "$tmp/q.ckpt"
expect_fail "sft steps word" "--steps must be 'auto' or an integer in \[1, 1000000\], got 'lots'" "$evolve" sft --data "$tmp/d.hdf5" --steps lots --out "$tmp/q.ckpt"
expect_fail "sft hidden word" "--hidden must be 'auto' or an integer in \[8, 4096\], got 'wide'" "$evolve" sft --data "$tmp/d.hdf5" --hidden wide --out "$tmp/q.ckpt"
expect_fail "critic-train takes no steps auto" "--steps must be an integer, got 'auto'" "$evolve" critic-train --data "$tmp/d.hdf5" --steps auto --out "$tmp/q.ckpt"
expect_fail "demos retries word" "--retries must be 'auto' or an integer in \[0, 8\], got 'x'" "$evolve" demos --suite goal --retries x --out "$tmp/e.hdf5"
expect_fail "sft bad depth" "must be in \[1, 4\]" "$evolve" sft --data "$tmp/d.hdf5" --depth 5 --out "$tmp/q.ckpt"
"$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --json "$tmp/e.json" --video "$tmp/vid" > "$tmp/eval.txt" 2>&1 && \
  python3 -c "import json; d=json.load(open('$tmp/e.json')); assert d['suite']=='object' and d['trials_per_task']==1 and len(d['tasks'])==10 and 0<=d['success_rate']<=1 and all('instruction' in t and 'success_rate' in t for t in d['tasks']); tr=d['trials']; assert len(tr)==10; n=[len(t['goal_in_failures']) for t in d['tasks']]; assert all(x['success']==(x['goal_held_at_end']==(1<<n[x['task']])-1) and x['goal_held_at_end']&~x['goal_ever_held']==0 for x in tr); assert all(t['failures']==sum(1 for x in tr if x['task']==i and not x['success']) and all(0<=g['failures_ending_with_it']<=g['failures_reaching_it']<=t['failures'] for g in t['goal_in_failures']) for i,t in enumerate(d['tasks']))" && ok "eval json, with the sub-goals of every trial" || { bad "eval json"; cat "$tmp/eval.txt"; }
[ "$(ls "$tmp/vid"/*.mp4 2>/dev/null | wc -l)" -eq 10 ] && [ "$(ls "$tmp/vid"/*.png 2>/dev/null | wc -l)" -eq 10 ] && python3 -c "import glob; assert all(open(f,'rb').read(8)==b'\x89PNG\r\n\x1a\n' for f in glob.glob('$tmp/vid/*.png'))" && ok "eval videos and contact sheets" || bad "eval videos"
expect_fail "sft missing data" "cannot open" "$evolve" sft --data "$tmp/none.hdf5" --out "$tmp/q.ckpt"
expect_fail "sft wrong extension" "must end with .ckpt" "$evolve" sft --data "$tmp/d.hdf5" --out "$tmp/q.pt"
# Recovery demonstrations: the policy runs first, the retrying expert takes over.
"$evolve" demos --suite object --tasks 1 --per-task 2 --size 64 --policy "$tmp/p.ckpt" --takeover 20:40 --out "$tmp/r.hdf5" > "$tmp/rdemos.txt" 2>&1 && \
  grep -q "wrote 2 demonstrations" "$tmp/rdemos.txt" && grep -q "after the policy's takeover" "$tmp/rdemos.txt" && \
  "$evolve" sft --data "$tmp/d.hdf5,$tmp/r.hdf5" --steps 2 --batch 4 --out "$tmp/pr.ckpt" > /dev/null 2>&1 && \
  ok "demos --policy (recovery demonstrations), and sft reads them" || { bad "demos --policy"; cat "$tmp/rdemos.txt"; }
expect_fail "demos bad takeover" "--takeover '40:20' is not A:B with 0 <= A <= B < 280" "$evolve" demos --suite object --policy "$tmp/p.ckpt" --takeover 40:20 --out "$tmp/e.hdf5"
expect_fail "demos takeover without policy" "--takeover needs --policy" "$evolve" demos --suite object --takeover stall --out "$tmp/e.hdf5"
expect_fail "demos policy without retries" "--policy needs --retries >= 1" "$evolve" demos --suite object --policy "$tmp/p.ckpt" --retries 0 --out "$tmp/e.hdf5"
head -c 200 "$tmp/p.ckpt" > "$tmp/trunc.ckpt"
# Sampled evaluation: seeded by task and trial (the same frames twice), other frames than argmax's.
for k in 1 2; do "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --temperature 1 --json "$tmp/es$k.json" --video "$tmp/vs$k" > "$tmp/evals.txt" 2>&1 || bad "eval --temperature"; done
python3 -c "import json; d=json.load(open('$tmp/es1.json')); assert d['temperature']==1.0; assert 'temperature' not in json.load(open('$tmp/e.json'))" && \
  cmp -s "$tmp/vs1/$(ls "$tmp/vs1" | grep png | head -1)" "$tmp/vs2/$(ls "$tmp/vs2" | grep png | head -1)" && \
  ! cmp -s "$tmp/vs1/$(ls "$tmp/vs1" | grep png | head -1)" "$tmp/vid/$(ls "$tmp/vid" | grep png | head -1)" && \
  ok "eval --temperature samples, the same actions each time" || { bad "eval --temperature"; cat "$tmp/evals.txt"; }
expect_fail "eval temperature range" "must be in \[0, 10\]" "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --temperature 11
"$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --temperature 1 --sample-window 2 --json "$tmp/esw.json" > "$tmp/evalsw.txt" 2>&1 && \
  python3 -c "import json; d=json.load(open('$tmp/esw.json')); assert d['sample_window']==2 and d['temperature']==1.0; assert 'sample_window' not in json.load(open('$tmp/es1.json'))" && \
  ok "eval --sample-window samples within the window and says so" || { bad "eval --sample-window"; cat "$tmp/evalsw.txt"; }
expect_fail "eval sample window without temperature" "needs --temperature T > 0" "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --sample-window 2
expect_fail "eval sample window range" "must be in \[0, 255\]" "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --temperature 1 --sample-window 256
expect_fail "eval truncated policy" "truncated" "$evolve" eval --policy "$tmp/trunc.ckpt" --suite object --trials 1
expect_fail "eval foreign policy" "bad magic" "$evolve" eval --policy "$tmp/d.hdf5" --suite object --trials 1
expect_fail "eval execute range" "must be in \[1, 8\]" "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --execute 9
"$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --tasks 3 --ensemble 0 --ensemble-gripper newest --json "$tmp/een.json" > "$tmp/evalen.txt" 2>&1 && \
  python3 -c "import json; d=json.load(open('$tmp/een.json')); assert d['ensemble_decay']==0 and d['execute_steps']==1 and d['ensemble_gripper']=='newest'" && \
  ok "eval --ensemble: plans at every step unless told, recorded in the JSON" || { bad "eval --ensemble"; cat "$tmp/evalen.txt"; }
# Solver settings: named in the JSON when not the published ones; a bad one is refused with what is accepted.
"$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --tasks 3 --physics timestep=0.0071428571428571 --json "$tmp/eph.json" > "$tmp/evalph.txt" 2>&1 && \
  python3 -c "import json; d=json.load(open('$tmp/eph.json')); assert d['physics'].startswith('timestep=0.00714285714285'), d['physics']; assert 'physics' not in json.load(open('$tmp/een.json'))" && \
  ok "eval --physics: recorded in the JSON" || { bad "eval --physics"; cat "$tmp/evalph.txt"; }
# Workers draw trials from one shared counter: each trial's result is the same whichever
# worker ran it, so 1 and 3 workers give the same trials (and 3 workers for 2 tasks x 2 trials
# leave none out).
for w in 1 3; do "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 2 --tasks 3,5 --workers $w --json "$tmp/ew$w.json" > "$tmp/evalw.txt" 2>&1 || bad "eval --workers $w"; done
python3 -c "import json; a, b = (json.load(open('$tmp/ew%d.json' % w))['trials'] for w in (1, 3)); assert len(a) == 4 and a == b, (a, b)" && \
  ok "eval: 1 and 3 workers give the same trials" || { bad "eval --workers"; cat "$tmp/evalw.txt"; }
expect_fail "eval physics timestep" "divide 0.05" "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --physics timestep=0.003
# Validation states: other init states than the evaluation's, named in the JSON and the table.
"$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 2 --tasks 3 --states validation --json "$tmp/eval_val.json" > "$tmp/evalval.txt" 2>&1 && \
  python3 -c "import json; d=json.load(open('$tmp/eval_val.json')); assert d['states']=='validation' and len(d['trials'])==2" && \
  grep -q "validation init states 4000000..4000001" "$tmp/evalval.txt" && \
  ok "eval --states validation: recorded in the JSON and named in the table" || { bad "eval --states validation"; cat "$tmp/evalval.txt"; }
expect_fail "eval states word" "--states must be eval or validation, got 'test'" "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --states test
# --ensemble auto (the default): as sft chose (recorded in p.ckpt); no record (p2.ckpt): whole chunks; 'off': whole chunks.
"$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --tasks 1 --json "$tmp/eauto.json" > "$tmp/evalauto.txt" 2>&1 && \
  "$evolve" eval --policy "$tmp/p2.ckpt" --suite object --trials 1 --tasks 1 --json "$tmp/eauto2.json" > /dev/null 2>&1 && \
  "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --tasks 1 --ensemble off --json "$tmp/eoff.json" > /dev/null 2>&1 && \
  python3 -c "
import json, re
a=json.load(open('$tmp/eauto.json')); b=json.load(open('$tmp/eauto2.json')); o=json.load(open('$tmp/eoff.json'))
m=re.search(r'\(tasks 1 (whole chunks(, ([0-9]) of 8 steps)?|D = ([0-9.]+)); 6 ', open('$tmp/sft.txt').read())
chosen=None if m.group(4) is None else float(m.group(4))  # task 1's own choice
steps=1 if chosen is not None else int(m.group(3) or 8)
assert a['ensemble']=='auto' and a.get('ensemble_decay')==chosen and a['execute_steps']==steps, (a, chosen, steps)
assert b['ensemble']=='auto' and 'ensemble_decay' not in b and b['execute_steps']==8, b
assert o['ensemble']=='off' and 'ensemble_decay' not in o and o['execute_steps']==8, o" && \
  grep -q "^execution: .*(--ensemble auto: " "$tmp/evalauto.txt" && \
  ok "eval --ensemble auto runs a policy as sft chose, whole chunks without a choice or with off" || { bad "eval --ensemble auto"; cat "$tmp/evalauto.txt"; }
# A per-task record (made by hand: a 3-step policy chooses whole chunks everywhere): each task runs as its own entry says,
# task 1 half chunks (4 of each chunk's 8 steps), task 6 ensembled.
python3 "$here/checkpoint_metadata.py" "$tmp/p.ckpt" "$tmp/pmix.ckpt" \
  "m['execution']['ensemble_decay']=None; m['execution']['tasks']={'object_1_cream_cheese':{'ensemble_decay':None,'execute_steps':4},'object_6_butter':{'ensemble_decay':0.5}}" && \
  "$evolve" eval --policy "$tmp/pmix.ckpt" --suite object --trials 2 --tasks 1,6 --json "$tmp/emix.json" > "$tmp/evalmix.txt" 2>&1 && \
  "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 2 --tasks 1,6 --ensemble 0.5 --json "$tmp/emix05.json" > /dev/null 2>&1 && \
  "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 2 --tasks 1,6 --ensemble off --execute 4 --json "$tmp/emixoff.json" > /dev/null 2>&1 && \
  grep -q "^execution: per task, .*: 1 whole chunks, 4 of 8 steps; 6 D = 0.5" "$tmp/evalmix.txt" && grep -q "butter .*\[D = 0.5\]" "$tmp/evalmix.txt" && \
  python3 -c "
import json
m=json.load(open('$tmp/emix.json')); h=json.load(open('$tmp/emix05.json')); o=json.load(open('$tmp/emixoff.json'))
assert m['execution_per_task'] and 'execute_steps' not in m and 'ensemble_decay' not in m, m
assert [(t['ensemble_decay'], t['execute_steps']) for t in m['tasks']]==[(None, 4), (0.5, 1)], m['tasks']
assert [x for x in m['trials'] if x['task']==1]==[x for x in o['trials'] if x['task']==1]
assert [x for x in m['trials'] if x['task']==6]==[x for x in h['trials'] if x['task']==6]
assert 'execution_per_task' not in h and h['execute_steps']==1 and 'ensemble_decay' not in h['tasks'][0]" && \
  ok "eval --ensemble auto follows a per-task choice task by task" || { bad "eval per-task execution"; cat "$tmp/evalmix.txt"; }
# --execution (a TTT configuration's words, per task): the same trials as the record above and as each mode alone.
"$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 2 --tasks 1,6 --execution off,off/4,off,off,off,off,0.5,off,off,off --json "$tmp/eexec.json" > "$tmp/evalexec.txt" 2>&1 && \
  grep -q "^execution: per task, as --execution names it: 1 whole chunks, 4 of 8 steps; 6 D = 0.5" "$tmp/evalexec.txt" && \
  python3 -c "
import json
x=json.load(open('$tmp/eexec.json')); m=json.load(open('$tmp/emix.json'))
assert x['trials']==m['trials'] and [(t['ensemble_decay'], t['execute_steps']) for t in x['tasks']]==[(None, 4), (0.5, 1)], x" && \
  ok "eval --execution names each task's execution: the trials of the same per-task record" || { bad "eval --execution"; cat "$tmp/evalexec.txt"; }
expect_fail "eval execution count" "--execution must name one execution or one per task of object (10), got 2" "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --execution off,0.5
expect_fail "eval execution word" "--execution: execution 'always' is not off, off/1, off/2, off/4 or a decay in \[-2, 2\]" "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --execution always
expect_fail "eval execution with ensemble" "give it without --ensemble and --execute" "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --execution 0.5 --ensemble off
"$evolve" eval --policy "$tmp/p.ckpt,$tmp/p.ckpt" --suite object --trials 1 --tasks 1 --json "$tmp/epself.json" > "$tmp/evalpself.txt" 2>&1 && \
  "$evolve" eval --policy "$tmp/p.ckpt,$tmp/p2.ckpt" --suite object --trials 1 --tasks 1 --json "$tmp/ep2.json" > "$tmp/evalp2.txt" 2>&1 && \
  grep -q "^policy ensemble: 2 policies" "$tmp/evalp2.txt" && \
  python3 -c "import json; a=json.load(open('$tmp/eauto.json')); s=json.load(open('$tmp/epself.json')); e=json.load(open('$tmp/ep2.json')); assert s['trials']==a['trials'] and s['ensemble_policies']==2 and e['ensemble_policies']==2 and 'ensemble_policies' not in a and e.get('ensemble_decay')==a.get('ensemble_decay')" && \
  ok "eval --policy a,b: a policy ensemble, recorded; a policy with itself acts as alone" || { bad "eval policy ensemble"; cat "$tmp/evalp2.txt"; }
expect_fail "eval ensemble member missing" "no-such.ckpt" "$evolve" eval --policy "$tmp/p.ckpt,$tmp/no-such.ckpt" --suite object --trials 1
expect_fail "eval ensemble range" "must be in \[-2, 2\], got 3" "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --ensemble 3
expect_fail "eval ensemble gripper" "must be mean or newest, got 'claw'" "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --ensemble 0 --ensemble-gripper claw
expect_fail "eval ensemble word" "--ensemble must be 'auto', 'off' or a number in \[-2, 2\], got 'on'" "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --ensemble on
expect_fail "eval trials range" "must be in \[1, 50\]" "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 51
# A subset of the tasks: the same trials as in the whole suite's evaluation, the rate over these tasks.
"$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --tasks 7,2 --json "$tmp/et.json" > "$tmp/evalt.txt" 2>&1 && \
  python3 -c "import json; a=json.load(open('$tmp/e.json')); d=json.load(open('$tmp/et.json')); assert d['task_indices']==[7,2] and 'task_indices' not in a; assert [t['name'] for t in d['tasks']]==[a['tasks'][2]['name'], a['tasks'][7]['name']]; assert [x for x in d['trials']]==[x for x in a['trials'] if x['task'] in (2,7)]; assert abs(d['success_rate']-sum(x['success'] for x in d['trials'])/2)<1e-12" && \
  ok "eval --tasks: those tasks' trials, as in the whole suite's" || { bad "eval --tasks"; cat "$tmp/evalt.txt"; }
expect_fail "eval task out of range" "--tasks must be 'all' or indices" "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --tasks 3,12
expect_fail "eval task named twice" "--tasks names task 2 twice" "$evolve" eval --policy "$tmp/p.ckpt" --suite object --trials 1 --tasks 2,7,2

"$evolve" critic-train --data "$tmp/d.hdf5" --steps 3 --batch 4 --failures-per-task 1 --out "$tmp/c.ckpt" > "$tmp/ct.txt" 2>&1 && grep -q "wrote" "$tmp/ct.txt" \
  && grep -q "object failures: 10 rollouts" "$tmp/ct.txt" && ok "critic-train with labelled failures" || { bad "critic-train"; cat "$tmp/ct.txt"; }
"$evolve" critic-train --data "$tmp/d.hdf5" --steps 3 --batch 4 --failures-per-task 0 --policy "$tmp/p.ckpt" --policy-rollouts-per-task 1 \
  --out "$tmp/cp.ckpt" > "$tmp/ctp.txt" 2>&1 && grep -q "object policy rollouts: 10 rollouts" "$tmp/ctp.txt" && grep -q "wrote" "$tmp/ctp.txt" \
  && ok "critic-train with the policy's own rollouts" || { bad "critic-train --policy"; cat "$tmp/ctp.txt"; }
expect_fail "critic-train policy is a critic" "expected a evolve.vla_policy/v1 checkpoint" "$evolve" critic-train --data "$tmp/d.hdf5" --policy "$tmp/c.ckpt" --out "$tmp/c3.ckpt"
expect_fail "critic-train policy flag without a policy" "--policy-stride needs --policy" "$evolve" critic-train --data "$tmp/d.hdf5" --policy-stride 2 --out "$tmp/c3.ckpt"
expect_fail "critic-train success hold without a policy" "--policy-success-hold needs --policy" "$evolve" critic-train --data "$tmp/d.hdf5" --policy-success-hold 32 --out "$tmp/c3.ckpt"
expect_fail "critic-train success hold range" "must be in \[0, 64\]" "$evolve" critic-train --data "$tmp/d.hdf5" --policy "$tmp/p.ckpt" --policy-success-hold 65 --out "$tmp/c3.ckpt"
expect_fail "critic-train policy stride" "must be in \[1, 64\]" "$evolve" critic-train --data "$tmp/d.hdf5" --policy "$tmp/p.ckpt" --policy-stride 0 --out "$tmp/c3.ckpt"
"$evolve" critic-eval --critic "$tmp/c.ckpt" --suite object --successes 2 --failures 2 --json "$tmp/ce.json" --plot "$tmp/ce.png" > "$tmp/ce.txt" 2>&1 && \
  python3 -c "import json; d=json.load(open('$tmp/ce.json')); n=[s['name'] for s in d['strategies']]; assert n==['interval','vanilla','uniform-4','uniform-8'], n; assert all(0<=s['f1']<=1 and s['critic_calls_per_rollout']>0 for s in d['strategies'])" && \
  python3 -c "d=open('$tmp/ce.png','rb').read(8); assert d==b'\x89PNG\r\n\x1a\n'" && ok "critic-eval json and plot" || { bad "critic-eval"; cat "$tmp/ce.txt"; }
"$evolve" critic-eval --critic "$tmp/c.ckpt" --suite object --successes 1 --failures 4 --strategies interval --policy "$tmp/p.ckpt" --json "$tmp/cep.json" > "$tmp/cep.txt" 2>&1 && \
  python3 -c "import json; d=json.load(open('$tmp/cep.json')); k=d['strategies'][0]['false_positives_by_kind']; assert sorted(k)==['drop','policy','stall','wrong-target'], k; assert all(v['rollouts']==1 for v in k.values()), k" && \
  ok "critic-eval with a weak policy's failures" || { bad "critic-eval --policy"; cat "$tmp/cep.txt"; }
# Two copies of one critic: each member's rows and the ensemble's are the same numbers.
"$evolve" critic-eval --critic "$tmp/c.ckpt,$tmp/c.ckpt" --suite object --successes 2 --failures 2 --strategies interval --ensemble mean-std --json "$tmp/cee.json" > "$tmp/cee.txt" 2>&1 && \
  python3 -c "
import json; d=json.load(open('$tmp/cee.json')); s=d['strategies']
assert [x['scorer'] for x in s]==['critic 1','critic 2','ensemble mean-std k=1'], s
assert d['ensemble']['members']==['$tmp/c.ckpt']*2
for k in ('f1','precision','recall','correlation','critic_calls_per_rollout'): assert s[0][k]==s[1][k]==s[2][k], k" && \
  ok "critic-eval of an ensemble" || { bad "critic-eval ensemble"; cat "$tmp/cee.txt"; }
expect_fail "critic-eval unknown ensemble rule" "unknown ensemble rule 'max' (accepted: min, mean, mean-std)" "$evolve" critic-eval --critic "$tmp/c.ckpt" --suite object --ensemble max
expect_fail "critic-eval ensemble of a critic and a policy" "expected a evolve.progress_critic/v1 checkpoint" "$evolve" critic-eval --critic "$tmp/c.ckpt,$tmp/p.ckpt" --suite object
expect_fail "critic-eval policy successes without a policy" "--policy-successes needs --policy" "$evolve" critic-eval --critic "$tmp/c.ckpt" --suite object --policy-successes 1
expect_fail "critic-eval policy successes range" "must be in \[0, 2\]" "$evolve" critic-eval --critic "$tmp/c.ckpt" --suite object --successes 2 --policy "$tmp/p.ckpt" --policy-successes 3
expect_fail "critic-eval weak policy is a critic" "expected a evolve.vla_policy/v1 checkpoint" "$evolve" critic-eval --critic "$tmp/c.ckpt" --suite object --policy "$tmp/c.ckpt"
expect_fail "critic-eval with a policy checkpoint" "expected a evolve.progress_critic/v1 checkpoint" "$evolve" critic-eval --critic "$tmp/p.ckpt" --suite object
expect_fail "critic-train bad exclude" "unknown suite" "$evolve" critic-train --data "$tmp/d.hdf5" --exclude-suite moon --out "$tmp/c2.ckpt"
expect_fail "critic-eval bad strategy" "unknown progress strategy" "$evolve" critic-eval --critic "$tmp/c.ckpt" --suite object --strategies interval,magic

"$evolve" bench sim --steps 100 | grep -q "physics/s" && ok "bench sim runs" || bad "bench sim"
"$evolve" bench policy --iterations 10 > "$tmp/bp.txt" && grep -q "batch  1" "$tmp/bp.txt" \
  && grep -q "batch  8, rows as alone: .* rows bit for bit as at batch 1: 8 of 8" "$tmp/bp.txt" \
  && ok "bench policy runs; a forward with rows as alone gives every row its batch-1 bits" || { bad "bench policy"; cat "$tmp/bp.txt"; }
"$evolve" bench learner --reps 1 --steps 16 --group 2 > "$tmp/bl.txt" && grep -q "saturates at" "$tmp/bl.txt" && grep -q "^ *512 " "$tmp/bl.txt" \
  && ok "bench learner runs" || { bad "bench learner"; cat "$tmp/bl.txt"; }
mkdir -p "$tmp/lone" && cp "$evolve" "$tmp/lone/evolve"
expect_fail "bench critic without its worker beside it" "evolve-critic, which is not there (or not executable)" "$tmp/lone/evolve" bench critic --requests 20
expect_fail "bench policy bad batches" "batches takes batch sizes in \\[1, 32\\], comma-separated; got '2,64' ('64')" "$evolve" bench policy --batches 2,64
expect_fail "bench learner bad steps" "steps must be in \\[8, 4096\\], got 0" "$evolve" bench learner --steps 0
expect_fail "bench ttt actors not increasing" "counts must increase, got 4,2" "$evolve" bench ttt --actors 4,2
expect_fail "bench ttt actors bad count" "'0' in '0,2' is not a count in \\[1, 64\\]" "$evolve" bench ttt --actors 0,2
expect_fail "bench ttt plot not png" "must end with .png" "$evolve" bench ttt --actors 1,2 --plot "$tmp/sweep.txt"
echo '{"critic_image": 128}' > "$tmp/ci128.json"; mkdir -p "$tmp/bt"
TMPDIR="$tmp/bt" expect_fail "bench ttt refuses a critic_image its critic does not take" "critic_image is 128 px but .*random_critic.ckpt takes 64 px frames" "$evolve" bench ttt --config "$tmp/ci128.json" --iterations 1
[ -z "$(ls -A "$tmp/bt" 2>/dev/null)" ] && ok "bench ttt removes its temporary folder after an error" || bad "bench ttt left $(ls "$tmp/bt")"
"$evolve" bench critic --iterations 5 --requests 20 --lcm-url "udpm://239.255.76.93:7793?ttl=0&recv_buf_size=8388608" 2>/dev/null | grep -q "p99" && ok "bench critic runs" || bad "bench critic"
"$spy" --check >/dev/null && ok "lcm-spy class path" || bad "lcm-spy class path"

# The processes of a distributed run: help, the configuration, bad input.
bin="$(dirname "$evolve")"
for p in evolve-actor evolve-learner evolve-coordinator evolve-critic; do
  "$bin/$p" --help | grep -q -- "--run-id" && ok "$p --help" || bad "$p --help"
done
for p in evolve-actor evolve-learner evolve-coordinator; do
  "$bin/$p" --print-config > "$tmp/cfg.json" && python3 -c "import json; d=json.load(open('$tmp/cfg.json')); assert d['group']==8 and d['reward']=='interval' and d['horizon_fractions']==[0.4,0.7,1.0]" \
    && ok "$p --print-config" || bad "$p --print-config"
done
echo '{"iterations": 4, "grup": 8}' > "$tmp/badkey.json"
expect_fail "config unknown key" "badkey.json: unknown key 'grup'" "$bin/evolve-coordinator" --config "$tmp/badkey.json" --run-id r
echo '{"lr": "fast"}' > "$tmp/badtype.json"
expect_fail "config wrong type" "key 'lr': wrong type" "$bin/evolve-learner" --config "$tmp/badtype.json" --run-id r --policy "$tmp/p.ckpt"
echo '{"group": 1000}' > "$tmp/badrange.json"
expect_fail "config out of range" "key 'group': out of range, got 1000 (accepts an integer in \[2, 64\])" "$bin/evolve-actor" --config "$tmp/badrange.json" --run-id r
"$bin/evolve-coordinator" --config "$tmp/cfg.json" --print-config | grep -q '"group": 8' && ok "print-config shows a file's values" || bad "print-config with a file"
expect_fail "run id required" "--run-id is required" "$bin/evolve-actor"
expect_fail "bad run id" "--run-id" "$bin/evolve-coordinator" --run-id "no spaces"
expect_fail "learner needs a policy" "--policy is required" "$bin/evolve-learner" --run-id r
expect_fail "ttt needs a policy" "--policy" "$evolve" ttt --suite object --out "$tmp/t"
expect_fail "ttt needs a critic" "--critic is required with --reward interval" "$evolve" ttt --suite object --policy "$tmp/p.ckpt" --out "$tmp/t"
expect_fail "ttt bad reward" "unknown progress strategy" "$evolve" ttt --suite object --policy "$tmp/p.ckpt" --critic "$tmp/c.ckpt" --reward best --out "$tmp/t"
expect_fail "ttt critic is a policy" "progress_critic" "$evolve" ttt --suite object --policy "$tmp/p.ckpt" --critic "$tmp/p.ckpt" --out "$tmp/t"
"$evolve" ttt --help | grep -q -- "--actors" && ok "ttt --help" || bad "ttt --help"
# A run directory never lies: a directory that holds a run is refused without --resume, and
# --resume refuses a directory without a run or with another run's id.
mkdir -p "$tmp/prev" && echo '{"run_id": "old_run"}' > "$tmp/prev/run.json"
expect_fail "ttt into a previous run" "holds a previous run (run.json); give --resume" "$evolve" ttt --suite object --policy "$tmp/p.ckpt" --critic "$tmp/c.ckpt" --out "$tmp/prev"
expect_fail "ttt resume of another run" "holds run 'old_run', not 'new_run'" "$evolve" ttt --suite object --policy "$tmp/p.ckpt" --critic "$tmp/c.ckpt" --out "$tmp/prev" --resume --run-id new_run
mkdir -p "$tmp/empty"
expect_fail "ttt resume of nothing" "holds no run to continue" "$evolve" ttt --suite object --policy "$tmp/p.ckpt" --critic "$tmp/c.ckpt" --out "$tmp/empty" --resume
# The oracle baseline needs no critic: it gets past the critic check to the run directory's.
expect_fail "ttt oracle without a critic" "holds no run to continue" "$evolve" ttt --suite object --policy "$tmp/p.ckpt" --reward oracle --out "$tmp/empty" --resume
[ ! -e "$tmp/prev/config.json" ] && ok "a refused run directory is left untouched" || bad "the refused run directory was written"
# A resume goes on with the configuration the run began with (only the iterations, which are
# kept and the transport's timings may change), and never to fewer iterations than it has done.
mkdir -p "$tmp/began" && echo '{"run_id": "began_run"}' > "$tmp/began/run.json"
"$bin/evolve-coordinator" --print-config | python3 -c "import json,sys; c=json.load(sys.stdin); c['reward']='oracle'; print(json.dumps(c))" > "$tmp/began/config.json"
echo '{"iterations": 3, "done": false, "iterations_done": 3}' > "$tmp/began/run_state.json"
echo '{"lr": 0.001}' > "$tmp/lr.json"
expect_fail "ttt resume with another lr" 'began with another configuration (lr 2.*-> 0.001' "$evolve" ttt --suite object --policy "$tmp/p.ckpt" --reward oracle --out "$tmp/began" --resume --config "$tmp/lr.json"
expect_fail "ttt resume to fewer iterations than done" "has done 3 iterations; iterations 2 would undo them" "$evolve" ttt --suite object --policy "$tmp/p.ckpt" --reward oracle --out "$tmp/began" --resume --iterations 2

# Without a run key a process refuses a URL that can leave the host; a key file must be
# private and long enough (checked before anything starts).
expect_fail "keyless on ttl=1" "can leave this host and no run key is set" env -u EVOLVE_AUTH_KEY_FILE "$bin/evolve-actor" --run-id r --lcm-url "udpm://239.255.76.99:7799?ttl=1"
expect_fail "critic keyless on ttl=1" "can leave this host" env -u EVOLVE_AUTH_KEY_FILE "$bin/evolve-critic" --run-id r --critic "$tmp/c.ckpt" --lcm-url "udpm://239.255.76.99:7799?ttl=1"
expect_fail "critic unknown ensemble rule" "unknown ensemble rule 'max' (accepted: min, mean, mean-std)" "$bin/evolve-critic" --run-id r --critic "$tmp/c.ckpt,$tmp/c.ckpt" --ensemble max --lcm-url "memq://"
echo '{"critic_ensemble": "median"}' > "$tmp/bad_ensemble.json"
expect_fail "critic ensemble rule from the config" "key 'critic_ensemble'" "$bin/evolve-critic" --run-id r --critic "$tmp/c.ckpt" --config "$tmp/bad_ensemble.json" --lcm-url "memq://"
expect_fail "critic ensemble of a critic and a policy" "evolve-critic: --critic" "$bin/evolve-critic" --run-id r --critic "$tmp/c.ckpt,$tmp/p.ckpt" --lcm-url "memq://"
head -c 40 /dev/urandom | od -An -tx1 | tr -d ' \n' > "$tmp/open.key"; chmod 644 "$tmp/open.key"
expect_fail "group-readable key" "open.key: readable by group or others (mode 0644)" env EVOLVE_AUTH_KEY_FILE="$tmp/open.key" "$bin/evolve-actor" --run-id r --lcm-url "udpm://239.255.76.99:7799?ttl=0"
printf 'short' > "$tmp/short.key"; chmod 600 "$tmp/short.key"
expect_fail "short key" "short.key: holds 5 bytes; a run key needs at least 32" env EVOLVE_AUTH_KEY_FILE="$tmp/short.key" "$bin/evolve-learner" --run-id r --policy "$tmp/p.ckpt" --lcm-url "udpm://239.255.76.99:7799?ttl=0"
"$evolve" keys --out "$tmp/keys_run" > /dev/null && [ "$(stat -c %a "$tmp/keys_run/run.key")" = 600 ] && [ "$(stat -c %a "$tmp/keys_run/keys/learner.sign.key")" = 600 ] \
  && [ -s "$tmp/keys_run/keys/coordinator.sign.pub" ] && [ "$(stat -c %a "$tmp/keys_run/keys/operator.sign.key")" = 600 ] && ok "evolve keys" || bad "evolve keys"
# evolve doctor: ready on this host; a key file others can read, a run directory that is
# not there and a receive buffer above the kernel's cap are each a FAIL naming the fix.
doctor_url="udpm://239.255.76.98:7797?ttl=0&recv_buf_size=8388608"
"$evolve" doctor --lcm-url "$doctor_url" --out "$tmp" > "$tmp/doc.txt" 2>&1 && grep -q "^PASS  EGL rendering" "$tmp/doc.txt" \
  && grep -q "^PASS  LCM / multicast  *20 of 20" "$tmp/doc.txt" && grep -q "^ready: 0 failed" "$tmp/doc.txt" && ok "doctor ready" || { bad "doctor ready"; cat "$tmp/doc.txt"; }
printf '%040d' 0 > "$tmp/open.key"; chmod 644 "$tmp/open.key"
EVOLVE_AUTH_KEY_FILE="$tmp/open.key" "$evolve" doctor --lcm-url "$doctor_url" --out "$tmp/no/such" > "$tmp/doc2.txt" 2>&1; rc=$?
[ "$rc" -eq 1 ] && grep -q "^FAIL  auth key.*open.key" "$tmp/doc2.txt" && grep -q "^FAIL  free disk.*cannot stat" "$tmp/doc2.txt" \
  && grep -q "^not ready: 2 failed" "$tmp/doc2.txt" && ok "doctor names what fails" || { bad "doctor fails: exit $rc"; cat "$tmp/doc2.txt"; }
"$evolve" doctor --lcm-url "udpm://239.255.76.98:7797?ttl=0&recv_buf_size=999999999" --out "$tmp" > "$tmp/doc3.txt" 2>&1
grep -q "^FAIL  recv_buf_size.*caps it at rmem_max" "$tmp/doc3.txt" && ok "doctor recv_buf_size above rmem_max" || { bad "doctor recv_buf_size"; cat "$tmp/doc3.txt"; }
# Every binary checks the CPU at start (before main): a missing feature is a message naming
# it and the option to rebuild with, exit 70, never SIGILL. The check's own test hook plays
# the CPU that lacks AVX2 (an x86-64-v3 build needs it).
for b in "$evolve" "$bin/evolve-learner" "$bin/evolve-critic"; do
  EVOLVE_CPU_PRETEND_MISSING=avx2 "$b" --help >"$tmp/out" 2>"$tmp/err"; rc=$?
  if [ "$rc" -eq 70 ] && grep -q "needs the CPU feature avx2" "$tmp/err" && grep -q "cmake -DEVOLVE_ARCH=x86-64" "$tmp/err"; then
    ok "cpu check $(basename "$b")"
  elif ! grep -q "EVOLVE_CPU_FEATURE(\"avx2\")" "$bin/../evolve_cpu_features.h"; then
    ok "cpu check $(basename "$b") (this build needs no avx2)"
  else
    bad "cpu check $(basename "$b"): exit $rc"; cat "$tmp/err"
  fi
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
