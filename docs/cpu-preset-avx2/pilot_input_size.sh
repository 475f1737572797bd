#!/usr/bin/env bash
# Pilot: GR-CNN seed 2, fold 0 of the CPU preset's object split; input size as the factor, judged on validation.
set -uo pipefail
# run in a clone with the set-up done, after: snakemake results/cpu/splits/cpu-cornell/object results/cpu/precision.json --cores 2 --configfile config/cpu.yaml
# two at a time: ./pilot_input_size.sh 96 30 30 in96 & ./pilot_input_size.sh 64 30 30 in64 &
cd "$(git rev-parse --show-toplevel)"; . .venv/bin/activate
OUT=${OUT:-/tmp/pilot/exp}; mkdir -p "$OUT"
size=$1 epochs=$2 batches=$3 name=$4
common=(--record results/cpu/datasets/cpu-cornell.json --splits results/cpu/splits/cpu-cornell/object --fold 0
  --model-key grcnn --model-spec '{"gate":null,"kernels":null,"name":"grcnn","variant":null,"width_mult":0.5}'
  --input-size $size --peak-distance scaled
  --metric-json '{"iou_threshold":0.25,"max_angle_deg":30.0,"num_grasps":1,"protocol":"exact"}' --device cpu --precision results/cpu/precision.json --seed 2 --threads 1)
t=$(date +%s)
grasprepro train "${common[@]}" --recipe-json "{\"augment\":true,\"batch_size\":8,\"batches_per_epoch\":$batches,\"bf16\":\"auto\",\"channels_last\":true,\"epochs\":$epochs,\"lr\":0.001,\"lr_schedule\":\"onecycle\",\"width_target\":\"scale150\"}" --out $OUT/$name > $OUT/$name.log 2>&1
echo "$name rc=$? $(( $(date +%s) - t )) s" >> $OUT/times.txt
