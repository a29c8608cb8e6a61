#!/usr/bin/env bash
# Memory budget of the coop-board image:
#   memory_report.sh SIZE NM IMAGE.elf IMAGE.map RUN_OUTPUT|-
# From the map file: the size of every output section (flash = everything loaded: vectors, code,
# constants, tables, hot code for ITCM, initial values; static RAM = stack reserve + DTCM data + .data +
# .buffers + .bss). From the run's output (the painted-stack high-water mark, "memory stack peak"): the
# stack peak ("-": not run, e.g. the stm32h7 map). The largest static objects from the ELF's symbols.
# Fails when static RAM > 512 KiB, flash > 512 KiB or the stack peak > 16 KiB.
set -uo pipefail
size_tool="$1"; nm_tool="$2"; elf="$3"; map="$4"; run="$5"
ram_budget=$((512 * 1024)); flash_budget=$((512 * 1024)); stack_budget=$((16 * 1024))
[ -f "$map" ] || { echo "memory_report.sh: FAIL: no map file $map"; exit 1; }

# Output sections from the map: lines ".name  0xADDR  0xSIZE" (a long name puts address and size on
# the next line).
declare -A sec
while read -r name size; do sec[$name]=$size; done < <(awk '
  function hex(h,   i, v, c) { v = 0; h = tolower(h); sub(/^0x/, "", h)
    for (i = 1; i <= length(h); i++) { c = index("0123456789abcdef", substr(h, i, 1)) - 1; v = v * 16 + c }
    return v }
  /^\.[A-Za-z_.]+[ \t]+0x[0-9a-f]+[ \t]+0x[0-9a-f]+/ { print $1, hex($3); next }
  /^\.[A-Za-z_.]+[ \t]*$/ { pending = $1; next }
  pending != "" && /^[ \t]+0x[0-9a-f]+[ \t]+0x[0-9a-f]+/ { print pending, hex($2); pending = ""; next }
  { pending = "" }' "$map")
s() { echo "${sec[$1]:-0}"; }
flash=$(( $(s .vectors) + $(s .text) + $(s .rodata) + $(s .ARM.extab) + $(s .ARM.exidx) + $(s .preinit_array) \
        + $(s .init_array) + $(s .fini_array) + $(s .itcm_text) + $(s .dtcm_data) + $(s .data) ))
ram=$(( $(s .stack) + $(s .dtcm_data) + $(s .dtcm_bss) + $(s .data) + $(s .buffers) + $(s .sim) + $(s .bss) ))
# The simulated world of a test image (model plant, co-worker: output section .sim) is a stand-in for the
# robot and the person, not firmware: it is reported, and left out of the budget.
sim=$(s .sim)
firmware=$(( ram - sim ))
# Cross-check with size(1) on the ELF.
elf_bss=$("$size_tool" -A -d "$elf" | awk '$1==".bss"{print $2}')
[ "${elf_bss:-0}" = "$(s .bss)" ] || { echo "memory_report.sh: FAIL: map and ELF disagree on .bss"; exit 1; }

hexfn='function hex(h,   i, v, c) { v = 0; h = tolower(h); sub(/^0x/, "", h)
  for (i = 1; i <= length(h); i++) { c = index("0123456789abcdef", substr(h, i, 1)) - 1; v = v * 16 + c }
  return v }'
kib() { awk -v b="$1" 'BEGIN { printf "%.1f KiB", b / 1024 }'; }
echo "memory of $(basename "$elf") (map file $(basename "$map")):"
printf '  %-12s %9s\n' section bytes
for name in .vectors .text .rodata .ARM.exidx .init_array .itcm_text .stack .dtcm_data .dtcm_bss .data .buffers .sim .bss; do
  printf '  %-12s %9d\n' "$name" "$(s $name)"
done
echo "  flash      $flash bytes ($(kib $flash)), budget $(kib $flash_budget)"
echo "  RAM of the image $ram bytes ($(kib $ram)) = stack reserve $(s .stack) + DTCM $(( $(s .dtcm_data) + $(s .dtcm_bss) )) + .data $(s .data) + .buffers $(s .buffers) + .sim $(s .sim) + .bss $(s .bss); no heap"
echo "    of which the simulated world (model plant, co-worker) $sim bytes ($(kib $sim))"
echo "  static RAM of the firmware $firmware bytes ($(kib $firmware)) (stack reserve included), budget $(kib $ram_budget)"
echo "  largest static objects (RAM):"
"$nm_tool" -S -C --size-sort -r "$elf" | awk "$hexfn"' $3 ~ /^[bBdD]$/ { printf "    %8d  %s\n", hex($2), substr($0, index($0, $4)) }' | head -n 15
echo "  largest functions (flash):"
"$nm_tool" -S -C --size-sort -r "$elf" | awk "$hexfn"' $3 ~ /^[tTW]$/ { printf "    %8d  %s\n", hex($2), substr($0, index($0, $4)) }' | head -n 8

ok=1
[ "$firmware" -le "$ram_budget" ] || { echo "memory_report.sh: FAIL: static RAM $firmware > $ram_budget bytes"; ok=0; }
[ "$flash" -le "$flash_budget" ] || { echo "memory_report.sh: FAIL: flash $flash > $flash_budget bytes"; ok=0; }
if [ "$run" != "-" ]; then
  # the largest of the run's high-water marks: each start-up step ("memory stack <step> N bytes", the
  # stack repainted after each) and the loop with the end ("memory stack peak N of M bytes")
  peak=$(awk '/^memory stack [^ ]+ [0-9]+ / { if ($4 + 0 > m) m = $4 + 0; seen = 1 } END { if (seen) print m }' "$run")
  if [ -z "$peak" ]; then
    echo "memory_report.sh: FAIL: no stack high-water mark in $run"; ok=0
  else
    echo "  stack peak $peak bytes ($(kib $peak)) of the $(s .stack)-byte reserve (painted-stack high-water mark), budget $(kib $stack_budget)"
    [ "$peak" -le "$stack_budget" ] || { echo "memory_report.sh: FAIL: stack peak $peak > $stack_budget bytes"; ok=0; }
  fi
  grep -q 'guard band intact' "$run" || { echo "memory_report.sh: FAIL: stack guard band written"; ok=0; }
else
  echo "  stack peak: not measured (image not run)"
fi
[ $ok -eq 1 ] && echo "memory_report.sh: PASS"
[ $ok -eq 1 ]
