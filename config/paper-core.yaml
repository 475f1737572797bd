# The smallest run that checks the paper's headline claims on the real datasets (GPU work; see the README's table
# of presets): GR-AttNet 3x3+7x7 and GR-CNN on Cornell image-wise (5 folds x 1 seed), both on Jacquard once (the
# public code's order), the multi-object transfer, timing on CUDA, and Table 5 with GR-AttNet and the heuristic.
#   snakemake --profile profiles/slurm --workflow-profile none --configfile config/paper-core.yaml
preset: paper-core

datasets:
  cornell:
    format: cornell
    source: download
    manifest_name: cornell
    crop_size: 224          # GR-ConvNet: a 224x224 crop centred on the ground truth, no resize
    expected_images: 885
  jacquard:
    format: jacquard
    source: manual
    manifest_name: jacquard
    crop_size: 1024         # the whole 1024x1024 image, resized to the input size (public loader)
    jacquard_depth: perfect # the public loader reads *_perfect_depth.tiff
    min_images: 53500       # documented lower bound: the paper's "54,000 RGB-D images" read as rounded to the nearest thousand (config/datasets.yaml)
  multi-cornell:
    format: multi
    source: download
    manifest_name: multi-cornell
    crop_size: 480          # the paper does not say; the full image height, resized to the input
    expected_images: 96
    expected_rectangles: 2904

splits:
  image-5fold: {mode: image, k: 5, seed: 0, test_fraction: 0.0}    # "five-fold cross-validation is adopted"
  # GR-ConvNet train_network.py defaults (--split 0.9, no --ds-shuffle): the *_grasps.txt files sorted,
  # the first 90% (floor) train, the last 10% validate, no shuffle, no test part. One fold.
  public-order: {mode: ordered, train_fraction: 0.9}

models:
  grcnn: {name: grcnn}
  grattnet-3-7: {name: grattnet, kernels: [3, 7], variant: paper, gate: softmax}

training:
  width_mult: 1.0
  input_size: 224
  epochs: 50
  batches_per_epoch: 1000
  batch_size: 8
  lr: 0.001
  lr_schedule: constant
  augment: true
  bf16: false
  channels_last: false
  width_target: public      # GR-ConvNet's data code: clip(opening, 0, 112) / 112 at 224 (what the paper trained with)
  peak_distance: public     # 20 px
  resources: {threads: 4, gpu: 1, mem_mb: 16000, runtime: 720}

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
  protocol: public          # the public loaders (skimage resize, int-cast ground truth, raster IoU): the paper's numbers come from that code
  also_protocols: [exact, foreground]  # reported beside it (protocol_sensitivity; foreground: a label-free crop)
  # What each evaluate and baseline job asks the scheduler for (grasprepro.plan.resources): runtime + ceil(images read
  # x s_per_image / 60) minutes. evaluate: docs/rehearsal/overheads.json measured up to 3.3 CPU s per 1024 px Jacquard
  # image (both checkpoints, three protocols), 5.0 leaves room: Jacquard's 5,350 validation images -> 476 min.
  # baseline: it reads the fold's training images too (about 0.03 s each measured, 0.1 for the evaluated ones,
  # 0.15 with the file reads of a shared file system): Jacquard's 53,500 -> 144 min.
  resources:
    evaluate: {mem_mb: 2000, runtime: 30, s_per_image: 5.0}
    baseline: {mem_mb: 2000, runtime: 10, s_per_image: 0.15}

timing:
  cases:
    - {dataset: cornell, models: [grcnn, grattnet-3-7]}
    - {dataset: jacquard, models: [grcnn, grattnet-3-7]}
  repeats: 100
  device: cuda
  targets: {max_overhead_percent: 10, min_speedup_vs_reference: 3, min_fast_agreement: 0.95,
            pipeline_claim: t3.grattnet.cornell.time}

simulation:
  objects: [1, 5, 10, 15]
  trials: 50
  chunk: 5
  seed: 1000
  policies: [grattnet-3-7, heuristic]
  policy_scale: pixels  # Cornell's metric scale is not recorded here (set datasets.cornell.metres_per_pixel for 'metric')
