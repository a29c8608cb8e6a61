#!/usr/bin/env bash
# A scripted session of coop-run against fri-robot-sim (TRANSPORT fri) or coop-cia402-drive-sim over the
# EtherCAT-style UDP carrier (TRANSPORT cia402-ethercat) or as 14 factory-default drives on two CAN FD buses
# carried over UDP, configured by coop-run by SDO from tools/coop-run/drives/cia402-cst-can-fd.json (TRANSPORT
# cia402-can-factory), as separate processes over the loopback in real time,
# compared with coop-sim's in-process run of the same scenario (docs/deployment-config.md, "Scripted sessions"):
# the person of the scenario guides the plate on the simulator's plant, the simulator's operator drives coop-run
# through its control socket: demonstration, encoding, two repetitions, save, quit; coop-run restarted with the
# saved skill (--skill) and save_skill_after_repetition, one more repetition (saved by coop-run itself), quit.
# Then coop-sim runs the scenario with three repetitions in its own process over the same far side (the emulated
# KRC, or the simulated drives; lock step), and compare_with_coop_sim checks coop-run's logs and the person's
# measurements against it.
#   coop_run_session_end_to_end.sh TRANSPORT SIMULATOR COOP_RUN COOP_SIM COMPARE [SOURCE_DIR]
set -uo pipefail
transport="$1"; sim="$2"; run="$3"; coop_sim="$4"; compare="$5"; src="${6:-}"
name="coop_run_session_end_to_end ($transport)"
# the logs on a memory file system where there is one: coop-run writes a row per cycle, and a disk's write-back
# stalls are not what this test measures
if [ -d /dev/shm ] && [ -w /dev/shm ]; then dir=$(mktemp -d -p /dev/shm); else dir=$(mktemp -d); fi
sim_pid=
trap '[ -n "$sim_pid" ] && kill $sim_pid 2>/dev/null; rm -rf "$dir"' EXIT
p1=$(( 43000 + ($$ % 500) * 2 )); p2=$(( p1 + 1 ))
fail() { echo "$name: FAIL: $*"; for f in "$dir"/*.log; do echo "--- $f"; tail -n 30 "$f"; done; exit 1; }
mkdir -m 700 "$dir/sock"
case "$transport" in
  fri)
    endpoints='"fri": {"arms": [{"local_address": "127.0.0.1", "local_port": '$p1', "krc_address": "127.0.0.1"},
                       {"local_address": "127.0.0.1", "local_port": '$p2', "krc_address": "127.0.0.1"}]}'
    sim_transport=fri ;;
  cia402-ethercat)
    endpoints='"ethercat": {"carrier": "udp", "local_port": '$p2', "peer_port": '$p1'}'
    sim_transport=ethercat-udp ;;
  cia402-can-factory)
    # one UDP port per bus: the drives on p1, p1 + 1, coop-run on p3, p3 + 1
    p3=$(( p1 + 1000 ))
    endpoints='"can": {"carrier": "udp", "udp_local_port": '$p3', "udp_peer_port": '$p1', "fd": true,
                "drive_description": "'$src'/tools/coop-run/drives/cia402-cst-can-fd.json"}'
    sim_transport=can-fd ;;
  *) echo "$name: unknown transport"; exit 2 ;;
esac
run_transport="$transport"; [ "$transport" = cia402-can-factory ] && run_transport=cia402-can
cat > "$dir/cfg1.json" <<JSON
{"transport": "$run_transport", $endpoints,
 "controller": {"stiffness_mode": "force"},
 "log_dir": "$dir/runs"}
JSON
# the restart saves the skill by itself after each learned repetition (the session's last step has no save)
sed 's/"log_dir"/"save_skill_after_repetition": true, "log_dir"/' "$dir/cfg1.json" > "$dir/cfg2.json"
# the scenario: coop-sim's defaults on the model plant (the simulators' plant), three repetitions, no displacement;
# coop-sim runs it over the same far side: the KRC's joint impedance is part of the arm's dynamics (on this plant
# it makes a repetition 0.45 s shorter than the plant driven directly), and the comparison is of the processes
cat > "$dir/scenario.json" <<JSON
{"plant": "model", "transport": "$sim_transport", "repetitions": 3, "displacement_y_m": 0, "sloppy_check": false,
 "output_dir": "$dir/coop-sim"}
JSON
steps="demonstrate,repeat:2,save,quit,repeat:1,quit"

# One attempt: the emulator with the person and the operator, coop-run twice (the second loads the skill).
attempt() {
  rm -rf "$dir/runs" "$dir/skill.coop" "$dir/report.json" "$dir"/run[12].log "$dir/sim.log"; mkdir -p "$dir/runs"
  rc_run=(); rc_run[1]=1; rc_run[2]=1  # a coop-run that never started has not succeeded
  local session=(--scenario "$dir/scenario.json" --session "$steps" --control-socket "$dir/sock/c.sock"
                 --session-report "$dir/report.json")
  if [ "$transport" = fri ]; then
    "$sim" --remote 127.0.0.1 --port1 $p1 --port2 $p2 --seconds 240 --auto-start "${session[@]}" > "$dir/sim.log" 2>&1 &
  elif [ "$transport" = cia402-can-factory ]; then
    "$sim" --serve can-udp --fd --factory --port $p1 --peer $p3 --seconds 240 "${session[@]}" > "$dir/sim.log" 2>&1 &
  else
    "$sim" --serve ethercat-udp --port $p1 --peer $p2 --seconds 240 "${session[@]}" > "$dir/sim.log" 2>&1 &
  fi
  sim_pid=$!
  sleep 0.3
  for n in 1 2; do
    timeout 120 "$run" --config "$dir/cfg$n.json" --skill "$dir/skill.coop" --control-socket "$dir/sock/c.sock" \
      --allow-non-rt --seconds 110 < /dev/null > "$dir/run$n.log" 2>&1 &
    local run_pid=$!
    # coop-run ends on the operator's quit; when the session failed, the emulator ends and coop-run is stopped
    while kill -0 $run_pid 2>/dev/null; do
      kill -0 $sim_pid 2>/dev/null || { sleep 3; kill -TERM $run_pid 2>/dev/null; }
      sleep 0.2
    done
    wait $run_pid; rc_run[$n]=$?
    kill -0 $sim_pid 2>/dev/null || break
  done
  wait $sim_pid; rc_sim=$?; sim_pid=
}
# Both sides stand for real-time controllers. A run in which the emulated KRC missed its own 1 ms deadlines more
# than 20 times or woke up more than 2 ms late once (FRI, coop_run_end_to_end.sh), in which the drive simulator
# served two frames more than 3 ms apart (CiA 402: the master sends one every 1 ms; the simulator counts the gaps
# that began with the drives started, not the pause between two coop-run processes), or in which a cycle of
# coop-run's loop came more than 2 ms late (ticks.csv lateness_us: a paced loop's wake-up, or a port-paced loop's
# start after the previous one) within the 50 cycles before the link faulted, or while it commanded the arms in an
# attempt that disagrees, was not a real-time run.
# true when the awk program (exit 0: found) finds it in one of coop-run's ticks.csv ($18 lateness_us, $19 and $20
# the arms' links)
in_coop_run_ticks() {
  local t
  for t in "$dir"/runs/coop-run-*/ticks.csv; do awk -F, "$1" "$t" && return 0; done
  return 1
}
coop_run_stalled_before_fault() {
  in_coop_run_ticks 'NR > 1 { late[NR] = $18 }
                     NR > 1 && !f && ($19 == "fault" || $20 == "fault") { f = NR }
                     END { if (!f) exit 1; for (i = f - 50; i <= f; i++) if ((i in late) && late[i] > 2000) exit 0; exit 1 }'
}
far_side_stalled() {
  if [ "$transport" = fri ]; then
    local line n late
    line=$(grep 'overruns, max tick lateness' "$dir/sim.log" | tail -n 1)
    n=$(sed -n 's/.* \([0-9]*\) overruns,.*/\1/p' <<<"$line")
    late=$(sed -n 's/.*max tick lateness \([0-9.]*\) ms.*/\1/p' <<<"$line")
    { [ "${n:-0}" -gt 20 ] || awk -v l="${late:-0}" 'BEGIN { exit !(l > 2.0) }'; } && return 0
  else
    local gap
    gap=$(sed -n 's/.*largest gap between two \([0-9.]*\) ms.*/\1/p' "$dir/sim.log")
    awk -v g="${gap:-0}" 'BEGIN { exit !(g > 3.0) }' && return 0
  fi
  return 1
}
# a faulted attempt: the far side, or coop-run in the 50 cycles before the fault
machine_stalled() { far_side_stalled || coop_run_stalled_before_fault; }
# an attempt that disagrees: the far side, or coop-run in any cycle in which it commanded the arms (the comparison
# covers every repetition from its start to the dwell's end)
machine_stalled_while_commanding() {
  far_side_stalled ||
    in_coop_run_ticks 'NR > 1 && ($19 == "commanding" || $19 == "offline") && $18 > 2000 { found = 1 } END { exit !found }'
}
stall_numbers() {
  if [ "$transport" = fri ]; then grep -m1 'max tick lateness' "$dir/sim.log"; else grep -m1 'largest gap' "$dir/sim.log"; fi
  grep -h '^coop-run: [0-9]* cycles' "$dir"/run*.log | sed 's/; logs in .*//'
  local t
  for t in "$dir"/runs/coop-run-*/ticks.csv; do
    awk -F, 'NR > 1 && $18 > m { m = $18 } END { printf "coop-run latest cycle start %.1f ms late\n", m / 1000 }' "$t"
  done
}
# an attempt lost the link when the session failed on a faulted controller (the link's safe state) or on a command
# refused while an arm did not command (coop-run's answer names the arms' links)
session_faulted() {
  grep -q 'session: FAILED.*faulted' "$dir/sim.log" ||
    grep -Eq 'session: FAILED.*arms ([a-z]+/(monitoring|offline|fault)|(monitoring|offline|fault)/[a-z]+)\)' "$dir/sim.log"
}
# What does not depend on the machine's timing: a failure here fails the test at once.
check_session() {
  grep 'session:' "$dir/sim.log"
  [ "$rc_sim" -eq 0 ] || fail "the session failed (the simulator's exit code $rc_sim)"
  [ "${rc_run[1]}" -eq 0 ] && [ "${rc_run[2]}" -eq 0 ] || fail "coop-run exited with ${rc_run[1]}, ${rc_run[2]}"
  grep -q "skill $dir/skill.coop loaded (2 repetitions learned)" "$dir/run2.log" || fail "the restart did not load the saved skill"
  if [ "$transport" = cia402-can-factory ]; then
    local n line
    for n in 1 2; do
      line=$(grep -m1 '^coop-run: 14 drives configured by SDO' "$dir/run$n.log") || fail "run $n: the drives were not configured by SDO"
      echo "$name: run $n: ${line#coop-run: }"
    done
  fi
  grep -q "^ok save $dir/skill.coop (3 repetitions learned)$" "$dir/run2.log" ||
    fail "save_skill_after_repetition did not save the third repetition"
  if [ "$transport" = fri ]; then
    grep -q '^coop-run: both KRCs left COMMAND (friStop)$' "$dir/run2.log" || fail "the second run did not end with friStop"
  fi
  runs=$(ls -d "$dir"/runs/coop-run-* | sort)
  [ "$(echo "$runs" | wc -l)" -eq 2 ] || fail "expected two run folders, found: $runs"
}

# coop-sim in process, the same scenario (lock step: the same result every time): the reference of every attempt
"$coop_sim" --scenario "$dir/scenario.json" > "$dir/coop-sim.log" 2>&1 || fail "coop-sim failed"
# An attempt is repeated (at most three) when it lost the link, failed a step of the session or disagrees with
# coop-sim on a run that was not real time; when all three were not, the test is skipped (77) with the numbers. On
# a real-time run each fails the test.
for try in 1 2 3; do
  attempt
  if session_faulted; then
    echo "$name: attempt $try: the link faulted ($(stall_numbers | tr '\n' ' '))"
    grep -h 'session: FAILED' "$dir/sim.log"
    machine_stalled || fail "the link faulted on a run that kept real time"
  elif [ "$rc_sim" -ne 0 ] && machine_stalled_while_commanding; then
    echo "$name: attempt $try: the session failed on a run that was not real time ($(stall_numbers | tr '\n' ' '))"
    grep -h 'session: FAILED' "$dir/sim.log"
  else
    check_session
    if "$compare" "$dir/coop-sim" "$dir/report.json" $runs > "$dir/compare.txt" 2>&1; then
      cat "$dir/compare.txt"
      echo "$name: PASS"
      exit 0
    fi
    cat "$dir/compare.txt"
    machine_stalled_while_commanding || fail "coop-run's session does not agree with coop-sim's run"
    echo "$name: attempt $try: the session does not agree with coop-sim's, on a run that was not real time ($(stall_numbers | tr '\n' ' '))"
  fi
done
echo "$name: SKIPPED: no attempt was a real-time run"
echo "  ($(stall_numbers | tr '\n' ' '))"
exit 77
