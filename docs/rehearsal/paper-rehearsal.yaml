# REHEARSAL of config/paper.yaml, written by `grasprepro rehearsal config/paper.yaml`: do not edit, regenerate.
# The same DAG (rules, wildcards, experiments, models, splits, folds, seeds, transfers, timing cases,
# simulation policies and chunks) on small SYNTHETIC stand-ins of the real datasets, at minimal budgets and
# at the real width and input size: it shows the protocol runs end to end before GPU-hours are spent on it.
# Every number it produces is synthetic; tables and the audit label it 'rehearsal (synthetic)' and give no verdict.
#   snakemake --cores N --configfile <this file>      (results under results/paper-rehearsal/)
# Changes from the original:
#   - preset: paper-rehearsal (was paper); rehearsal: true
#   - datasets.cornell: synthetic cornell-format stand-in of 10 images (PCD files, *cpos/*cneg.txt and z.txt, ids from pcd0100 as the real set's, 2 views per object) in resources/datasets/rehearsal-cornell (was source download, manifest_name cornell, expected_images 885 dropped)
#   - datasets.jacquard: synthetic jacquard-format stand-in of 4 images (object folders with RGB, perfect and stereo depth, 2 views per object) in resources/datasets/rehearsal-jacquard (was source manual, manifest_name jacquard, min_images 53500 dropped)
#   - datasets.multi-cornell: synthetic multi-format stand-in of 4 images (multi-object scenes in the grasp_multiObject layout: rgbd/ and annotations/) in resources/datasets/rehearsal-multi-cornell (was source download, manifest_name multi-cornell, expected_images 96, expected_rectangles 2904 dropped)
#   - training.epochs: 1 (was 50)
#   - training.batches_per_epoch: 1 (was 1000)
#   - training.batch_size: 1 (was 8; the memory of a full batch is measured on a GPU: scripts/gpu-check.sh)
#   - training.resources.threads: 1 (was 4)
#   - training.resources.gpu: 0 (was 1)
#   - training.resources.runtime: 60 (was 720)
#   - timing.repeats: 2 (was 100)
#   - timing.device: cpu (was cuda; the rehearsal's timings say nothing of a GPU)
#   - simulation.trials: 10, chunk: 1 (was 50 in chunks of 5: the same 10 chunk job(s) per policy and number of objects, 1 trial each)
#   - kept: experiments, transfer, splits, models (each one's input_size and width_target), training width_mult, input_size and recipe, evaluation, timing cases and targets, simulation objects, seed and policies
preset: paper-rehearsal
datasets:
  cornell:
    format: cornell
    source: synthetic
    folder: rehearsal-cornell
    crop_size: 224
    rehearsal: true
    synthetic: {n_images: 10, seed: 2000, views_per_object: 2}
  jacquard:
    format: jacquard
    source: synthetic
    folder: rehearsal-jacquard
    crop_size: 1024
    rehearsal: true
    jacquard_depth: perfect
    synthetic: {n_images: 4, seed: 2001, views_per_object: 2, size: 1024}
  multi-cornell:
    format: multi
    source: synthetic
    folder: rehearsal-multi-cornell
    crop_size: 480
    rehearsal: true
    synthetic: {n_images: 4, seed: 2002}
splits:
  image-5fold: {mode: image, k: 5, seed: 0, test_fraction: 0.0}
  object-5fold: {mode: object, k: 5, seed: 0, test_fraction: 0.0}
  public-order: {mode: ordered, train_fraction: 0.9}
models:
  grcnn: {name: grcnn}
  ggcnn: {name: ggcnn, input_size: 300, width_target: scale150}
  grattnet-3-5:
    name: grattnet
    kernels: [3, 5]
    variant: paper
    gate: softmax
  grattnet-3-7:
    name: grattnet
    kernels: [3, 7]
    variant: paper
    gate: softmax
  grattnet-5-7:
    name: grattnet
    kernels: [5, 7]
    variant: paper
    gate: softmax
  grattnet-3-5-7:
    name: grattnet
    kernels: [3, 5, 7]
    variant: paper
    gate: softmax
  grattnet-3-7-released:
    name: grattnet
    kernels: [3, 7]
    variant: released
    gate: softmax
  grattnet-3-7-sigmoid:
    name: grattnet
    kernels: [3, 7]
    variant: paper
    gate: sigmoid
training:
  width_mult: 1.0
  input_size: 224
  epochs: 1
  batches_per_epoch: 1
  batch_size: 1
  lr: 0.001
  lr_schedule: constant
  augment: true
  bf16: false
  channels_last: false
  width_target: public
  peak_distance: public
  resources: {threads: 1, gpu: 0, mem_mb: 16000, runtime: 60}
experiments:
- dataset: cornell
  splits: [image-5fold, object-5fold]
  models: [grcnn, ggcnn, grattnet-3-5, grattnet-3-7, grattnet-5-7, grattnet-3-5-7, grattnet-3-7-released, grattnet-3-7-sigmoid]
  folds: [0, 1, 2, 3, 4]
  seeds: [0, 1, 2, 3, 4]
- dataset: jacquard
  splits: [public-order]
  models: [grcnn, ggcnn, grattnet-3-5, grattnet-3-7, grattnet-5-7, grattnet-3-5-7]
  folds: [0]
  seeds: [0, 1, 2, 3, 4]
transfer:
- train_dataset: cornell
  split: image-5fold
  evaluate_dataset: multi-cornell
  models: [grcnn, grattnet-3-7]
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
    models: [grcnn, ggcnn, grattnet-3-7, grattnet-5-7]
  - dataset: jacquard
    models: [grcnn, grattnet-3-7, grattnet-5-7]
  repeats: 2
  device: cpu
  targets: {max_overhead_percent: 10, min_speedup_vs_reference: 3, min_fast_agreement: 0.95, pipeline_claim: t3.grattnet.cornell.time}
simulation:
  objects: [1, 5, 10, 15]
  trials: 10
  chunk: 1
  seed: 1000
  policies: [grattnet-3-7, grcnn, heuristic]
  policy_scale: pixels
rehearsal: true
