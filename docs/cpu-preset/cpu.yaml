# Preset "cpu": a run on 2 CPU cores (at most 90 minutes from a fresh clone) whose numbers decide something:
# SYNTHETIC data at scale in the native formats (Cornell format: 640 images of 160 distinct objects; 100
# multi-object scenes), an object-wise held-out test split of 40 objects no training or validation image shows,
# GR-CNN and GR-AttNet 3x3+7x7 (paper variant) with 3 seeds each and GG-CNN with one, the centre-grasp baseline,
# every evaluation under the ground-truth-centred crop and a label-free one, paired tests with the image as the unit,
# timing of the trained checkpoints, and Table 5 with the GR-AttNet and GR-CNN policies beside the heuristic on
# the same scenes.
# Every number is synthetic and labelled so. Run: snakemake --cores 2 --configfile config/cpu.yaml
preset: cpu

datasets:
  cpu-cornell:
    format: cornell
    source: synthetic
    crop_size: 224
    synthetic: {n_images: 640, views_per_object: 4, seed: 31}
  cpu-multi:
    format: multi
    source: synthetic
    # the multi-object camera is 0.60 m above the table, the Cornell-format one 0.45 m: 224 px there are
    # 168 px here, the same 17.4 cm square of table
    crop_size: 168
    synthetic: {n_images: 100, seed: 33}

splits:
  # 40 of the 160 objects (160 images) held out for the test; the other 120 objects in 5 folds by object
  object: {mode: object, k: 5, seed: 0, test_fraction: 0.25}

models:
  grcnn: {name: grcnn}
  grattnet-3-7: {name: grattnet, kernels: [3, 7], variant: paper, gate: softmax}
  ggcnn: {name: ggcnn, width_mult: 1.0}  # GG-CNN is small (62k parameters): full width

training:
  width_mult: 0.5
  # input 64 (crop 224 -> 64), 30 x 30 batches of 8 = 7,200 samples, one-cycle rate: chosen on validation (GR-CNN
  # seed 2, fold 0; docs/cpu-preset-avx2/README.md). At input 128, 3,840 samples reached 64.6% and the 7 trainings
  # did not fit 90 minutes on a 2 GHz AVX2-only EPYC in float32 (input 128 at 7,200 samples was never run). With
  # 7,200 samples, input 64 reached 94.8% at its last epoch (best 95.8%) and input 96 91.7% (best 93.8%) in about
  # 2x the time: validation cannot tell them apart, so the cheaper one. Cut: the input size, from 128 to 64.
  input_size: 64
  epochs: 30
  batches_per_epoch: 30
  batch_size: 8
  lr: 0.001
  lr_schedule: onecycle
  augment: true
  bf16: auto                # bf16 only where the CPU runs it natively (AMX, AVX512-BF16); float32 elsewhere
  channels_last: true       # float32 too: 1.15-1.29x the samples/s on AVX2 (docs/cpu-avx2/bench_train_*.json)
  width_target: scale150
  peak_distance: scaled
  resources: {threads: 1, gpu: 0, mem_mb: 4000, runtime: 120}

experiments:
  # 3 seeds per compared architecture: each image's share of correct scorings over them is the paired test's unit,
  # and the runs' spread is the verdict interval's; GG-CNN keeps one
  - dataset: cpu-cornell
    splits: [object]
    models: [grcnn, grattnet-3-7]
    folds: [0]
    seeds: [0, 1, 2]
  - dataset: cpu-cornell
    splits: [object]
    models: [ggcnn]
    folds: [0]
    seeds: [0]

transfer:
  - train_dataset: cpu-cornell
    split: object
    evaluate_dataset: cpu-multi
    models: [grcnn, grattnet-3-7]
    folds: [0]
    seeds: [0, 1, 2]

evaluation:
  num_grasps: 1
  iou_threshold: 0.25
  max_angle_deg: 30.0
  protocol: exact           # float geometry, exact polygon IoU (public: the public loaders; see README)
  also_protocols: [foreground]  # the same, cropped where the depth shows objects: a crop that knows no labels

timing:
  cases:
    - {dataset: cpu-cornell, models: [grcnn, grattnet-3-7, ggcnn]}
  repeats: 20
  device: cpu
  targets: {max_overhead_percent: 10, min_speedup_vs_reference: 3, min_fast_agreement: 0.95,
            pipeline_claim: t3.grattnet.cornell.time}

simulation:
  objects: [1, 5, 10, 15]
  trials: 20
  chunk: 5
  seed: 500
  policies: [heuristic, grattnet-3-7, grcnn]  # the same scenes for each (seed + trial index)
  policy_scale: metric
