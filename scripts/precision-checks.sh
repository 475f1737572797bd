#!/usr/bin/env bash
# The CPU preset's precision, measured on this machine (2 cores; run it with nothing else on them):
#   scripts/precision-checks.sh [OUT_DIR] [decision|validation|all]
# decision:   the precision rule of config/cpu.yaml twice (its own preset names, so no results folder of the CPU
#             preset is touched): once alone on core 0, once on core 0 beside a busy loop on core 1. Writes
#             OUT_DIR/precision-quiet.json and OUT_DIR/precision-busy.json (and their logs), and says whether the two
#             chose the same precision.
# validation: the CPU preset trained in bf16 (training.bf16: true) and in float32 (false), every job of each, then
#             scripts/compare_validation.py on the two results folders (validation only). Writes OUT_DIR/cpu-bf16.yaml,
#             OUT_DIR/cpu-float32.yaml, their run times (OUT_DIR/run-*.txt) and OUT_DIR/validation-bf16-vs-float32.{txt,csv}.
# Run from the repository root with the project's environment activated.
set -euo pipefail

OUT=${1:-precision-checks}
PART=${2:-all}
mkdir -p "$OUT"

preset_copy() {  # preset_copy NAME BF16 FILE: config/cpu.yaml under another preset name, training.bf16 set to BF16
  python - "$1" "$2" "$3" <<'EOF'
import sys, yaml
name, bf16, out = sys.argv[1:]
config = yaml.safe_load(open("config/cpu.yaml"))
config["preset"] = name
config["training"]["bf16"] = {"true": True, "false": False}.get(bf16, bf16)
yaml.safe_dump(config, open(out, "w"), sort_keys=False)
EOF
}

decision() {  # decision NAME: the precision rule alone, on core 0, of the CPU preset renamed NAME
  preset_copy "$1" auto "$OUT/$1.yaml"
  rm -f "results/$1/precision.json"
  taskset -c 0 snakemake --cores 1 "results/$1/precision.json" --configfile "$OUT/$1.yaml"
  cp "results/$1/precision.json" "$OUT/precision-${1#cpu-precision-}.json"
  cp "logs/$1/precision.log" "$OUT/precision-${1#cpu-precision-}.log"
}

if [[ $PART == decision || $PART == all ]]; then
  decision cpu-precision-quiet
  taskset -c 1 sh -c 'while :; do :; done' &
  busy=$!
  trap 'kill $busy 2>/dev/null || true' EXIT
  decision cpu-precision-busy
  kill $busy
  trap - EXIT
  python - "$OUT" <<'EOF'
import json, sys
from pathlib import Path
out = Path(sys.argv[1])
quiet, busy = (json.loads((out / f"precision-{k}.json").read_text()) for k in ("quiet", "busy"))
for name, d in (("quiet", quiet), ("beside a busy loop", busy)):
    ratio = d["figures"]["ratio"] if d["figures"] else None
    share = d["figures"]["conditions"]["other_processes_cpu_percent"] if d["figures"] else None
    print(f"{name}: {d['dtype']}" + (f", bf16/float32 step {ratio['median']:.3f} (p10 {ratio['p10']:.3f}, p90 "
                                     f"{ratio['p90']:.3f}), other processes {share:.0f}% of the CPU" if ratio else ""))
print("same precision" if quiet["dtype"] == busy["dtype"] else "DIFFERENT precisions")
EOF
fi

if [[ $PART == validation || $PART == all ]]; then
  for dtype in bf16 float32; do
    bf16=$([[ $dtype == bf16 ]] && echo true || echo false)
    preset_copy "cpu-$dtype" "$bf16" "$OUT/cpu-$dtype.yaml"
    start=$(date +%s)
    snakemake --cores 2 --configfile "$OUT/cpu-$dtype.yaml"
    echo "cpu-$dtype: $(( $(date +%s) - start )) s wall, $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores" \
      > "$OUT/run-cpu-$dtype.txt"
  done
  python scripts/compare_validation.py results/cpu-bf16 results/cpu-float32 --label-a "bf16 (training.bf16: true)" \
    --label-b "float32 (training.bf16: false)" --out "$OUT/validation-bf16-vs-float32.csv" \
    | tee "$OUT/validation-bf16-vs-float32.txt"
fi
