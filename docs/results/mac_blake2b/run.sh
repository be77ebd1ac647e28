#!/bin/bash
# Issue 15: the MAC change (HMAC-SHA256 -> keyed BLAKE2b), the build before (OLD=.../evolve)
# against this one, alternating, two rounds, nothing else running. Needs the main job's out/.
# Measured 2026-12-24: bench.log.
cd "$(dirname "$0")/../../.."
P=out/policy_object_1demo.ckpt; C=out/critic_object.ckpt
for round in 1 2; do
  for b in old new; do
    if [ $b = old ]; then E=${OLD:?set OLD to the evolve binary of the build before (HMAC-SHA256)}; else E=build/bin/evolve; fi
    echo "== $b round $round"
    $E bench ttt --policy $P --critic $C --tasks all --iterations 4 2>&1 | grep -E "rollouts in|actor  |learner  |critic  |ratio"
  done
done
for b in old new; do
  if [ $b = old ]; then E=${OLD:?set OLD to the evolve binary of the build before (HMAC-SHA256)}; else E=build/bin/evolve; fi
  echo "== auth $b"; $E bench auth 2>&1 | tail -5
done
