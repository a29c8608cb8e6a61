#!/usr/bin/env bash
# coop-run against fri-robot-sim, as separate processes over loopback UDP in real time: the operator's commands
# typed into coop-run's terminal (standard input), a demonstration encoded, the skill saved, a restart that
# loads it, a corrupt skill file and a configuration with an unknown key refused.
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
start_sim() {
  "$sim" --remote 127.0.0.1 --port1 $p1 --port2 $p2 --seconds "$1" --auto-start --plant model > "$dir/sim$2.log" 2>&1 &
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
for attempt in 1 2 3; do
  run_first
  grep -q -- '-> fault$' "$dir/run1.log" || break
  echo "coop_run_end_to_end: attempt $attempt: the FRI link faulted ($(grep -m1 'max tick lateness' "$dir/sim1.log"))"
  grep -m3 -- '-> fault$\|-> monitoring$' "$dir/run1.log"
done
[ $rc -eq 0 ] || fail "first run exited with $rc"
grep -q '^ok demonstrate$' "$dir/run1.log" || fail "demonstrate not accepted"
grep -q '^ok stop$' "$dir/run1.log" || fail "stop not accepted"
grep -q '^ok status: ready' "$dir/run1.log" || fail "not ready after the encoding"
grep -q '^ok save ' "$dir/run1.log" || fail "save failed"
grep -q "^error: unknown command 'bogus'" "$dir/run1.log" || fail "an unknown command was not refused"
[ -s "$dir/skill.coop" ] || fail "no skill file"
ls "$dir"/runs/coop-run-*/ticks.csv > /dev/null 2>&1 || fail "no ticks.csv"
grep -q '"cycles"' "$dir"/runs/coop-run-*/run.json || fail "no run.json"

# 2. restart with the saved skill: loaded, ready at once (a repetition may start); repeated like step 1
run_second() {
  start_sim 10 2
  { sleep 2; echo status; echo quit; } |
    timeout 60 "$run" --config "$dir/cfg.json" --skill "$dir/skill.coop" --allow-non-rt --seconds 30 > "$dir/run2.log" 2>&1
  rc=$?
  kill $sim_pid 2>/dev/null; wait $sim_pid 2>/dev/null
}
for attempt in 1 2 3; do
  run_second
  grep -q -- '-> fault$' "$dir/run2.log" || break
  echo "coop_run_end_to_end: restart attempt $attempt: the FRI link faulted ($(grep -m1 'max tick lateness' "$dir/sim2.log"))"
done
[ $rc -eq 0 ] || fail "second run exited with $rc"
grep -q "skill $dir/skill.coop loaded" "$dir/run2.log" || fail "the skill was not loaded"
grep -q '^ok status: ready' "$dir/run2.log" || fail "not ready with the loaded skill"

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
echo "coop_run_end_to_end: PASS"
