#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Fails if onboard/include or onboard/src includes a standard header that is not in
# tools/onboard_allowed_headers.txt (the core must stay heap-, I/O- and exception-free).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
allowed="$(grep -v '^#' "$root/tools/onboard_allowed_headers.txt" | grep -v '^$')"
bad=0
while IFS= read -r line; do
  file="${line%%:*}"
  header="$(sed -E 's/.*#include <([^>]+)>.*/\1/' <<<"$line")"
  if ! grep -qxF "$header" <<<"$allowed"; then
    echo "check_onboard_headers: $file includes <$header>, not in tools/onboard_allowed_headers.txt" >&2
    bad=1
  fi
done < <(grep -rnE '^\s*#\s*include\s*<' "$root/onboard/include" "$root/onboard/src" || true)
if [ "$bad" -ne 0 ]; then exit 1; fi
echo "check_onboard_headers: ok"
