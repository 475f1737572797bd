# The paper's protocol on the real datasets (GPU work: 1,000+ jobs, about 430 full trainings; see the
# README's table of presets, and config/paper-core.yaml for the smallest run that checks the headline claims).
#   snakemake --profile profiles/slurm --workflow-profile none --configfile config/paper.yaml
# (or `snakemake --cores N --configfile config/paper.yaml` on one GPU machine)
# Cornell and multi-object Cornell are downloaded and verified (config/datasets.yaml); Jacquard needs
# registration and is placed by hand under resources/datasets/jacquard (its layout is then verified).
# Cornell's object-wise split needs z.txt (see config/datasets.yaml: it is placed by hand).
preset: paper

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
  object-5fold: {mode: object, k: 5, seed: 0, test_fraction: 0.0}  # objects from Cornell's z.txt
  # GR-ConvNet train_network.py defaults (--split 0.9, no --ds-shuffle): the *_grasps.txt files sorted,
  # the first 90% (floor) train, the last 10% validate, no shuffle, no test part. One fold.
  public-order: {mode: ordered, train_fraction: 0.9}

models:
  grcnn: {name: grcnn}
  ggcnn: {name: ggcnn, input_size: 300, width_target: scale150}   # dougsm/ggcnn: 300 px, width clip(0, 150) / 150
  grattnet-3-5: {name: grattnet, kernels: [3, 5], variant: paper, gate: softmax}
  grattnet-3-7: {name: grattnet, kernels: [3, 7], variant: paper, gate: softmax}
  grattnet-5-7: {name: grattnet, kernels: [5, 7], variant: paper, gate: softmax}
  grattnet-3-5-7: {name: grattnet, kernels: [3, 5, 7], variant: paper, gate: softmax}
  grattnet-3-7-released: {name: grattnet, kernels: [3, 7], variant: released, gate: softmax}
  grattnet-3-7-sigmoid: {name: grattnet, kernels: [3, 7], variant: paper, gate: sigmoid}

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
  # Table 2 and Table 3: every kernel pair and the baselines, both Cornell splits, five folds, five runs.
  - dataset: cornell
    splits: [image-5fold, object-5fold]
    models: [grcnn, ggcnn, grattnet-3-5, grattnet-3-7, grattnet-5-7, grattnet-3-5-7, grattnet-3-7-released, grattnet-3-7-sigmoid]
    folds: [0, 1, 2, 3, 4]
    seeds: [0, 1, 2, 3, 4]
  # Table 2 and Table 4: Jacquard in the public code's order (first 90% train, last 10% validate), five runs.
  - dataset: jacquard
    splits: [public-order]
    models: [grcnn, ggcnn, grattnet-3-5, grattnet-3-7, grattnet-5-7, grattnet-3-5-7]
    folds: [0]
    seeds: [0, 1, 2, 3, 4]

transfer:
  # "we tested the proposed method on the Multi-Cornell dataset and achieved an accuracy of 89.2%"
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
    - {dataset: cornell, models: [grcnn, ggcnn, grattnet-3-7, grattnet-5-7]}
    - {dataset: jacquard, models: [grcnn, grattnet-3-7, grattnet-5-7]}
  repeats: 100
  device: cuda
  targets: {max_overhead_percent: 10, min_speedup_vs_reference: 3, min_fast_agreement: 0.95,
            pipeline_claim: t3.grattnet.cornell.time}

simulation:
  objects: [1, 5, 10, 15]
  trials: 50
  chunk: 5
  seed: 1000
  policies: [grattnet-3-7, grcnn, heuristic]  # each CNN: the best-on-validation checkpoint of its first run
  policy_scale: pixels  # Cornell's metric scale is not recorded here (set datasets.cornell.metres_per_pixel for 'metric')
