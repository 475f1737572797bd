# A tiny SYNTHETIC preset for tests (determinism, interrupted runs, the SLURM check): minutes on 2 cores.
preset: tiny

datasets:
  tiny-cornell:
    format: cornell
    source: synthetic
    crop_size: 224
    synthetic: {n_images: 8, views_per_object: 2, seed: 21}

splits:
  image: {mode: image, k: 2, seed: 0, test_fraction: 0.25}

models:
  grcnn: {name: grcnn}
  grattnet-3-7: {name: grattnet, kernels: [3, 7], variant: paper, gate: softmax}

training:
  width_mult: 0.125
  input_size: 64
  epochs: 2
  batches_per_epoch: 3
  batch_size: 4
  lr: 0.001
  lr_schedule: constant
  augment: true
  bf16: false
  channels_last: false
  width_target: scale150
  peak_distance: scaled
  resources: {threads: 1, gpu: 0, mem_mb: 1000, runtime: 10}

experiments:
  - dataset: tiny-cornell
    splits: [image]
    models: [grcnn, grattnet-3-7]
    folds: [0]
    seeds: [0]

transfer: []

evaluation:
  num_grasps: 1
  iou_threshold: 0.25
  max_angle_deg: 30.0
  protocol: exact           # float geometry, exact polygon IoU (public: the public loaders; docs/reference/conventions.md)

timing:
  cases:
    - {dataset: tiny-cornell, models: [grcnn]}
  repeats: 2
  device: cpu
  targets: {max_overhead_percent: 10, min_speedup_vs_reference: 3, min_fast_agreement: 0.95,
            pipeline_claim: t3.grattnet.cornell.time}

simulation:
  objects: [1]
  trials: 1
  chunk: 1
  seed: 7
  policies: [heuristic]
  policy_scale: metric
