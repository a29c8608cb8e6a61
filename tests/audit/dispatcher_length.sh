#!/usr/bin/env bash
# Controller::tick stays a dispatcher (docs/controller.md): at most MAX lines from its signature to its closing
# brace in core/src/controller/controller.cpp. Usage: dispatcher_length.sh SOURCE_ROOT [MAX]
#        dispatcher_length.sh --self-test   (a 61-line function must be reported)
set -euo pipefail
count_lines() {  # file -> lines of the function that starts with "Status Controller::tick("
  awk '/^Status Controller::tick\(/ {on = 1} on {n++} on && /^}/ {print n; exit}' "$1"
}
check() {  # file max
  local n
  n=$(count_lines "$1")
  if [ -z "$n" ]; then echo "dispatcher_length: no Controller::tick in $1"; return 1; fi
  if [ "$n" -gt "$2" ]; then echo "dispatcher_length: Controller::tick is $n lines (at most $2): $1"; return 1; fi
  echo "dispatcher_length: Controller::tick is $n lines (at most $2)"
}
if [ "${1:-}" = --self-test ]; then
  tmp=$(mktemp)
  trap 'rm -f "$tmp"' EXIT
  { echo "Status Controller::tick(const ControllerInput& in, ControllerOutput& out) noexcept {"
    for i in $(seq 59); do echo "  step_$i();"; done
    echo "}"; } > "$tmp"
  if check "$tmp" 60 > /dev/null; then echo "dispatcher_length self-test: a 61-line tick was not reported"; exit 1; fi
  { echo "Status Controller::tick() noexcept {"; echo "  return Status::kOk;"; echo "}"; } > "$tmp"
  check "$tmp" 60 > /dev/null || { echo "dispatcher_length self-test: a 3-line tick was reported"; exit 1; }
  echo "dispatcher_length self-test: ok"
  exit 0
fi
check "$1/core/src/controller/controller.cpp" "${2:-60}"
