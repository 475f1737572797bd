#!/usr/bin/env bash
# Rebuild the records of the paper's released evidence (paper_tables/released/) from the public repositories' git
# directories: the five GR-AttNet training logs (zsliu0304/GR-AttNet@16b3dde, each .log imported with the facts of
# train.py and network.py, its .csv imported beside it and checked to hold the same epochs) and the Cornell object
# list (tnikolla/robot-grasp-detection@2de3eed). Files are read with `git show`; only the records are written.
#
# Usage: scripts/import-released-evidence.sh GRATTNET_GIT_DIR TNIKOLLA_GIT_DIR [OUT_DIR]
#   (OUT_DIR defaults to paper_tables/released; the facts file is always paper_tables/released/grattnet-scripts.yaml)
set -euo pipefail
grattnet=$1
tnikolla=$2
out=${3:-paper_tables/released}
commit=16b3dde
list_commit=2de3eed
facts=paper_tables/released/grattnet-scripts.yaml
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

git -C "$grattnet" show "$commit:train.py" > "$tmp/train.py"
git -C "$grattnet" show "$commit:network.py" > "$tmp/network.py"
git -C "$grattnet" ls-tree -r --name-only "$commit" > "$tmp/listing.txt"
mkdir -p "$out/logs"
for run in 11 1155 3355 335577 3377; do
  git -C "$grattnet" show "$commit:checkpoints/$run/train.log" > "$tmp/$run-train.log"
  git -C "$grattnet" show "$commit:checkpoints/$run/train.csv" > "$tmp/$run-train.csv"
  grasprepro import-log --from grattnet "$tmp/$run-train.log" \
    --source "zsliu0304/GR-AttNet@$commit:checkpoints/$run/train.log" \
    --facts "$facts" --script train.py="$tmp/train.py" --script network.py="$tmp/network.py" \
    --listing "$tmp/listing.txt" --out "$out/logs/$run.json"
  grasprepro import-log --from grattnet "$tmp/$run-train.csv" \
    --source "zsliu0304/GR-AttNet@$commit:checkpoints/$run/train.csv" \
    --same-as "$out/logs/$run.json" --out "$tmp/$run-csv.json"
done

git -C "$tnikolla" show "$list_commit:cgd_objects.txt" > "$tmp/cgd_objects.txt"
grasprepro object-list "$tmp/cgd_objects.txt" --source "tnikolla/robot-grasp-detection@$list_commit:cgd_objects.txt" \
  --config config/paper.yaml --split object-5fold --split public-order --out "$out/cgd_objects.json"
