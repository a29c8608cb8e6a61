#!/usr/bin/env bash
# Each program refuses a malformed or unknown option with exit code 2 and a message that names it, before it
# does anything. Usage: programs_refuse_bad_options.sh COOP_SIM FRI_ROBOT_SIM DRIVE_SIM
set -uo pipefail
coop_sim=$1 fri=$2 drives=$3
failures=0
expect_refused() {  # name-in-message command...
  local name=$1; shift
  local out rc
  out=$(timeout 20 "$@" 2>&1 < /dev/null); rc=$?
  if [ "$rc" -ne 2 ] || ! grep -q -- "$name" <<< "$out"; then
    echo "NOT REFUSED (exit $rc): $*"; echo "  $out" | head -3
    failures=$((failures + 1))
  else
    echo "refused: ${*:2} -> $(head -1 <<< "$out")"
  fi
}
expect_refused --seed "$coop_sim" --no-files --seed -1
expect_refused --repetitions "$coop_sim" --no-files --repetitions 8x
expect_refused --repetitions "$coop_sim" --no-files --repetitions 0
expect_refused --displacement "$coop_sim" --no-files --displacement 10cm
expect_refused --scenario "$coop_sim" --no-files --scenario
expect_refused --frobnicate "$coop_sim" --frobnicate
expect_refused --seconds "$fri" --seconds 0.5s
expect_refused --loss "$fri" --loss 1.5
expect_refused --port1 "$fri" --port1 70000
expect_refused --burst "$fri" --burst 100
expect_refused --frobnicate "$fri" --frobnicate
expect_refused --seconds "$drives" --serve ethercat-udp --seconds 0.5x
expect_refused --lost "$drives" --serve ethercat-udp --lost 10
expect_refused --frobnicate "$drives" --serve ethercat-udp --frobnicate
expect_refused --seconds "$drives" --latency can-fd --seconds -1
[ "$failures" -eq 0 ] && echo "all refused" || { echo "$failures not refused"; exit 1; }
