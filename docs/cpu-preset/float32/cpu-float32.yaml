preset: cpu-float32
datasets:
  cpu-cornell:
    format: cornell
    source: synthetic
    crop_size: 224
    synthetic:
      n_images: 640
      views_per_object: 4
      seed: 31
  cpu-multi:
    format: multi
    source: synthetic
    crop_size: 168
    synthetic:
      n_images: 100
      seed: 33
splits:
  object:
    mode: object
    k: 5
    seed: 0
    test_fraction: 0.25
models:
  grcnn:
    name: grcnn
  grattnet-3-7:
    name: grattnet
    kernels:
    - 3
    - 7
    variant: paper
    gate: softmax
  ggcnn:
    name: ggcnn
    width_mult: 1.0
training:
  width_mult: 0.5
  input_size: 64
  epochs: 30
  batches_per_epoch: 30
  batch_size: 8
  lr: 0.001
  lr_schedule: onecycle
  augment: true
  bf16: false
  channels_last: true
  width_target: scale150
  peak_distance: scaled
  resources:
    threads: 1
    gpu: 0
    mem_mb: 4000
    runtime: 120
experiments:
- dataset: cpu-cornell
  splits:
  - object
  models:
  - grcnn
  - grattnet-3-7
  folds:
  - 0
  seeds:
  - 0
  - 1
  - 2
- dataset: cpu-cornell
  splits:
  - object
  models:
  - ggcnn
  folds:
  - 0
  seeds:
  - 0
transfer:
- train_dataset: cpu-cornell
  split: object
  evaluate_dataset: cpu-multi
  models:
  - grcnn
  - grattnet-3-7
  folds:
  - 0
  seeds:
  - 0
  - 1
  - 2
evaluation:
  num_grasps: 1
  iou_threshold: 0.25
  max_angle_deg: 30.0
  protocol: exact
  also_protocols:
  - foreground
timing:
  cases:
  - dataset: cpu-cornell
    models:
    - grcnn
    - grattnet-3-7
    - ggcnn
  repeats: 20
  device: cpu
  targets:
    max_overhead_percent: 10
    min_speedup_vs_reference: 3
    min_fast_agreement: 0.95
    pipeline_claim: t3.grattnet.cornell.time
simulation:
  objects:
  - 1
  - 5
  - 10
  - 15
  trials: 20
  chunk: 5
  seed: 500
  policies:
  - heuristic
  - grattnet-3-7
  - grcnn
  policy_scale: metric
