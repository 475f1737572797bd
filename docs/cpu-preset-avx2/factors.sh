#!/usr/bin/env bash
# Recipe factors, one at a time, GR-CNN seed 2 on the CPU preset's data (fold 0 of the object split),
# judged on validation. Baseline: the preset's own seed-2 run (lr 1e-3 one-cycle, batch 8, 3,840 samples).
# Run from anywhere in a checkout with the set-up done, after the preset's data and splits exist:
#   snakemake results/cpu/splits/cpu-cornell/object results/cpu/precision.json --cores 2 --configfile config/cpu.yaml
#   bash docs/cpu-preset-avx2/factors.sh        # both trainings at once on the 2 cores; OUT=DIR to write elsewhere
set -uo pipefail
cd "$(git -C "$(dirname "$0")" rev-parse --show-toplevel)"; . .venv/bin/activate
OUT=${OUT:-results/cpu-factors}; mkdir -p "$OUT"
common=(--record results/cpu/datasets/cpu-cornell.json --splits results/cpu/splits/cpu-cornell/object --fold 0
  --model-key grcnn --model-spec '{"gate":null,"kernels":null,"name":"grcnn","variant":null,"width_mult":0.5}'
  --input-size 128 --peak-distance scaled
  --metric-json '{"iou_threshold":0.25,"max_angle_deg":30.0,"num_grasps":1,"protocol":"exact"}' --device cpu --precision results/cpu/precision.json --seed 2 --threads 1)
run() { local name=$1 recipe=$2; local t=$(date +%s)
  grasprepro train "${common[@]}" --recipe-json "$recipe" --out "$OUT/$name" > "$OUT/$name.log" 2>&1
  echo "$name rc=$? $(( $(date +%s) - t )) s" >> "$OUT/times.txt"; }
run lr3e-3 '{"augment":true,"batch_size":8,"batches_per_epoch":30,"bf16":"auto","channels_last":true,"epochs":16,"lr":0.003,"lr_schedule":"onecycle","width_target":"scale150"}' &
run batch16 '{"augment":true,"batch_size":16,"batches_per_epoch":15,"bf16":"auto","channels_last":true,"epochs":16,"lr":0.001,"lr_schedule":"onecycle","width_target":"scale150"}' &
wait; echo done >> "$OUT/times.txt"
