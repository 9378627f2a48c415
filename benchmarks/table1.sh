#!/usr/bin/env bash
# Run the configurations of docs/results.md (21 tasks x 10 trials each) and regenerate it.
#   bash benchmarks/table1.sh [OUT_DIR [ROW...]]   (default runs/results and every row; a stopped run
#                                                   resumes where it stopped)
# Rows: embedded, embedded_noisy-80, embedded_noisy-80_no-recovery, embedded_no-recovery, skills (the
# held-out check of the noise profile's skills). Each run's wall time goes to OUT_DIR/times.txt, which
# benchmarks/make_results.py reads (a row run again replaces its line).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-runs/results}"
shift || true
rows=("$@")
if [ ${#rows[@]} -eq 0 ]; then
  rows=(embedded embedded_noisy-80 embedded_noisy-80_no-recovery embedded_no-recovery skills)
fi
lilo=".venv/bin/lilo"
mkdir -p "$out"
touch "$out/times.txt"
run() {
  local name="$1"; shift
  local start=$SECONDS
  if [ "$name" = skills ]; then
    .venv/bin/python benchmarks/bench_skills.py --trials 20 --seed 700 --policy embedded:noisy-80 \
      --setup-policy embedded:noisy-80 --setup-tries 5 --jobs 2 --json "$out/skills_noisy-80.json" \
      > "$out/$name.log" 2>&1 || true  # exit 1: the clean policy's targets do not apply to noise
  else
    "$lilo" bench --trials 10 --seed 0 --workers 2 "$@" --out "$out/$name" > "$out/$name.log" 2>&1
  fi
  grep -v "^$name " "$out/times.txt" > "$out/times.tmp" || true
  echo "$name $((SECONDS - start)) s" >> "$out/times.tmp"
  mv "$out/times.tmp" "$out/times.txt"
  tail -n 3 "$out/$name.log"
}
for row in "${rows[@]}"; do
  case "$row" in
    embedded) run embedded --policy embedded ;;
    embedded_noisy-80) run embedded_noisy-80 --policy embedded:noisy-80 ;;
    embedded_noisy-80_no-recovery) run embedded_noisy-80_no-recovery --policy embedded:noisy-80 --ablation no-recovery ;;
    embedded_no-recovery) run embedded_no-recovery --policy embedded --ablation no-recovery ;;
    skills) run skills ;;
    *) echo "table1.sh: unknown row \`$row\`" >&2; exit 2 ;;
  esac
done
.venv/bin/python benchmarks/make_results.py "$out" --calibration "$out/skills_noisy-80.json"
