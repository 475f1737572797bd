# written by scripts/loader_memory.py; regenerate, do not edit
preset: loader-memory-w3
datasets:
  cornell:
    format: cornell
    source: synthetic
    folder: rehearsal-cornell
    crop_size: 224
    rehearsal: true
    synthetic: {n_images: 5, seed: 2000, views_per_object: 2}
  jacquard:
    format: jacquard
    source: synthetic
    folder: loader-memory-jacquard-120
    crop_size: 1024
    rehearsal: true
    jacquard_depth: perfect
    synthetic: {n_images: 120, seed: 2001, views_per_object: 2, size: 1024}
  multi-cornell:
    format: multi
    source: synthetic
    folder: rehearsal-multi-cornell
    crop_size: 480
    rehearsal: true
    synthetic: {n_images: 4, seed: 2002}
splits:
  image-5fold: {mode: image, k: 5, seed: 0, test_fraction: 0.0}
  public-order: {mode: ordered, train_fraction: 0.9}
models:
  grcnn: {name: grcnn}
  grattnet-3-7:
    name: grattnet
    kernels: [3, 7]
    variant: paper
    gate: softmax
training:
  width_mult: 1.0
  input_size: 224
  epochs: 1
  batches_per_epoch: 20
  batch_size: 1
  lr: 0.001
  lr_schedule: constant
  augment: true
  bf16: false
  channels_last: false
  width_target: public
  peak_distance: public
  resources: {threads: 4, gpu: 0, mem_mb: 16000, runtime: 60}
  loader_workers: 3
experiments:
- dataset: cornell
  splits: [image-5fold]
  models: [grcnn, grattnet-3-7]
  folds: [0, 1, 2, 3, 4]
  seeds: [0]
- dataset: jacquard
  splits: [public-order]
  models: [grcnn, grattnet-3-7]
  folds: [0]
  seeds: [0]
transfer:
- train_dataset: cornell
  split: image-5fold
  evaluate_dataset: multi-cornell
  models: [grattnet-3-7]
  folds: [0, 1, 2, 3, 4]
  seeds: [0]
evaluation:
  num_grasps: 1
  iou_threshold: 0.25
  max_angle_deg: 30.0
  protocol: public
  also_protocols: [exact, foreground]
  resources:
    evaluate: {mem_mb: 2000, runtime: 30, s_per_image: 5.0}
    baseline: {mem_mb: 2000, runtime: 10, s_per_image: 0.15}
timing:
  cases:
  - dataset: cornell
    models: [grcnn, grattnet-3-7]
  - dataset: jacquard
    models: [grcnn, grattnet-3-7]
  repeats: 2
  device: cpu
  targets: {max_overhead_percent: 10, min_speedup_vs_reference: 3, min_fast_agreement: 0.95, pipeline_claim: t3.grattnet.cornell.time}
simulation:
  objects: [1, 5, 10, 15]
  trials: 10
  chunk: 1
  seed: 1000
  policies: [grattnet-3-7, heuristic]
  policy_scale: pixels
rehearsal: true
