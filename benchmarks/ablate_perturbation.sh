#!/usr/bin/env bash
# Reproduce the training-perturbation ablation of docs/results.md from nothing: two datasets that differ
# only in Σ (the same layout seeds and episodes per skill; one with the default Σ, one with Σ = 0), per
# training seed a checkpoint trained on each with the same options, and each pair evaluated by
# benchmarks/bench_learned.py on the same held-out layout seeds and starts.
#   bash benchmarks/ablate_perturbation.sh [OUT_DIR]   (default runs/ablation; a stopped collection resumes)
# EPISODES (8), STEPS (2000), TRIALS (5), TRAIN_SEEDS ("0 1") and SKILLS (catalogue ids, default all)
# set its scale. Wall times go to OUT_DIR/times.txt, each evaluation's table to
# OUT_DIR/eval_{sigma,nosigma}_seed{0,1}_{canonical,perturbed | moved}.log.
#
# SEED was drawn once with `python -c "import secrets; print(secrets.randbelow(90000))"` after the code
# was final (13:14 UTC, 2026-12-23), and used for nothing else.
SEED="${SEED:-15253}"
episodes="${EPISODES:-8}"
steps="${STEPS:-2000}"
trials="${TRIALS:-5}"
train_seeds="${TRAIN_SEEDS:-0 1}"
skills="${SKILLS:-}"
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
# Side by side: the two collections (2 workers each), then per training seed the two trainings
# (1 thread each).
# A collection exits 1 when a skill fell short of its episodes (times.txt says so); training goes on.
timed collect_sigma "$lilo" collect "$out/data_sigma" --episodes-per-skill "$episodes" --skills "$skills" \
  --workers 2 &
timed collect_nosigma "$lilo" collect "$out/data_nosigma" --episodes-per-skill "$episodes" --skills "$skills" \
  --workers 2 --sigma-pos-m 0 --sigma-rot-deg 0 &
wait
for seed in $train_seeds; do
  for v in sigma nosigma; do
    timed "train_${v}_seed$seed" "$lilo" train "$out/data_$v" --out "$out/ckpt_${v}_seed$seed.pt" \
      --steps "$steps" --seed "$seed" --log-every 100 &
  done
  wait
  for v in sigma nosigma; do
    ckpt="$out/ckpt_${v}_seed$seed.pt"
    test -f "$ckpt" || { echo "no checkpoint $ckpt (see $out/train_${v}_seed$seed.log)" >&2; exit 1; }
  done
  # The two evaluations side by side (1 job each), first the starts the ablation is about, then moved.
  for group in canonical,perturbed moved; do
    for v in sigma nosigma; do
      name="eval_${v}_seed${seed}_$group"
      timed "$name" .venv/bin/python benchmarks/bench_learned.py --policy "learned:$out/ckpt_${v}_seed$seed.pt" \
        --trials "$trials" --seed "$SEED" --skills "$skills" --jobs 1 --conditions "$group" \
        --json "$out/$name.json" &
    done
    wait
  done
done
