#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# `tofpilot sim serve` and `tofpilot avoid --lockstep` as two processes, on two DDS vendors:
# the flight's JSON summary must be byte-identical to `tofpilot sim run` of the same world and
# seed. Runs inside tools/netns-run (loopback only). Usage: sim_serve_avoid_test.sh <tofpilot>
set -euo pipefail
tofpilot="$1"
work="$(mktemp -d)"
avoid_pid=""
cleanup() {
  if [ -n "$avoid_pid" ]; then kill -INT "$avoid_pid" 2>/dev/null || true; wait "$avoid_pid" || true; fi
  rm -rf "$work"
}
trap cleanup EXIT
for pair in "fastdds cyclone" "cyclone fastdds"; do
  set -- $pair
  sim_dds="$1"; avoid_dds="$2"
  "$tofpilot" avoid --lockstep --dds "$avoid_dds" --steering off --flight-time 12 \
    2>"$work/avoid.err" &
  avoid_pid=$!
  # sim serve waits (bounded) for the avoidance participant to match.
  "$tofpilot" sim serve --world wall --duration 12 --seed 11 --dds "$sim_dds" --wait-peer 20 \
    --json >"$work/serve.json"
  kill -INT "$avoid_pid"; wait "$avoid_pid"; avoid_pid=""
  "$tofpilot" sim run --world wall --duration 12 --seed 11 --json >"$work/run.json"
  if ! cmp -s "$work/serve.json" "$work/run.json"; then
    echo "FAIL: sim on $sim_dds + avoid on $avoid_dds differs from the in-process run" >&2
    diff "$work/run.json" "$work/serve.json" >&2 || true
    exit 1
  fi
  grep -q "stopped after" "$work/avoid.err" || { echo "FAIL: avoid did not stop cleanly" >&2; cat "$work/avoid.err" >&2; exit 1; }
  echo "ok: sim on $sim_dds + avoid on $avoid_dds = in-process ($(wc -c <"$work/run.json") bytes of JSON)"
done
