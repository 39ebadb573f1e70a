#!/usr/bin/env bash
# Leaks and lifetime of a packaged FMU (default out/test-fmu/StaticCantilever.fmu, made by
# scripts/package.sh; BEAMFMU_LEAKS_FMU=path picks another): a C driver (scripts/leaks/
# cycles.c) dlopens the FMU's binary and runs CYCLES instantiate -> initialize -> steps (with
# an FMU state saved, serialized, deserialized, restored, freed) -> terminate -> free cycles
# in one process. The resident set size after the last cycle must be within a small margin
# (1 MiB + 2 %) of that after the first tenth. Then valgrind memcheck runs VG_CYCLES cycles:
# zero definite leaks and zero invalid reads or writes (--error-exitcode).
#
# usage: bash scripts/leaks.sh [CYCLES [VG_CYCLES]]   (defaults 1000 and 3)
set -euo pipefail
cd "$(dirname "$0")/.."
FMU=${BEAMFMU_LEAKS_FMU:-out/test-fmu/StaticCantilever.fmu}
CYCLES=${1:-1000}
VG_CYCLES=${2:-3}
STEPS=${BEAMFMU_LEAKS_STEPS:-10}
H=${BEAMFMU_LEAKS_H:-0.1}
if [ ! -f "$FMU" ]; then
  echo "leaks.sh: $FMU not found: run scripts/package.sh first" >&2
  exit 2
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
unzip -q "$FMU" -d "$work/fmu"
cc -O2 -Wall -Wextra -o "$work/cycles" scripts/leaks/cycles.c -ldl
lib=$(ls "$work"/fmu/binaries/linux64/*.so)
guid=$(grep -o 'guid="[^"]*"' "$work/fmu/modelDescription.xml" | head -1 | cut -d'"' -f2)
uri="file://$work/fmu/resources"

echo "== $CYCLES cycles of $(basename "$FMU") ($STEPS steps of $H s each)"
report=$(( CYCLES >= 10 ? CYCLES / 10 : 1 ))
start=$(date +%s.%N)
"$work/cycles" "$lib" "$uri" "$guid" "$CYCLES" "$report" "$STEPS" "$H" | tee "$work/rss"
end=$(date +%s.%N)
first=$(head -1 "$work/rss" | awk '{print $4}')
last=$(tail -1 "$work/rss" | awk '{print $4}')
limit=$(( first + 1024 + first / 50 ))
awk -v s="$start" -v e="$end" -v n="$CYCLES" 'BEGIN { printf "%.2f ms per cycle\n", (e - s) * 1000 / n }'
echo "RSS after cycle $report: $first KiB; after cycle $CYCLES: $last KiB (limit $limit KiB)"
if [ "$last" -gt "$limit" ]; then
  echo "leaks.sh: the resident set grew by $(( last - first )) KiB over the cycles" >&2
  exit 1
fi

echo "== valgrind memcheck, $VG_CYCLES cycles"
status=0
valgrind --leak-check=full --show-leak-kinds=definite --errors-for-leak-kinds=definite \
  --error-exitcode=3 --log-file="$work/valgrind.log" \
  "$work/cycles" "$lib" "$uri" "$guid" "$VG_CYCLES" 0 "$STEPS" "$H" || status=$?
grep -E "definitely lost|ERROR SUMMARY|in use at exit" "$work/valgrind.log" | sed 's/^==[0-9]*== //'
if [ "$status" -ne 0 ]; then
  echo "leaks.sh: valgrind found errors (exit $status):" >&2
  cat "$work/valgrind.log" >&2
  exit 1
fi
echo "valgrind: no errors, no definite leaks in $VG_CYCLES cycles"
