#!/usr/bin/env bash
# Host vs board: the coop-board scenario run on the host (coop-board-host, the host compiler,
# glibc's libm) and on the board (coop-board under QEMU, arm-none-eabi-gcc, newlib's libm) must give the
# same torques and the same learned skill within a floating-point tolerance:
#   |host - board| <= ATOL + RTOL * max(|host|, |board|)   for every number of every trace and skill line
# Why not bit-identical: the board compiler contracts a*b+c into fused multiply-adds (VFMA.F64 of FPv5;
# GCC's default -ffp-contract=fast), the x86-64 host build has no FMA (baseline x86-64); newlib's and glibc's
# sin, cos, exp, log, atan2, acos differ in the last bits. The closed loop (plant, co-worker, controller)
# carries those 1e-16 differences along, stably. Tolerances and the measured difference: docs/porting.md.
#   compare_host_board.sh HOST_EXECUTABLE BOARD_OUTPUT
set -uo pipefail
host_exe="$1"; board_out="$2"
RTOL=${RTOL:-1e-6}
ATOL_TAU=${ATOL_TAU:-1e-6}    # torques [Nm]
ATOL_SKILL=${ATOL_SKILL:-1e-8}  # DMP weights [m, rad], poses, covariance coefficients
host_out=$(mktemp)
trap 'rm -f "$host_out"' EXIT
"$host_exe" >"$host_out" 2>&1 || { echo "compare_host_board.sh: FAIL: the host scenario failed"; tail -n 20 "$host_out"; exit 1; }
grep -q '^coop-board: PASS' "$board_out" || { echo "compare_host_board.sh: FAIL: the board run did not pass"; exit 1; }
awk -v rtol="$RTOL" -v atol_tau="$ATOL_TAU" -v atol_skill="$ATOL_SKILL" '
  function abs(v) { return v < 0 ? -v : v }
  function num(s) { return s ~ /^[-+]?[0-9.]+(e[-+]?[0-9]+)?$/ }
  FNR == 1 { file++ }
  !/^(trace|skill|phase) / { next }
  file == 1 { host[++nh] = $0; next }
  { board[++nb] = $0 }
  END {
    if (nh != nb) { printf "compare_host_board.sh: FAIL: %d host lines, %d board lines\n", nh, nb; exit 1 }
    bad = 0; worst_tau = 0; worst_skill = 0; worst_rel = 0; values = 0
    for (i = 1; i <= nh; i++) {
      n = split(host[i], h, " "); m = split(board[i], b, " ")
      if (n != m) { printf "line %d: field count differs\n  host  %s\n  board %s\n", i, host[i], board[i]; bad++; continue }
      atol = (h[1] == "trace") ? atol_tau : atol_skill
      for (k = 1; k <= n; k++) {
        if (num(h[k]) && num(b[k])) {
          if (h[1] == "trace" && k == 2) { if (h[k] != b[k]) { bad++; printf "line %d: tick differs\n", i } continue }
          d = abs(h[k] - b[k]); s = abs(h[k]) > abs(b[k]) ? abs(h[k]) : abs(b[k]); values++
          if (h[1] == "trace" && d > worst_tau) worst_tau = d
          if (h[1] == "skill" && d > worst_skill) worst_skill = d
          if (s > 1e-12 && d / s > worst_rel) worst_rel = d / s
          if (d > atol + rtol * s) { if (bad < 10) printf "line %d field %d: host %s board %s (diff %.3g)\n  %s\n", i, k, h[k], b[k], d, host[i]; bad++ }
        } else if (h[k] != b[k]) {
          if (bad < 10) printf "line %d field %d: \"%s\" vs \"%s\"\n", i, k, h[k], b[k]; bad++
        }
      }
    }
    printf "compare_host_board.sh: %d lines, %d numbers compared; largest difference: torques %.3g Nm, skill %.3g; largest relative %.3g (tolerance %g + %g |v| / skill %g + %g |v|)\n", nh, values, worst_tau, worst_skill, worst_rel, atol_tau, rtol, atol_skill, rtol
    if (bad) { printf "compare_host_board.sh: FAIL: %d differences beyond the tolerance\n", bad; exit 1 }
    print "compare_host_board.sh: PASS: the host and the board agree"
  }' "$host_out" "$board_out"
