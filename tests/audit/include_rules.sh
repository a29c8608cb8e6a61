#!/usr/bin/env bash
# The layer rules of docs/architecture.md, checked on the sources: every quoted #include of a layer must
# resolve inside what that layer may depend on, and no hal or platform target may link a tools target.
#
#   core/      core/include (and its own folder)
#   platform/  platform/include, platform/<target>/include (and its own folder): neither core nor hal
#   hal/       hal/include, core/include, platform/include, platform/posix/include (and its own folder):
#              never tools/
#
# Usage: include_rules.sh SOURCE_ROOT            check the tree; exit 1 and list every violation
#        include_rules.sh --self-test            check that a tree with violations fails (and names them)
set -uo pipefail

check_tree() {
  local root="$1"
  local bad=0
  # layer | roots it may include from (relative to root; the including file's folder is always allowed)
  local -a layers=(
    "core|core/include"
    "platform|platform/include platform/posix/include platform/mps2_an500/include"
    "hal|hal/include core/include platform/include platform/posix/include"
  )
  for entry in "${layers[@]}"; do
    local layer="${entry%%|*}"
    local roots="${entry#*|}"
    [ -d "$root/$layer" ] || continue
    while IFS= read -r file; do
      while IFS= read -r inc; do
        local found=0
        [ -e "$(dirname "$file")/$inc" ] && found=1
        for r in $roots; do
          [ -e "$root/$r/$inc" ] && found=1
        done
        if [ $found -eq 0 ]; then
          echo "include_rules: $layer may not include \"$inc\" (${file#$root/})"
          bad=1
        fi
      done < <(sed -nE 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"([^"]+)".*/\1/p' "$file")
    done < <(find "$root/$layer" -type f \( -name '*.c' -o -name '*.cpp' -o -name '*.h' -o -name '*.hpp' \))
  done
  # No hal or platform target links a tools target (the tools' library targets).
  local tools_targets
  tools_targets=$(grep -rhoE 'add_library\((coop_[a-z0-9_]+)' "$root/tools" --include=CMakeLists.txt 2>/dev/null |
                  sed -E 's/add_library\(//' | sort -u)
  for t in $tools_targets; do
    local hits
    hits=$(grep -rlwE "$t" "$root/hal" "$root/platform" --include=CMakeLists.txt 2>/dev/null)
    if [ -n "$hits" ]; then
      echo "include_rules: tools target $t used by ${hits//$root\//}"
      bad=1
    fi
  done
  return $bad
}

if [ "${1:-}" = "--self-test" ]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  mkdir -p "$tmp/core/include/coop" "$tmp/hal/include/coop/hal" "$tmp/hal/src" "$tmp/platform/include/coop/platform" \
           "$tmp/platform/posix/src" "$tmp/tools/x" "$tmp/hal/include/coop/hal/sim"
  touch "$tmp/core/include/coop/ok.hpp" "$tmp/hal/include/coop/hal/port.hpp" "$tmp/platform/include/coop/platform/console.h"
  printf '#include "coop/ok.hpp"\n#include "coop/hal/port.hpp"\n' >"$tmp/core/include/coop/bad_core.hpp"
  printf '#include "coop/hal/port.hpp"\n#include "coop/ok.hpp"\n#include "writer.hpp"\n' >"$tmp/hal/src/bad_hal.cpp"
  touch "$tmp/tools/x/writer.hpp"
  printf '#include "coop/platform/console.h"\n#include "coop/ok.hpp"\n' >"$tmp/platform/posix/src/bad_platform.cpp"
  printf 'add_library(coop_writer STATIC w.cpp)\n' >"$tmp/tools/x/CMakeLists.txt"
  printf 'target_link_libraries(coop_hal PUBLIC coop_writer)\n' >"$tmp/hal/CMakeLists.txt"
  out=$(check_tree "$tmp")
  rc=$?
  echo "$out"
  expect=('core may not include "coop/hal/port.hpp"' 'hal may not include "writer.hpp"'
          'platform may not include "coop/ok.hpp"' 'tools target coop_writer used by hal/CMakeLists.txt')
  [ $rc -ne 0 ] || { echo "include_rules self-test: FAIL (the bad tree passed)"; exit 1; }
  for e in "${expect[@]}"; do
    grep -qF "$e" <<<"$out" || { echo "include_rules self-test: FAIL (not reported: $e)"; exit 1; }
  done
  [ "$(grep -c 'may not include' <<<"$out")" -eq 3 ] || { echo "include_rules self-test: FAIL (allowed includes reported)"; exit 1; }
  echo "include_rules self-test: PASS (every violation reported, allowed includes not)"
  exit 0
fi

root="${1:?usage: include_rules.sh SOURCE_ROOT | --self-test}"
if check_tree "$root"; then
  echo "include_rules: PASS (core, platform and hal include only what they may; no hal/platform target links tools)"
else
  exit 1
fi
