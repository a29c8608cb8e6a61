#!/usr/bin/env bash
# Runs a board image under QEMU (mps2-an500, semihosting) and checks how it ended.
#   run_qemu.sh QEMU IMAGE [--expect-exit N|nonzero] [--expect-output REGEX] [--timeout SECONDS]
# Without --expect-*, passes when the image exits 0. The image's output is shown as it runs.
set -uo pipefail
qemu="$1"; image="$2"; shift 2
expect_exit=0; expect_output=""; limit=60
while [ $# -gt 0 ]; do
  case "$1" in
    --expect-exit) expect_exit="$2"; shift 2 ;;
    --expect-output) expect_output="$2"; shift 2 ;;
    --timeout) limit="$2"; shift 2 ;;
    *) echo "run_qemu.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
out=$(mktemp)
trap 'rm -f "$out"' EXIT
echo "run_qemu.sh: $qemu -M mps2-an500 -nographic -semihosting -kernel $image"
timeout --kill-after=5 "$limit" "$qemu" -M mps2-an500 -nographic -monitor none -serial none -semihosting \
  -kernel "$image" </dev/null 2>&1 | tee "$out"
rc=${PIPESTATUS[0]}
if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then
  echo "run_qemu.sh: FAIL: no exit within ${limit} s (timeout)"
  exit 1
fi
ok=1
if [ "$expect_exit" = nonzero ]; then
  [ "$rc" -ne 0 ] || { echo "run_qemu.sh: FAIL: expected a non-zero exit code, got 0"; ok=0; }
elif [ "$rc" -ne "$expect_exit" ]; then
  echo "run_qemu.sh: FAIL: exit code $rc, expected $expect_exit"; ok=0
fi
if [ -n "$expect_output" ] && ! grep -Eq "$expect_output" "$out"; then
  echo "run_qemu.sh: FAIL: output does not match /$expect_output/"; ok=0
fi
[ $ok -eq 1 ] && echo "run_qemu.sh: PASS (exit code $rc)"
[ $ok -eq 1 ]
