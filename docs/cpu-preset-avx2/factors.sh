#!/usr/bin/env bash
# Recipe factors, one at a time, GR-CNN seed 2 on the CPU preset's data (fold 0 of the object split),
# judged on validation. Baseline: the preset's own seed-2 run (lr 1e-3 one-cycle, batch 8, 3,840 samples).
set -uo pipefail
cd /tmp/fresh-cpu; . .venv/bin/activate
common=(--record results/cpu/datasets/cpu-cornell.json --splits results/cpu/splits/cpu-cornell/object --fold 0
  --model-key grcnn --model-spec '{"gate":null,"kernels":null,"name":"grcnn","variant":null,"width_mult":0.5}'
  --input-size 128 --peak-distance scaled
  --metric-json '{"iou_threshold":0.25,"max_angle_deg":30.0,"num_grasps":1,"protocol":"exact"}' --seed 2 --threads 1)
run() { local name=$1 recipe=$2; local t=$(date +%s)
  grasprepro train "${common[@]}" --recipe-json "$recipe" --out /tmp/q/exp/$name > /tmp/q/exp/$name.log 2>&1
  echo "$name $(( $(date +%s) - t )) s" >> /tmp/q/exp/times.txt; }
run lr3e-3 '{"augment":true,"batch_size":8,"batches_per_epoch":30,"bf16":"auto","channels_last":true,"epochs":16,"lr":0.003,"lr_schedule":"onecycle","width_target":"scale150"}' &
run batch16 '{"augment":true,"batch_size":16,"batches_per_epoch":15,"bf16":"auto","channels_last":true,"epochs":16,"lr":0.001,"lr_schedule":"onecycle","width_target":"scale150"}' &
wait; echo done >> /tmp/q/exp/times.txt
