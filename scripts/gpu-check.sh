#!/usr/bin/env bash
# One GPU, one script: what a user with one CUDA GPU runs first, before any GPU-hour goes to a preset.
#   scripts/gpu-check.sh [OUT_DIR] [more grasprepro gpu-check options, e.g. --cores 8]
# Runs, on CUDA: the rehearsal of config/paper-core.yaml, the timing bench of GR-CNN and GR-AttNet at full
# size (kernel time with CUDA events, the whole pipeline, the re-implemented public loop) and one timed epoch
# of full-size training with 0 and with 3 loader workers, the GPU's utilisation sampled by nvidia-smi every 500 ms
# during each (needs nvidia-smi on the PATH). Writes OUT_DIR/gpu-check.md (default: gpu-check/ in the repository),
# which names the GPU. Without CUDA it says so and skips those parts. The work is `grasprepro gpu-check`
# (src/grasprepro/timing/gpu_check.py); call this from anywhere, with the project's environment active.
set -euo pipefail
out=""
if [ "$#" -gt 0 ] && [ "${1#-}" = "$1" ]; then out="$1"; shift; fi
case "$out" in
  "") out="$(cd "$(dirname "$0")/.." && pwd)/gpu-check" ;;
  /*) ;;
  *) out="$PWD/$out" ;;   # relative to where it was called from
esac
cd "$(dirname "$0")/.."   # the Snakefile, config/ and paper_tables/ are read from the repository root
exec "${PYTHON:-python}" -m grasprepro gpu-check --preset config/paper-core.yaml --out-dir "$out" "$@"
