#!/usr/bin/env bash
# deploy/setup.sh refuses an option it does not know before it installs or builds anything:
# exit status 2 and a message naming the option and the accepted ones.
set -u
setup="$1"
out=$("$setup" --runtim 2>&1); rc=$?
[ "$rc" -eq 2 ] || { echo "FAIL: exit status $rc, want 2; output: $out"; exit 1; }
echo "$out" | grep -q "unknown option '--runtim' (accepted: --runtime, --no-build, or none)" ||
  { echo "FAIL: the message does not name the option and the accepted ones: $out"; exit 1; }
echo "$out" | grep -q "installing" && { echo "FAIL: it installed packages before refusing: $out"; exit 1; }
echo ok
