# Default preset "smoke": small SYNTHETIC data, reduced resolution and width, runs on 2 CPU cores.
# Every number it produces is synthetic and labelled so; it shows the pipeline works end to end,
# not a reproduction of the paper's numbers (config/paper.yaml is the paper's protocol,
# config/cpu.yaml a larger CPU run whose numbers decide something).
preset: smoke

datasets:
  synthetic-cornell:
    format: cornell
    source: synthetic
    crop_size: 224
    synthetic: {n_images: 45, views_per_object: 3, seed: 11}
  synthetic-jacquard:
    format: jacquard
    source: synthetic
    crop_size: 320          # the whole (synthetic, 320 px) image, resized to the input
    jacquard_depth: perfect
    synthetic: {n_images: 45, size: 320, views_per_object: 3, seed: 12}
  synthetic-multi:
    format: multi
    source: synthetic
    crop_size: 320
    synthetic: {n_images: 20, seed: 13}

# Named splits; each experiment says which it uses.
splits:
  image: {mode: image, k: 2, seed: 0, test_fraction: 0.2}
  object: {mode: object, k: 2, seed: 0, test_fraction: 0.2}

models:
  grcnn: {name: grcnn}
  grattnet-3-7: {name: grattnet, kernels: [3, 7], variant: paper, gate: softmax}
  grattnet-5-7: {name: grattnet, kernels: [5, 7], variant: paper, gate: softmax}
  ggcnn: {name: ggcnn, width_mult: 1.0}  # GG-CNN is small (62k parameters): full width even here

training:
  width_mult: 0.25
  input_size: 96
  # 6 x 8 batches of 8 with a one-cycle rate. At 6 x 16 the default run took 18 min 23 s on a 2 GHz AVX2-only EPYC,
  # 16 trainings being 60% of its job time (docs/cpu-avx2/default-run_*.csv); half the batches is meant to hold 15 min
  epochs: 6
  batches_per_epoch: 8
  batch_size: 8
  lr: 0.001
  lr_schedule: onecycle
  augment: true
  bf16: auto                # bf16 only where the CPU runs it natively (AMX, AVX512-BF16)
  channels_last: false
  width_target: scale150    # min(opening / 150, 1), consistent with the x150 decoder (public: the paper's code)
  peak_distance: scaled     # 20 px at 224, scaled with the input (public: 20 px at any size)
  resources: {threads: 1, gpu: 0, mem_mb: 3000, runtime: 30}

# What to train and evaluate: dataset x split x model x fold x seed.
experiments:
  - dataset: synthetic-cornell
    splits: [image, object]
    models: [grcnn, grattnet-3-7, grattnet-5-7]
    folds: [0, 1]
    seeds: [0]
  - dataset: synthetic-cornell
    splits: [image]
    models: [ggcnn]
    folds: [0, 1]
    seeds: [0]
  - dataset: synthetic-jacquard
    splits: [image]
    models: [grcnn, grattnet-5-7]
    folds: [0]
    seeds: [0]

# Models trained on one dataset, evaluated on another (the paper's multi-object Cornell test).
transfer:
  - train_dataset: synthetic-cornell
    split: image
    evaluate_dataset: synthetic-multi
    models: [grattnet-3-7]
    folds: [0]
    seeds: [0]

evaluation:
  num_grasps: 1
  iou_threshold: 0.25
  max_angle_deg: 30.0
  protocol: exact           # float geometry, exact polygon IoU (public: the public loaders; docs/reference/conventions.md)
  also_protocols: [foreground]  # the same, cropped where the depth shows objects: a crop that knows no labels

# Each case times the best-on-validation checkpoint of the model's first run on that dataset, on the
# dataset's own images at its own preprocessing.
timing:
  cases:
    - {dataset: synthetic-cornell, models: [grcnn, grattnet-3-7, ggcnn]}
    - {dataset: synthetic-jacquard, models: [grattnet-5-7]}
  repeats: 10
  device: cpu
  targets: {max_overhead_percent: 10, min_speedup_vs_reference: 3, min_fast_agreement: 0.95,
            pipeline_claim: t3.grattnet.cornell.time}

simulation:
  objects: [1, 5, 10, 15]
  trials: 2
  chunk: 1
  seed: 100
  policies: [heuristic, grattnet-3-7]  # grattnet-3-7: the best checkpoint of its first run (synthetic-trained)
  policy_scale: metric                 # crop the frame to the training crop's size in metres
