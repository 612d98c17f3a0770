#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Network safety: in the default scope (--network localhost) no tofpilot participant listens
# beyond loopback. Starts every kind of participant the project has (sim serve lockstep and
# paced, sim serve --crtp-udp with the bridge, avoid, ground monitor, record, replay, topic
# echo/pub/hz/list, demo and its children, secured ones) on one vendor, lists every socket of every one of
# them with `ss` inside this namespace, and fails on any local address that is not 127.0.0.1
# (regression: Cyclone bound 0.0.0.0:7410/7411), on a process with no socket at all (so the
# list is real), and on any multicast group joined. Runs inside tools/netns-run (loopback only).
# Usage: loopback_sockets_test.sh <tofpilot> <fastdds|cyclone> <dataset record folder>
set -euo pipefail
tofpilot="$1"
vendor="$2"
record="$3"
work="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "FAIL ($vendor): $*" >&2; exit 1; }

dds=(--dds "$vendor" --domain 3)
start() {  # start <name> <args...>: in the background, output to $work/<name>.log
  local name="$1"; shift
  "$tofpilot" "$@" >"$work/$name.log" 2>&1 &
  pids+=($!)
  names[$!]="$name"
}
declare -A names

"$tofpilot" import-dataset "$record" -o "$work/flight.mcap" >/dev/null 2>&1 ||
  fail "import-dataset failed"
printf 'drones:\n  - {id: 9, uri: udp://127.0.0.1:19950}\n' >"$work/cf.yaml"

start serve-paced sim serve --world wall --rate 1 --duration 600 --no-takeoff "${dds[@]}"
start serve-lockstep sim serve --world wall --wait-peer 600 --dds "$vendor" --domain 4
start serve-crtp sim serve --world wall --crtp-udp 19950 --duration 600 --no-takeoff "${dds[@]}"
start bridge bridge --config "$work/cf.yaml" --toc-cache "$work/toc" "${dds[@]}"
start avoid avoid "${dds[@]}"
start monitor ground monitor --interval 10 "${dds[@]}"
start record record -o "$work/rec.mcap" --duration 600 "${dds[@]}"
start replay replay "$work/flight.mcap" --loop --wait 0 "${dds[@]}"
start echo topic echo tofpilot/state --timeout 600 "${dds[@]}"
start pub topic pub tofpilot/link '{quality_pct: 80}' --rate 2 --times 1200 "${dds[@]}"
start hz topic hz tofpilot/state --duration 600 "${dds[@]}"
start list topic list --wait 600 "${dds[@]}"
# Secured participants (DDS Security adds no socket of its own: checked like the rest).
"$tofpilot" security init "$work/ks" --dds "$vendor" >/dev/null
"$tofpilot" security identity "$work/ks" sim --role drone >/dev/null
"$tofpilot" security identity "$work/ks" mon --role monitor >/dev/null
start secure-serve sim serve --world wall --rate 1 --duration 600 --no-takeoff --dds "$vendor" \
  --domain 6 --security "$work/ks" --identity sim
start secure-echo topic echo tofpilot/state --timeout 600 --dds "$vendor" --domain 6 \
  --security "$work/ks" --identity mon
# The demo last: its children are found through it (pids[-1]).
start demo demo --world wall --drones 1 --realtime --duration 600 --dds "$vendor" --domain 5 \
  --out "$work/demo"

# Every participant (the demo's three children, not the demo itself, which only starts them)
# holds a socket: bounded wait, 180 s of wall clock (15 processes starting at once under the
# sanitizers are slow); they all live longer than that and are killed at the end. One `ss` per
# round: a round per participant took minutes on a loaded machine and ran into ctest's timeout
# instead of naming what was missing.
all_pids() {
  local p
  for p in "${pids[@]}"; do echo "$p"; done
  pgrep -P "${pids[-1]}" || true
}
participant_pids() { all_pids | grep -vx "${pids[-1]}"; }
deadline=$((SECONDS + 180))
while :; do
  ss -uatnp -H >"$work/ss_wait.txt"
  missing=""
  for p in $(participant_pids); do
    grep -q "pid=$p," "$work/ss_wait.txt" || missing="$missing $p(${names[$p]:-demo child})"
  done
  children=$(pgrep -P "${pids[-1]}" | wc -l || true)
  [ -z "$missing" ] && [ "$children" -eq 3 ] && break
  [ "$SECONDS" -ge "$deadline" ] && break
  sleep 0.2
done
[ -z "$missing" ] || fail "no socket after 180 s for pid(s)$missing"
for p in "${pids[@]}"; do
  kill -0 "$p" 2>/dev/null || { cat "$work/${names[$p]}.log" >&2; fail "${names[$p]} exited early"; }
done
[ "$children" -eq 3 ] || fail "the demo has $children children, expected 3"

# Every socket of every one of them: the local address must be loopback.
ss -uatnp -H >"$work/ss.txt"
count=0
bad=""
for p in $(all_pids); do
  while read -r line; do
    count=$((count + 1))
    local_address=$(echo "$line" | awk '{print $(NF-2)}')
    case "$local_address" in
      127.0.0.1:*|\[::1\]:*) ;;
      *) bad="$bad"$'\n'"$line" ;;
    esac
  done < <(grep "pid=$p," "$work/ss.txt")
done
[ -z "$bad" ] || fail "sockets beyond loopback:$bad"
# No multicast group beyond the all-hosts group every interface is in.
groups=$(ip -4 maddr show dev lo | awk '/inet /{print $2}' | grep -v '^224\.0\.0\.1$' || true)
[ -z "$groups" ] || fail "multicast groups joined on lo: $groups"
echo "ok: $vendor: $count sockets of $(participant_pids | wc -l) participants, all on 127.0.0.1"
