#!/usr/bin/env bash
# Run the four configurations of docs/results.md (21 tasks x 10 trials each) and regenerate it.
#   bash benchmarks/table1.sh [OUT_DIR]        (default runs/results; a stopped run resumes)
# Each run's wall time is written to OUT_DIR/times.txt, which benchmarks/make_results.py reads.
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-runs/results}"
lilo=".venv/bin/lilo"
mkdir -p "$out"
run() {
  local name="$1"; shift
  local start=$SECONDS
  "$lilo" bench --trials 10 --seed 0 --workers 2 "$@" --out "$out/$name" > "$out/$name.log" 2>&1
  echo "$name $((SECONDS - start)) s" >> "$out/times.txt"
  tail -n 3 "$out/$name.log"
}
: > "$out/times.txt"
run embedded --policy embedded
run embedded_noisy-80 --policy embedded:noisy-80
run embedded_noisy-80_no-recovery --policy embedded:noisy-80 --ablation no-recovery
run embedded_no-recovery --policy embedded --ablation no-recovery
.venv/bin/python benchmarks/make_results.py "$out"
