#!/usr/bin/env bash
# Runs the coop-board image twice under QEMU with -icount shift=0,sleep=off (deterministic: virtual time
# advances 1 ns per executed instruction, so the SysTick counts the image reads are instruction counts) and
# checks the points below. sleep=off matters: with QEMU's default sleep=on, virtual time also advances with
# the host's real time while the guest waits in WFI, and that warp can land while the next tick already
# runs: one tick then reads a whole period (1M instructions) too long, at a different tick in every run
# (seen: tick 3684 in one run, 13574 in another). sleep=off jumps straight to the next timer deadline.
#  - both runs end with exit code 0 and "coop-board: PASS" (the image checks its worst ticks against the
#    budgets of the board's profile, no overrun of the 1 ms period, the stack guard band, the skill store),
#  - the timing lines (median, worst, worst position per class, the checksum of every tick's count) are
#    identical between the runs.
#   check_timing.sh QEMU IMAGE OUTDIR     (writes OUTDIR/run1.txt and run2.txt for the other tests)
set -uo pipefail
qemu="$1"; image="$2"; outdir="$3"
mkdir -p "$outdir"
limit=600
for run in 1 2; do
  out="$outdir/run$run.txt"
  echo "check_timing.sh: run $run: $qemu -M mps2-an500 -nographic -semihosting -icount shift=0,sleep=off -kernel $image"
  start=$(date +%s)
  timeout --kill-after=5 "$limit" "$qemu" -M mps2-an500 -nographic -monitor none -serial none -semihosting \
    -icount shift=0,sleep=off -kernel "$image" </dev/null >"$out" 2>&1
  rc=$?
  echo "check_timing.sh: run $run ended with exit code $rc after $(( $(date +%s) - start )) s"
  grep -E '^(phase|timing|memory|coop-board)' "$out"
  if [ "$rc" -ne 0 ] || ! grep -q '^coop-board: PASS' "$out"; then
    echo "check_timing.sh: FAIL: run $run did not pass (exit code $rc); its last lines:"
    tail -n 20 "$out"
    exit 1
  fi
done
if ! diff <(grep '^timing' "$outdir/run1.txt") <(grep '^timing' "$outdir/run2.txt"); then
  echo "check_timing.sh: FAIL: the instruction counts differ between two runs"
  exit 1
fi
if ! diff -q <(grep -E '^(trace|skill)' "$outdir/run1.txt") <(grep -E '^(trace|skill)' "$outdir/run2.txt") >/dev/null; then
  echo "check_timing.sh: FAIL: the torques or the learned skill differ between two runs"
  exit 1
fi
echo "check_timing.sh: PASS: two runs, identical instruction counts (checksum $(grep '^timing checksum' "$outdir/run1.txt" | cut -d' ' -f3)), worst ticks within budget"
