#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# `tofpilot bench bridge` runs end to end (emulated Crazyflie over UDP, the bridge's client, DDS,
# the DDS-alone baseline) and prints its summary line; it exits 1 if a frame was lost. A smoke
# test: small and bounded; the figures are not judged here.
set -euo pipefail
out="$("$1" bench bridge --frames 200 --dds "${2:-fastdds}")"
echo "$out"
last="$(tail -n 1 <<<"$out")"
[[ "$last" =~ ^bridge:\ us\ per\ packet=[0-9.]+\ added\ latency\ p99\ us=[0-9]+$ ]] ||
  { echo "FAIL: unexpected last line: $last"; exit 1; }
grep -q "frames reassembled 200, lost 0, bad chunks 0" <<<"$out" ||
  { echo "FAIL: frames lost or bad"; exit 1; }
echo "ok"
