#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# More participants on one host than the old 32 loopback slots (regression: the 33rd and 34th
# silently received nothing): one publisher and 39 `topic echo` processes, the two vendors
# alternating, on one domain in the default localhost scope. Every echo must receive the sample
# and exit 0. Bounded: each echo gives up after 60 s. Runs inside tools/netns-run.
# Usage: many_participants_test.sh <tofpilot> [echo count]
set -euo pipefail
tofpilot="$1"
count="${2:-39}"
work="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$tofpilot" topic pub tofpilot/link '{drone_id: 4, quality_pct: 80}' --rate 2 --times 140 \
  --wait-matching 0 --domain 9 >"$work/pub.log" 2>&1 &
pub=$!
pids+=($pub)
echoes=()
for i in $(seq 1 "$count"); do
  vendor=fastdds
  [ $((i % 2)) -eq 0 ] && vendor=cyclone
  "$tofpilot" topic echo tofpilot/link --once --json --timeout 60 --dds "$vendor" --domain 9 \
    >"$work/echo$i.json" 2>"$work/echo$i.err" &
  echoes+=($!)
  pids+=($!)
done
failed=0
for i in $(seq 1 "$count"); do
  rc=0
  wait "${echoes[$((i - 1))]}" || rc=$?
  if [ "$rc" -ne 0 ]; then
    echo "echo $i exited $rc: $(tail -1 "$work/echo$i.err")" >&2
    failed=$((failed + 1))
  elif ! grep -q '"quality_pct":80' "$work/echo$i.json"; then
    echo "echo $i received something else: $(cat "$work/echo$i.json")" >&2
    failed=$((failed + 1))
  fi
done
[ "$failed" -eq 0 ] || fail "$failed of $count participants received nothing"
echo "ok: all $count echoes (and the publisher: $((count + 1)) participants) met on loopback"
