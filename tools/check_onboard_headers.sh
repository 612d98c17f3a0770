#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Every file compiled for the drone may include only the standard headers listed in
# tools/onboard_allowed_headers.txt (the drone-side code must stay heap-, I/O- and
# exception-free), and must itself be drone-side code (under onboard/ or protocol/: a header of
# host code reached through an include path fails too). "Compiled for the drone" comes from the
# build: the sources of every target marked tofpilot_drone_code() (build/drone_code.txt), and
# every project header they include as the compiler resolves them (`-MM`, with each target's
# include directories and definitions; a header it cannot find is an error).
# Usage: tools/check_onboard_headers.sh <build>/drone_code.txt [c++ compiler]
#   TOFPILOT_DRONE_DIRS  the folders drone-side code lives in (default "onboard protocol")
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
list="${1:?usage: tools/check_onboard_headers.sh <build>/drone_code.txt [c++ compiler]}"
cxx="${2:-c++}"
[ -r "$list" ] || { echo "check_onboard_headers: cannot read $list" >&2; exit 2; }
allowed="$(grep -v '^#' "$root/tools/onboard_allowed_headers.txt" | grep -v '^$')"
read -ra drone_dirs <<<"${TOFPILOT_DRONE_DIRS:-onboard protocol}"

declare -A files=() targets=()
while IFS='|' read -r target src incs defs; do
  [ -n "$target" ] || continue
  targets[$target]=1
  args=()
  IFS=';' read -ra dirs <<<"$incs"
  for d in "${dirs[@]}"; do [ -n "$d" ] && args+=("-I$d"); done
  IFS=';' read -ra ds <<<"$defs"
  for d in "${ds[@]}"; do [ -n "$d" ] && args+=("-D$d"); done
  # -MM lists the source and the non-system headers it pulls in, transitively.
  if ! deps="$("$cxx" -std=c++20 -MM "${args[@]}" "$src")"; then
    echo "check_onboard_headers: $cxx -MM failed on $src ($target)" >&2
    exit 2
  fi
  deps="${deps#*:}"
  for f in ${deps//\\/}; do
    f="$(realpath -m "$f")"
    case "$f" in "$root"/*) files[$f]=1 ;; esac
  done
done <"$list"

# The drone targets themselves must be there: an empty list would pass anything.
for t in tofpilot_onboard tofpilot_protocol tofpilot_crazyflie_app_check; do
  [ -n "${targets[$t]:-}" ] || { echo "check_onboard_headers: $list lacks $t" >&2; exit 2; }
done

[ "${#files[@]}" -gt 0 ] || { echo "check_onboard_headers: no file of this tree in $list" >&2; exit 2; }
bad=0
for f in "${!files[@]}"; do
  inside=0
  for d in "${drone_dirs[@]}"; do
    case "$f" in "$root/$d"/*) inside=1 ;; esac
  done
  if [ "$inside" -eq 0 ]; then
    echo "check_onboard_headers: ${f#"$root"/} is compiled for the drone but is not drone-side" \
         "code (${drone_dirs[*]})" >&2
    bad=1
  fi
  while IFS= read -r line; do
    header="$(sed -E 's/.*#\s*include\s*<([^>]+)>.*/\1/' <<<"$line")"
    if ! grep -qxF "$header" <<<"$allowed"; then
      echo "check_onboard_headers: ${f#"$root"/}:${line%%:*} includes <$header>," \
           "not in tools/onboard_allowed_headers.txt" >&2
      bad=1
    fi
  done < <(grep -nE '^\s*#\s*include\s*<' "$f" || true)
done
[ "$bad" -eq 0 ] || exit 1
echo "check_onboard_headers: ok (${#files[@]} files of ${#targets[@]} drone targets)"
