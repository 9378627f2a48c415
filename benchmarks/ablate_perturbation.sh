#!/usr/bin/env bash
# Reproduce the training-perturbation ablation of docs/results.md from nothing: two datasets that differ
# only in Σ (the same layout seeds and episodes per skill; one with the default Σ, one with Σ = 0), two
# checkpoints trained on them with the same options and seed, and both evaluated by
# benchmarks/bench_learned.py on the same held-out layout seeds.
#   bash benchmarks/ablate_perturbation.sh [OUT_DIR]   (default runs/ablation; a stopped collection resumes)
# EPISODES (8), STEPS (2000) and TRIALS (5) set its scale. Wall times go to OUT_DIR/times.txt, each
# evaluation's table to OUT_DIR/eval_{sigma,nosigma}_{canonical,perturbed,moved}.log.
#
# SEED was drawn once with `python -c "import secrets; print(secrets.randbelow(90000))"` after the code
# was final (13:14 UTC, 2026-12-23), and used for nothing else.
SEED="${SEED:-15253}"
episodes="${EPISODES:-8}"
steps="${STEPS:-2000}"
trials="${TRIALS:-5}"
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-runs/ablation}"
lilo=".venv/bin/lilo"
mkdir -p "$out"
timed() {
  local name="$1" start=$SECONDS status=0
  shift
  "$@" > "$out/$name.log" 2>&1 || status=$?
  echo "$name $((SECONDS - start)) s (exit $status)" >> "$out/times.txt"
  tail -n 4 "$out/$name.log"
}
# Side by side: the two collections (2 workers each), then the two trainings (1 thread each).
# A collection exits 1 when a skill fell short of its episodes (times.txt says so); training goes on.
timed collect_sigma "$lilo" collect "$out/data_sigma" --episodes-per-skill "$episodes" --workers 2 &
timed collect_nosigma "$lilo" collect "$out/data_nosigma" --episodes-per-skill "$episodes" --workers 2 \
  --sigma-pos-m 0 --sigma-rot-deg 0 &
wait
for v in sigma nosigma; do
  timed "train_$v" "$lilo" train "$out/data_$v" --out "$out/ckpt_$v.pt" --steps "$steps" --seed 0 \
    --log-every 100 &
done
wait
for v in sigma nosigma; do
  test -f "$out/ckpt_$v.pt" || { echo "no checkpoint $out/ckpt_$v.pt (see $out/train_$v.log)" >&2; exit 1; }
done
# The two evaluations side by side (1 job each), first the starts the ablation is about, then moved.
for group in canonical,perturbed moved; do
  for v in sigma nosigma; do
    timed "eval_${v}_$group" .venv/bin/python benchmarks/bench_learned.py --policy "learned:$out/ckpt_$v.pt" \
      --trials "$trials" --seed "$SEED" --jobs 1 --conditions "$group" --json "$out/eval_${v}_$group.json" &
  done
  wait
done
