#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# The recorder under a swarm: 100 drones x (15 Hz depth + 100 Hz state + 15 Hz commands) for
# 60 s from Fast DDS into `tofpilot record` on Cyclone; every sample counted on both sides
# (`tofpilot bench record` exits 1 if one is missing). Runs inside tools/netns-run; stops by
# itself (bounded by --duration and the bench's own timeouts).
# Usage: record_load_test.sh <tofpilot> [drones] [seconds]
set -eu
tofpilot="$1"
drones="${2:-100}"
seconds="${3:-60}"
out="$("$tofpilot" bench record --drones "$drones" --duration "$seconds" --no-baseline --domain 91)" || {
  echo "$out"
  echo "FAIL: bench record exited $?"
  exit 1
}
echo "$out"
last="$(echo "$out" | tail -n 1)"
case "$last" in
  "record: samples/s="*" lost=0 cpu%="*" MB/s="*) ;;
  *) echo "FAIL: unexpected last line: $last"; exit 1 ;;
esac
expected=$((drones * seconds * 130))  # 15 + 100 + 15 samples per drone-second
for topic in depth state command; do
  echo "$out" | grep -q "tofpilot/$topic .* lost 0" || { echo "FAIL: tofpilot/$topic lost samples"; exit 1; }
done
total="$(echo "$out" | awk '/recorded/ {s += $6} END {print s}')"
[ "$total" -eq "$expected" ] || { echo "FAIL: $total samples recorded, expected $expected"; exit 1; }
echo "PASS: $total samples, none lost"
