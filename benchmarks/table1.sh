#!/usr/bin/env bash
# Run the configurations of docs/results.md (21 tasks x 10 trials each) and regenerate it.
#   bash benchmarks/table1.sh [OUT_DIR [ROW...]]   (default runs/results and every row; a stopped run
#                                                   resumes where it stopped)
# Rows on the development seed (0): embedded, embedded_noisy-80, embedded_noisy-80_no-recovery,
# embedded_no-recovery; the same on the held-out seed, prefixed heldout_ (heldout_embedded, ...); and
# skills (the held-out check of the noise profile's skills). Each run's wall time goes to
# OUT_DIR/times.txt, which benchmarks/make_results.py reads (a row run again replaces its line).
#
# HELDOUT_SEED was drawn once, on 2026-12-17, with `python -c 'import secrets; print(secrets.randbelow(2**31))'`,
# after the embedded policy's behaviours were developed on seed 0. Its episodes are not to be looked at
# one by one, nor anything tuned on it; benchmarks/make_results.py keeps the same number.
HELDOUT_SEED=1887519870
# TRIALS (default 10, the paper's protocol) sets the trials per task of the lilo bench rows.
trials="${TRIALS:-10}"
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-runs/results}"
shift || true
rows=("$@")
if [ ${#rows[@]} -eq 0 ]; then
  rows=(embedded embedded_noisy-80 heldout_embedded heldout_embedded_noisy-80 embedded_noisy-80_no-recovery
        heldout_embedded_noisy-80_no-recovery embedded_no-recovery heldout_embedded_no-recovery skills)
fi
lilo=".venv/bin/lilo"
mkdir -p "$out"
touch "$out/times.txt"
run() {
  local name="$1" seed="$2"; shift 2
  local start=$SECONDS
  if [ "$name" = skills ]; then
    .venv/bin/python benchmarks/bench_skills.py --trials 20 --seed 700 --policy embedded:noisy-80 \
      --setup-policy embedded:noisy-80 --setup-tries 5 --jobs 2 --json "$out/skills_noisy-80.json" \
      > "$out/$name.log" 2>&1 || true  # exit 1: the clean policy's targets do not apply to noise
  else
    "$lilo" bench --trials "$trials" --seed "$seed" --workers 2 "$@" --out "$out/$name" > "$out/$name.log" 2>&1
  fi
  grep -v "^$name " "$out/times.txt" > "$out/times.tmp" || true
  echo "$name $((SECONDS - start)) s" >> "$out/times.tmp"
  mv "$out/times.tmp" "$out/times.txt"
  tail -n 3 "$out/$name.log"
}
for row in "${rows[@]}"; do
  seed=0
  config="$row"
  if [[ "$row" == heldout_* ]]; then
    seed=$HELDOUT_SEED
    config="${row#heldout_}"
  fi
  case "$config" in
    embedded) run "$row" "$seed" --policy embedded ;;
    embedded_noisy-80) run "$row" "$seed" --policy embedded:noisy-80 ;;
    embedded_noisy-80_no-recovery) run "$row" "$seed" --policy embedded:noisy-80 --ablation no-recovery ;;
    embedded_no-recovery) run "$row" "$seed" --policy embedded --ablation no-recovery ;;
    skills) run skills 700 ;;
    *) echo "table1.sh: unknown row \`$row\`" >&2; exit 2 ;;
  esac
done
.venv/bin/python benchmarks/make_results.py "$out" --calibration "$out/skills_noisy-80.json"
