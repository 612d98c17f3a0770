#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The layout checks can fail: tools/check-link-graph refuses an allow-list that lacks a link the
# build has, one that forbids a component edge or path the build has, and one with a stale
# allowance; tools/check_onboard_headers.sh refuses a drone-side file that includes a heap-using
# header or a header of host code, and passes a clean one.
# Usage: tests/layout_checks_test.sh <c++ compiler>
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cxx="${1:-c++}"
mkdir -p "$root/.cache"
work="$(mktemp -d "$root/.cache/layout_checks.XXXXXX")"  # inside the tree: the header check reads only its files
trap 'rm -rf "$work"' EXIT
fail() { echo "layout_checks_test: $*" >&2; exit 1; }
expect_exit() {  # <code> <command...>
  local want="$1"; shift
  set +e; "$@" >"$work/out" 2>&1; local got=$?; set -e
  [ "$got" -eq "$want" ] || { cat "$work/out" >&2; fail "'$*' exited $got, expected $want"; }
}

# 1. The real list passes.
expect_exit 0 "$root/tools/check-link-graph"
# 2. A list without the simulator's link to the world: the build has it, so the check fails.
sed -E 's/^(tofpilot_sim: .*) tofpilot_world(.*)$/\1\2/' "$root/tools/link_graph.txt" >"$work/no_world.txt"
! cmp -s "$work/no_world.txt" "$root/tools/link_graph.txt" || fail "the edit did not apply"
expect_exit 1 "$root/tools/check-link-graph" --list "$work/no_world.txt"
# 3. A list that forbids sim -> world: the build has that component edge. And ground -> onboard:
#    no direct edge, but ground reaches onboard through avoid (a path is enough).
{ cat "$root/tools/link_graph.txt"; echo "sim -> world"; } >"$work/forbid.txt"
expect_exit 1 "$root/tools/check-link-graph" --list "$work/forbid.txt"
{ cat "$root/tools/link_graph.txt"; echo "ground -> onboard"; } >"$work/forbid_path.txt"
expect_exit 1 "$root/tools/check-link-graph" --list "$work/forbid_path.txt"
# 4. A list allowing a link the build does not have: stale, refused.
sed -E 's/^(tofpilot_svg: .*)$/\1 tofpilot_idl/' "$root/tools/link_graph.txt" >"$work/stale.txt"
! cmp -s "$work/stale.txt" "$root/tools/link_graph.txt" || fail "the edit did not apply"
expect_exit 1 "$root/tools/check-link-graph" --list "$work/stale.txt"
# 5. A list the check cannot read is a setup error (2), not a violation.
{ cat "$root/tools/link_graph.txt"; echo "[nonsense]"; echo "x: y"; } >"$work/broken.txt"
expect_exit 2 "$root/tools/check-link-graph" --list "$work/broken.txt"

# 6. A drone-side source that includes <vector> fails the header check; the same without passes
#    (the scratch folder counts as drone-side code for these cases).
mkdir -p "$work/drone"
printf '#include <cstdint>\n#include <vector>\nint f() { return 1; }\n' >"$work/drone/bad.cpp"
printf '#include <cstdint>\nint g() { return 2; }\n' >"$work/drone/good.cpp"
for t in tofpilot_onboard tofpilot_protocol tofpilot_crazyflie_app_check; do
  echo "$t|$work/drone/good.cpp|$work/drone|" >>"$work/good.txt"
done
cp "$work/good.txt" "$work/bad.txt"
echo "tofpilot_protocol|$work/drone/bad.cpp|$work/drone|" >>"$work/bad.txt"
export TOFPILOT_DRONE_DIRS="${work#"$root"/}/drone onboard protocol"
expect_exit 0 "$root/tools/check_onboard_headers.sh" "$work/good.txt" "$cxx"
expect_exit 1 "$root/tools/check_onboard_headers.sh" "$work/bad.txt" "$cxx"
# A drone-side source reaching a host header through its include path fails too, although
# that header includes nothing forbidden.
printf '#include "tofpilot/host/exit_codes.hpp"\nint h() { return tofpilot::host::kExitOk; }\n' \
  >"$work/drone/host.cpp"
cp "$work/good.txt" "$work/host.txt"
echo "tofpilot_onboard|$work/drone/host.cpp|$work/drone;$root/host/include|" >>"$work/host.txt"
expect_exit 1 "$root/tools/check_onboard_headers.sh" "$work/host.txt" "$cxx"
# An empty list must not pass.
: >"$work/empty.txt"
expect_exit 2 "$root/tools/check_onboard_headers.sh" "$work/empty.txt" "$cxx"
echo "layout_checks_test: ok"
