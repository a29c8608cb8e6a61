#!/usr/bin/env bash
# coop-run against fri-robot-sim, as separate processes over loopback UDP in real time: the operator's commands
# typed into coop-run's terminal (standard input), a demonstration encoded, the skill saved, a restart that
# loads it, a corrupt skill file and a configuration with an unknown key refused, the emulator killed (the
# safe state within the port's limit, the skill file untouched), a lost link cleared by the operator.
#   coop_run_end_to_end.sh FRI_ROBOT_SIM COOP_RUN
set -uo pipefail
sim="$1"; run="$2"
dir=$(mktemp -d); trap 'kill $sim_pid 2>/dev/null; rm -rf "$dir"' EXIT
p1=$(( 42000 + ($$ % 500) * 2 )); p2=$(( p1 + 1 ))
fail() { echo "coop_run_end_to_end: FAIL: $*"; for f in "$dir"/*.log; do echo "--- $f"; tail -n 30 "$f"; done; exit 1; }
cat > "$dir/cfg.json" <<JSON
{"transport": "fri",
 "fri": {"arms": [{"local_address": "127.0.0.1", "local_port": $p1, "krc_address": "127.0.0.1"},
                  {"local_address": "127.0.0.1", "local_port": $p2, "krc_address": "127.0.0.1"}]},
 "controller": {"stiffness_mode": "force"},
 "log_dir": "$dir/runs"}
JSON
# The emulator stands for the KRC, a real-time controller. A run in which it missed its own 1 ms deadlines
# more than 20 times, or woke up more than 2 ms late once (its "N overruns, max tick lateness X ms" line), was not
# a real-time run: when every attempt of a step faulted that way, the machine did not give the test its premise,
# and the test is skipped (exit 77) with the numbers, never passed. A faulted attempt on a real-time run fails.
emulator_overran() {
  local line n late
  line=$(grep 'overruns, max tick lateness' "$1" | tail -n 1)
  n=$(sed -n 's/.* \([0-9]*\) overruns,.*/\1/p' <<<"$line")
  late=$(sed -n 's/.*max tick lateness \([0-9.]*\) ms.*/\1/p' <<<"$line")
  [ "${n:-0}" -gt 20 ] || awk -v l="${late:-0}" 'BEGIN { exit !(l > 2.0) }'
}
machine_not_real_time() {  # step, sim log
  echo "coop_run_end_to_end: SKIPPED: $1: every attempt lost the FRI link while the emulated KRC missed its own"
  echo "  deadlines ($(grep -m1 'max tick lateness' "$2")): this machine did not run in real time"
  exit 77
}
# repeat_on_link_fault STEP RUN RUN_LOG SIM_LOG FAULTED: RUN (a function) again while FAULTED (a function) says
# the link faulted, at most three attempts, each reported; a fault on a run that kept real time ends the
# repetition (the checks after it judge the run), three faults that did not keep real time skip the test.
repeat_on_link_fault() {
  local step="$1" run_step="$2" run_log="$3" sim_log="$4" faulted="$5" attempt
  for attempt in 1 2 3; do
    "$run_step"
    "$faulted" || return 0
    echo "coop_run_end_to_end: $step attempt $attempt: the FRI link faulted ($(grep -m1 'max tick lateness' "$sim_log"))"
    grep -m3 -- '-> fault$\|-> monitoring$' "$run_log"
    emulator_overran "$sim_log" || return 0
    [ $attempt -lt 3 ] || machine_not_real_time "$step" "$sim_log"
  done
}
start_sim() {  # seconds, log number, extra options
  "$sim" --remote 127.0.0.1 --port1 $p1 --port2 $p2 --seconds "$1" --auto-start --plant model "${@:3}" > "$dir/sim$2.log" 2>&1 &
  sim_pid=$!
  sleep 0.3
}

# 1. demonstrate, stop (the learning thread encodes), save, an unknown command, quit.
# This machine is not real time: a stall of both processes for several milliseconds (a virtual machine's
# CPU taken away) makes the emulated KRC drop its quality, and the port then enters its safe state as on a real
# robot. That path is not what this step checks: a run whose arms went to "fault" is repeated (at most
# three attempts), and each repetition is reported with the emulator's worst lateness.
run_first() {
  rm -rf "$dir/runs" "$dir/skill.coop"
  start_sim 20 1
  { sleep 2; echo status; echo demonstrate; sleep 2; echo stop; sleep 3; echo status; echo save; echo bogus; echo quit; } |
    timeout 60 "$run" --config "$dir/cfg.json" --skill "$dir/skill.coop" --allow-non-rt --seconds 40 > "$dir/run1.log" 2>&1
  rc=$?
  kill $sim_pid 2>/dev/null; wait $sim_pid 2>/dev/null
}
first_faulted() { grep -q -- '-> fault$' "$dir/run1.log"; }
repeat_on_link_fault "the first run" run_first "$dir/run1.log" "$dir/sim1.log" first_faulted
[ $rc -eq 0 ] || fail "first run exited with $rc"
grep -q '^ok demonstrate$' "$dir/run1.log" || fail "demonstrate not accepted"
grep -q '^ok stop$' "$dir/run1.log" || fail "stop not accepted"
grep -q '^ok status: ready' "$dir/run1.log" || fail "not ready after the encoding"
grep -q '^ok save ' "$dir/run1.log" || fail "save failed"
grep -q "^error: unknown command 'bogus'" "$dir/run1.log" || fail "an unknown command was not refused"
grep -q '^coop-run: both KRCs left COMMAND (friStop)$' "$dir/run1.log" || fail "quit did not end with friStop"
[ -s "$dir/skill.coop" ] || fail "no skill file"
ls "$dir"/runs/coop-run-*/ticks.csv > /dev/null 2>&1 || fail "no ticks.csv"
grep -q '"cycles"' "$dir"/runs/coop-run-*/run.json || fail "no run.json"
demo_rows=$(cat "$dir"/runs/coop-run-*/demonstration.csv 2>/dev/null | grep -c ',demonstrating,')
[ "$demo_rows" -ge 150 ] || fail "demonstration.csv has $demo_rows rows of the 2 s demonstration (1 in 10 cycles)"
grep -q '"repetitions": \[\]' "$dir"/runs/coop-run-*/summary.json || fail "no summary.json for tools/plot"

# 2. restart with the saved skill: loaded, ready at once (a repetition may start); repeated like step 1
run_second() {
  start_sim 10 2
  { sleep 2; echo status; echo quit; } |
    timeout 60 "$run" --config "$dir/cfg.json" --skill "$dir/skill.coop" --allow-non-rt --seconds 30 > "$dir/run2.log" 2>&1
  rc=$?
  kill $sim_pid 2>/dev/null; wait $sim_pid 2>/dev/null
}
second_faulted() { grep -q -- '-> fault$' "$dir/run2.log"; }
repeat_on_link_fault "the restart" run_second "$dir/run2.log" "$dir/sim2.log" second_faulted
[ $rc -eq 0 ] || fail "second run exited with $rc"
grep -q "skill $dir/skill.coop loaded" "$dir/run2.log" || fail "the skill was not loaded"
grep -q '^ok status: ready' "$dir/run2.log" || fail "not ready with the loaded skill"
grep -q '^coop-run: both KRCs left COMMAND (friStop)$' "$dir/run2.log" || fail "quit did not end with friStop"

# 3. a corrupt skill file is refused before anything opens; the file is untouched
cp "$dir/skill.coop" "$dir/bad.coop"
printf '\x55' | dd of="$dir/bad.coop" bs=1 seek=200 conv=notrunc status=none
before=$(md5sum < "$dir/bad.coop")
"$run" --config "$dir/cfg.json" --skill "$dir/bad.coop" --allow-non-rt --seconds 1 < /dev/null > "$dir/run3.log" 2>&1
rc=$?
[ $rc -eq 2 ] || fail "a corrupt skill gave exit code $rc, not 2"
grep -q 'refused' "$dir/run3.log" || fail "no reason for the refused skill"
[ "$before" = "$(md5sum < "$dir/bad.coop")" ] || fail "the corrupt skill file was changed"

# 4. a configuration with an unknown key is refused and the key named
sed 's/"log_dir"/"log_dri"/' "$dir/cfg.json" > "$dir/bad.json"
"$run" --config "$dir/bad.json" --allow-non-rt < /dev/null > "$dir/run4.log" 2>&1
rc=$?
[ $rc -eq 2 ] || fail "an unknown key gave exit code $rc, not 2"
grep -q "'log_dri' is not a key here" "$dir/run4.log" || fail "the unknown key was not named"
# 5. the emulator killed: the port reaches its safe state within its limit of bad cycles (20) and says so,
# the controller faults with the reason, the program stops under control, the skill file is untouched
before=$(md5sum < "$dir/skill.coop")
start_sim 20 5
{ sleep 2; kill -9 $sim_pid; sleep 1; echo status; echo quit; } |
  timeout 60 "$run" --config "$dir/cfg.json" --skill "$dir/skill.coop" --allow-non-rt --seconds 30 > "$dir/run5.log" 2>&1
rc=$?
wait $sim_pid 2>/dev/null
[ $rc -eq 0 ] || fail "the run whose emulator was killed exited with $rc"
grep -q -- '-> faulted (an arm stopped)$' "$dir/run5.log" || fail "the killed emulator did not fault the controller with its reason"
grep -q '^ok status: faulted.*fault: an arm stopped' "$dir/run5.log" || fail "the status line does not say why it faulted"
[ "$before" = "$(md5sum < "$dir/skill.coop")" ] || fail "the skill file changed when the emulator was killed"
ticks=$(ls -t "$dir"/runs/coop-run-*/ticks.csv | head -n 1)
gap=$(awk -F, 'NR > 1 && $19 == "commanding" && $20 == "commanding" { last = $1 }
               NR > 1 && ($19 == "fault" || $20 == "fault") { print $1 - last; exit }' "$ticks")
[ -n "$gap" ] && [ "$gap" -le 21 ] || fail "the safe state came $gap cycles after the last commanding cycle (limit 20)"
echo "coop_run_end_to_end: emulator killed: safe state $gap cycles after the last commanding cycle"

# 6. a lost link (the emulator drops 300 measurements from cycle 3000), the operator's clear: the port's
# start-up runs again and the controller leaves Faulted with its skill; repeated when a second fault came
# from this machine's stalls
run_sixth() {
  start_sim 12 6 --burst 3000:300
  { sleep 5; echo status; echo clear; sleep 2; echo status; echo quit; } |
    timeout 60 "$run" --config "$dir/cfg.json" --skill "$dir/skill.coop" --allow-non-rt --seconds 30 > "$dir/run6.log" 2>&1
  rc=$?
  kill $sim_pid 2>/dev/null; wait $sim_pid 2>/dev/null
}
sixth_faulted_twice() { [ "$(grep -c -- '-> faulted' "$dir/run6.log")" -gt 1 ]; }  # the burst's fault and another
repeat_on_link_fault "the lost link" run_sixth "$dir/run6.log" "$dir/sim6.log" sixth_faulted_twice
[ $rc -eq 0 ] || fail "the lost-link run exited with $rc"
grep -q '^ok status: faulted.*fault: an arm stopped' "$dir/run6.log" || fail "the lost link did not fault the controller"
grep -q '^ok clear$' "$dir/run6.log" || fail "clear was not accepted after the link came back"
grep -q '^ok status: ready.*arms commanding/commanding' "$dir/run6.log" ||
  fail "not ready with its skill and both arms commanding again 2 s after clear"
echo "coop_run_end_to_end: PASS"
