# The numbers that "GR-AttNet: Robotic grasping with lightweight spatial attention
# mechanism" (Zhou et al., PLoS One 2025) claims and that the harness can check.
#
# Each claim:
#   id        stable identifier: <table or section>.<model>.<dataset>.<quantity>
#   table     where the number is printed ("Table 3", "Abstract", "Conclusion", ...)
#   quantity  what the number measures
#   model     the architecture, as grasprepro names it: grattnet (GR-AttNet), grcnn (GR-CNN), ggcnn (GG-CNN)
#   dataset   cornell, jacquard, multi-cornell, simulation, or "-" (none)
#   claimed   the number in `unit`; null only where the text gives an interval and
#             the point value is printed in a table the text does not reproduce
#   unit      percent, ms, params, count or rank (1: the first; the highest, or for an error the lowest)
#   number    how `claimed` (and `interval`, `trials`, `objects`) was obtained: `stated` (printed
#             in the `source` sentence) or {derived: how it was derived from stated numbers}
#   source    the sentence of the paper's text the number comes from, verbatim
#             (the tables themselves are not in the text; the sentence that states
#             the table's number is quoted instead)
#   checks    the audit checks that apply:
#               params     parameter count of the architecture (data-free)
#               wilson     Wilson 95% interval recomputed and its n back-solved (data-free)
#               halfwidth  Wilson half-width at `factor` times the trials (data-free)
#               bound      a stated bound compared with the paper's own numbers in `refs`
#                          (data-free) and later with measurements
#               paired     could the difference between two accuracy claims (`refs`) be
#                          significant at the paper's sample size (`images`)? (data-free: the
#                          number of images it amounts to and the best-case exact McNemar p, with
#                          each image scored once and with `runs` runs' scorings pooled; with data:
#                          the paired test on the harness's per-image results)
#               accuracy   rectangle-metric accuracy on a dataset (needs data)
#               timing     inference latency (needs a measurement)
#               simulation grasp trials in a simulator (needs the simulation)
#             and the checks of the paper's released evidence (paper_tables/released/; every preset runs them):
#               log_accuracy  the accuracy against the authors' training log of its kernels: best epoch, last
#                          epoch, mean of the last 10, each with its Wilson interval at the log's n, the gap
#                          between them (selection on the validation set), and whether the number can be a
#                          count (or a mean of counts) of the log's validation images
#               log_ranking  the kernel combinations ranked by `fact` (accuracy, mean squared error) in the
#                          logs, and whether the logs' validation images can separate the top two
#               log_protocol a protocol `fact` (folds, runs, images) against the logs and the scripts
#               object_list  a dataset `fact` (images, annotations, objects) against the Cornell object list
#   conditions  what the claim implies, one entry per condition, each with its `basis` (stated:
#             the paper says so; derived: follows from what it says; assumed: the paper is silent
#             and this is the harness's reading; reconstructed: rests on code the authors did not
#             publish, rebuilt here) and its `reason`; a `value` (null: the paper leaves it open, so
#             it is not compared; a list: any of these). architecture, kernels, dataset and
#             device_class take their value from the claim's model, kernels, dataset and
#             device_class keys. A result gets a verdict only when every condition its check
#             compares matches (accuracy: architecture, variant, kernels, width, input_size,
#             dataset, dataset_images (at least), data_source, split_mode, folds, train_share (the
#             nominal share of the labelled images a run trains on), protocol, iou_threshold,
#             angle_limit, grasps_scored (the rectangle metric), scoring (which checkpoint on which
#             part: val_best, val_last, test_best, test_last), weights, runs; timing: the same less
#             the split, protocol, metric, scoring and runs, plus device_class,
#             device_model and the FLOPs at the measured size; simulation: architecture, weights, data_source, simulator);
#             otherwise it is "not comparable" and the row names each difference.
# Optional keys:
#   interval    [lo, hi] the claimed interval (same unit)
#   resolution  the step the number is printed to (derived from its printed digits:
#               2.8M -> 100000 params; 79.7% -> 0.1)
#   kernels     the attention kernel sizes of the GR-AttNet variant the claim is about
#   variants    architecture variants to count parameters for: paper (5 residual
#               blocks, matching the counts the paper prints) and released (3
#               residual blocks, as the released network.py and the paper's text)
#   trials      the number of trials the paper says the number rests on
#   objects     objects per simulation trial
#   refs        ids of the claims a halfwidth, bound or paired check is computed from
#   factor      the trials multiplier of a halfwidth claim
#   bound       lower (the claim says "more than") or upper ("at most")
#   tolerance   timing: {value: the relative tolerance, reason: why}; the harness's choice, not
#               the paper's (a bound claim needs none)
#   measures    timing: pipeline (the whole Python inference pipeline) or kernel (the
#               network's forward pass, "GPU kernel time")
#   device_class  timing: the device the claim implies (gpu | cpu); its condition's reason says why
#   images      paired: the numbers of images the two accuracies may rest on, each
#               {count, basis (stated | derived | assumed), reason}; the check is shown under each
#   fact        a released check's subject: log_ranking ranks by accuracy or mean squared error;
#               log_protocol reads folds, runs or images; object_list reads images, annotations or objects
#
# `shared` holds condition entries several claims use (YAML anchors), so each reason is written once.

shared:
  architecture_grattnet: &arch_grattnet
    basis: reconstructed
    reason: "GR-AttNet, the paper's network. Its attention module's body is not released (the released network.py, zsliu0304/GR-AttNet@20a9137, leaves it empty); the harness's is taken from that file at 06f1e49 (a commit no longer on the repository's branch), with the assumptions listed in grasprepro/models/grattnet.py."
  architecture_grcnn: &arch_grcnn
    basis: stated
    reason: "GR-CNN (Kumra et al.'s GR-ConvNet), the network of the public GR-ConvNet code."
  architecture_ggcnn: &arch_ggcnn
    basis: stated
    reason: "GG-CNN (Morrison et al.), the network of the public GG-CNN code."
  variant_grattnet: &variant_grattnet
    value: [paper, released]
    basis: reconstructed
    reason: "The paper's text describes three residual blocks (the released file's, variant 'released'); its printed parameter counts need GR-CNN's five (variant 'paper'). Which one the paper trained is not established, so either is accepted; both rest on the reconstructed attention body."
  kernels_named: &kernels_named
    basis: stated
    reason: "The sentence names the kernel pair."
  kernels_table3: &kernels_table3
    basis: derived
    reason: "Table 3's 98.1% and 2.8M are Table 2's figures for kernels 3x3 + 7x7, the pair the paper selects."
  kernels_open: &kernels_open
    basis: stated
    reason: "The paper does not say which kernel pair this number was measured with."
  width_full: &width_full
    value: 1.0
    basis: derived
    reason: "The paper's networks are the full networks: its parameter counts (2.8M, 3.1M, 1.9M) are those at width multiplier 1; a narrower network is another model."
  input_224_grcnn: &input_224_grcnn
    value: 224
    basis: stated
    reason: "GR-CNN \"crops the depth images into squares and then resizes them to a resolution of 224 × 224 pixels\"."
  input_224_grattnet: &input_224_grattnet
    value: 224
    basis: assumed
    reason: "The paper states GR-CNN's 224 × 224 input and builds GR-AttNet on GR-CNN's pipeline (its train.py uses GR-ConvNet's data code); GR-AttNet's own input size is not stated."
  input_300_ggcnn: &input_300_ggcnn
    value: 300
    basis: assumed
    reason: "The 73% is cited from Morrison et al.; the public GG-CNN code trains and evaluates at 300 x 300 depth images. This paper states no input size for it."
  dataset_named: &dataset_named
    basis: stated
    reason: "The sentence names the dataset."
  dataset_table4: &dataset_table4
    basis: derived
    reason: "Table 4 is the Jacquard table; the sentence's times are set beside it."
  images_cornell: &images_cornell
    value: 885
    basis: derived
    reason: "the whole labelled Cornell set: the public code's file list holds 885 labelled images (the paper states 1,035 images in all); a subset is another dataset"
  images_jacquard: &images_jacquard
    value: 53500
    basis: derived
    reason: "the whole Jacquard set: the paper states 54,000 images, read as rounded to the nearest thousand; a subset is another dataset"
  images_multi: &images_multi
    value: 96
    basis: derived
    reason: "the whole multi-object Cornell set: its 96 annotated scenes; a subset is another dataset"
  images_open: &images_open
    value: null
    basis: stated
    reason: "the paper does not say on which dataset's images this was measured"
  real_data: &real_data
    value: real
    basis: stated
    reason: "The paper's numbers are measured on the real dataset, not on synthetic images."
  real_images_timing: &real_images_timing
    value: real
    basis: assumed
    reason: "The paper times 'in practical testing' without saying on which images; read as the dataset's own images."
  split_cornell: &split_cornell
    value: [image, object, sequential]
    basis: stated
    reason: "\"five-fold cross-validation is adopted\" on Cornell; whether the folds are cut by image or by object is not stated, so every k-fold split mode is accepted (not 'ordered', the public code's single 90/10 cut)."
  split_jacquard: &split_jacquard
    value: [ordered]
    basis: assumed
    reason: "The paper gives no split for Jacquard; assumed: the public GR-ConvNet code's default (files sorted, the first 90% train, the rest validate), as the paper preset runs it."
  split_open: &split_open
    value: null
    basis: stated
    reason: "The paper does not state the split behind this number."
  folds_cornell: &folds_cornell
    value: 5
    basis: stated
    reason: "\"five-fold cross-validation is adopted\" on Cornell."
  train_share_cornell: &train_share_cornell
    value: 0.8
    basis: derived
    reason: "Five-fold cross-validation of the labelled set: each run trains on four folds (80% of the images) and is scored on the fifth; a test part held out first leaves each run less to train on."
  folds_jacquard: &folds_jacquard
    value: 1
    basis: assumed
    reason: "The paper gives no split for Jacquard; assumed: the public GR-ConvNet code's single cut (one fold)."
  train_share_jacquard: &train_share_jacquard
    value: 0.9
    basis: assumed
    reason: "The paper gives no split for Jacquard; assumed: the public GR-ConvNet code's default (--split 0.9: the first 90% of the sorted files train, the rest validate)."
  folds_open: &folds_open
    value: null
    basis: stated
    reason: "The paper does not state the split behind this number."
  train_share_open: &train_share_open
    value: null
    basis: stated
    reason: "The paper does not state the split behind this number."
  iou_025: &iou_025
    value: 0.25
    basis: stated
    reason: "\"The Jaccard index between the predicted grasping rectangle and the actual grasping rectangle is greater than 0.25.\""
  angle_30: &angle_30
    value: 30
    basis: stated
    reason: "\"The difference between the predicted grasping angle and the actual grasping angle is within 30°.\""
  top_1: &top_1
    value: 1
    basis: assumed
    reason: "The paper judges \"a grasping prediction\"; assumed: the single best grasp, as the public GR-ConvNet evaluation scores it (calculate_iou_match, no_grasps=1), which GR-AttNet's train.py calls."
  scoring_val_best: &scoring_val_best
    value: val_best
    basis: assumed
    reason: "The public code reports the best validation accuracy over all epochs, scored on the fold that selected it; the paper describes no test part. Assumed: that number (best-on-validation checkpoint, validation fold); a test part's scoring is another quantity."
  scoring_transfer: &scoring_transfer
    value: test_best
    basis: assumed
    reason: "The paper does not say which checkpoint it tested; assumed: the Cornell-trained network's best-on-validation checkpoint, scored on the multi-object images, none of which it trained on."
  scoring_open: &scoring_open
    value: null
    basis: stated
    reason: "A cited number: which checkpoint and images it was scored on is the cited paper's choice, not stated here."
  protocol_public: &protocol_public
    value: public
    basis: assumed
    reason: "GR-AttNet's train.py evaluates with the public GR-ConvNet data code and rectangle metric; assumed: the 'public' protocol (the public loaders' geometry and raster IoU), not the exact polygon IoU."
  weights_trained: &weights_trained
    value: [trained_here, released]
    basis: derived
    reason: "A trained network: trained on the dataset by this harness, or the released weights; an untrained network says nothing about the paper's number."
  runs_five: &runs_five
    value: 5
    basis: assumed
    reason: "\"Each convolution kernel combination is tested through five independent experiments, and the results are averaged.\" Read as five repetitions (seeds) of the whole protocol; if the five experiments are the five folds of the cross-validation, one seed matches instead. The paper does not say which."
  runs_open: &runs_open
    value: null
    basis: stated
    reason: "The paper does not say how many runs this number averages."
  device_gpu: &device_gpu
    basis: assumed
    reason: "The paper names no hardware. It compares its times with GR-ConvNet's GPU kernel time, and its repository (zsliu0304/GR-AttNet) ships TensorRT scripts (benchmark_trt.py, trt_fp16.py), which run on NVIDIA GPUs."
  device_gpu_kumra: &device_gpu_kumra
    basis: stated
    reason: "The paper: the 20 ms reported by Kumra et al. refers to the GPU kernel time."
  device_model_open: &device_model_open
    value: null
    basis: stated
    reason: "The paper names no GPU model, so any device of the class is accepted; the verdict says the model is unstated."
  simulator_paper: &simulator_paper
    value: paper
    basis: stated
    reason: "The paper's own PyBullet simulation (its scene, gripper, objects and failure rules), which is not published; the harness's PyBullet world is another simulator."
  data_simulation: &data_simulation
    value: real
    basis: assumed
    reason: "The paper's simulation policy is its network trained on its real datasets (which one is not stated)."
  tolerance_10: &tolerance_10
    value: 0.1
    reason: "The harness's choice, not the paper's: the paper prints one time per model with no spread, repeat count or hardware; 10% allows for run-to-run variation of a median on one device."
  tolerance_about: &tolerance_about
    value: 0.25
    reason: "The harness's choice: the sentence says \"about 200 ms\", a rounded figure, so a wider band than for the exactly printed times."

  # Condition sets of whole checks (claims merge one with `<<:` and add their own entries).
  accuracy_grattnet: &accuracy_grattnet
    architecture: *arch_grattnet
    variant: *variant_grattnet
    width: *width_full
    input_size: *input_224_grattnet
    data_source: *real_data
    protocol: *protocol_public
    iou_threshold: *iou_025
    angle_limit: *angle_30
    grasps_scored: *top_1
    weights: *weights_trained
  accuracy_grcnn: &accuracy_grcnn
    architecture: *arch_grcnn
    width: *width_full
    input_size: *input_224_grcnn
    data_source: *real_data
    protocol: *protocol_public
    iou_threshold: *iou_025
    angle_limit: *angle_30
    grasps_scored: *top_1
    weights: *weights_trained
  timing_grattnet: &timing_grattnet
    architecture: *arch_grattnet
    variant: *variant_grattnet
    width: *width_full
    input_size: *input_224_grattnet
    data_source: *real_images_timing
    weights: *weights_trained
    device_model: *device_model_open
  timing_grcnn: &timing_grcnn
    architecture: *arch_grcnn
    width: *width_full
    input_size: *input_224_grcnn
    data_source: *real_images_timing
    weights: *weights_trained
    device_model: *device_model_open
  simulation_grattnet: &simulation_grattnet
    architecture: *arch_grattnet
    weights: *weights_trained
    data_source: *data_simulation
    simulator: *simulator_paper
  params_grattnet: &params_grattnet
    architecture: *arch_grattnet
    width: *width_full

claims:
  # --- Table 1: the datasets (the text before it describes Cornell) --------------
  - id: t1.cornell.images
    table: Table 1
    quantity: RGB-D images in the Cornell Grasping dataset
    model: "-"
    dataset: cornell
    claimed: 1035
    unit: count
    number: stated
    resolution: 1
    fact: images
    checks: [object_list, log_protocol]
    source: "The Cornell Grasping dataset is the most common benchmark dataset, containing 1,035 RGB-D images and 8,019 grasping annotations, covering 240 objects."

  - id: t1.cornell.annotations
    table: Table 1
    quantity: grasping annotations (rectangles) in the Cornell Grasping dataset
    model: "-"
    dataset: cornell
    claimed: 8019
    unit: count
    number: stated
    resolution: 1
    fact: annotations
    checks: [object_list]
    source: "The Cornell Grasping dataset is the most common benchmark dataset, containing 1,035 RGB-D images and 8,019 grasping annotations, covering 240 objects."

  - id: t1.cornell.objects
    table: Table 1
    quantity: objects in the Cornell Grasping dataset
    model: "-"
    dataset: cornell
    claimed: 240
    unit: count
    number: stated
    resolution: 1
    fact: objects
    checks: [object_list]
    source: "The Cornell Grasping dataset is the most common benchmark dataset, containing 1,035 RGB-D images and 8,019 grasping annotations, covering 240 objects."

  # --- Table 2: attention kernel pairs (five runs each, averaged) ---------------
  - id: t2.grattnet.k3-7.cornell.acc
    table: Table 2
    quantity: grasp detection accuracy (kernels 3x3 + 7x7)
    model: grattnet
    dataset: cornell
    claimed: 98.1
    unit: percent
    number: stated
    resolution: 0.1
    kernels: [3, 7]
    checks: [accuracy, log_accuracy]
    source: "Specifically, in the network architecture proposed in this paper, convolutional kernels of size 3 × 3 and 7 × 7 achieved the highest accuracy, reaching 98.1% on the Cornell Grasping Dataset, with only 2.8M parameters."
    conditions:
      <<: *accuracy_grattnet
      kernels: *kernels_named
      dataset: *dataset_named
      dataset_images: *images_cornell
      split_mode: *split_cornell
      folds: *folds_cornell
      train_share: *train_share_cornell
      scoring: *scoring_val_best
      runs: *runs_five

  - id: t2.grattnet.k3-7.params
    table: Table 2
    quantity: parameter count (kernels 3x3 + 7x7)
    model: grattnet
    dataset: "-"
    claimed: 2800000
    unit: params
    number: stated
    resolution: 100000
    kernels: [3, 7]
    variants: [paper, released]
    checks: [params]
    source: "Specifically, in the network architecture proposed in this paper, convolutional kernels of size 3 × 3 and 7 × 7 achieved the highest accuracy, reaching 98.1% on the Cornell Grasping Dataset, with only 2.8M parameters."
    conditions:
      <<: *params_grattnet
      kernels: *kernels_named

  - id: t2.grattnet.k5-7.jacquard.acc
    table: Table 2
    quantity: grasp detection accuracy (kernels 5x5 + 7x7)
    model: grattnet
    dataset: jacquard
    claimed: 95.1
    unit: percent
    number: stated
    resolution: 0.1
    kernels: [5, 7]
    checks: [accuracy]
    source: "On the Jacquard dataset, convolutional kernels of size 5 × 5 and 7 × 7 achieved the highest accuracy of 95.1%, but the number of parameters also increased to 3.1M."
    conditions:
      <<: *accuracy_grattnet
      kernels: *kernels_named
      dataset: *dataset_named
      dataset_images: *images_jacquard
      split_mode: *split_jacquard
      folds: *folds_jacquard
      train_share: *train_share_jacquard
      scoring: *scoring_val_best
      runs: *runs_five

  - id: t2.grattnet.k5-7.params
    table: Table 2
    quantity: parameter count (kernels 5x5 + 7x7)
    model: grattnet
    dataset: "-"
    claimed: 3100000
    unit: params
    number: stated
    resolution: 100000
    kernels: [5, 7]
    variants: [paper, released]
    checks: [params]
    source: "On the Jacquard dataset, convolutional kernels of size 5 × 5 and 7 × 7 achieved the highest accuracy of 95.1%, but the number of parameters also increased to 3.1M."
    conditions:
      <<: *params_grattnet
      kernels: *kernels_named

  - id: t2.grattnet.k3-7.rank.accuracy
    table: Table 2
    quantity: rank of kernels 3x3 + 7x7 among the kernel combinations by accuracy (1 = the highest)
    model: grattnet
    dataset: cornell
    claimed: 1
    unit: rank
    number: {derived: "rank 1 of the combinations: 'achieved the highest accuracy'"}
    resolution: 1
    kernels: [3, 7]
    fact: accuracy
    checks: [log_ranking]
    source: "Specifically, in the network architecture proposed in this paper, convolutional kernels of size 3 × 3 and 7 × 7 achieved the highest accuracy, reaching 98.1% on the Cornell Grasping Dataset, with only 2.8M parameters."

  - id: t2.grattnet.k3-7.rank.mse
    table: Table 2
    quantity: rank of kernels 3x3 + 7x7 among the kernel combinations by mean squared error (1 = the lowest)
    model: grattnet
    dataset: cornell
    claimed: 1
    unit: rank
    number: {derived: "rank 1 of the combinations: 'the lowest mean squared error'"}
    resolution: 1
    kernels: [3, 7]
    fact: mean squared error
    checks: [log_ranking]
    source: "Through in-depth analysis, we have determined that the combination of 3 × 3 and 7 × 7 convolutional kernels achieves the highest accuracy and the lowest mean squared error."

  - id: t2.grattnet.runs
    table: Table 2
    quantity: independent experiments per kernel combination, their results averaged
    model: grattnet
    dataset: "-"
    claimed: 5
    unit: count
    number: {derived: "'five independent experiments': 5"}
    resolution: 1
    fact: runs
    checks: [log_protocol]
    source: "Each convolution kernel combination is tested through five independent experiments, and the results are averaged."

  # --- Table 3: Cornell (five-fold cross-validation) ---------------------------
  - id: t3.cornell.folds
    table: Table 3
    quantity: folds of the cross-validation on Cornell
    model: "-"
    dataset: cornell
    claimed: 5
    unit: count
    number: {derived: "'five-fold cross-validation': 5 folds"}
    resolution: 1
    fact: folds
    checks: [log_protocol]
    source: "Due to the relatively small size of the Cornell dataset, five-fold cross-validation is adopted in this paper."

  - id: t3.grattnet.cornell.acc
    table: Table 3
    quantity: grasp detection accuracy
    model: grattnet
    dataset: cornell
    claimed: 98.1
    unit: percent
    number: stated
    resolution: 0.1
    kernels: [3, 7]
    checks: [accuracy, log_accuracy]
    source: "The GR-AttNet achieves an accuracy rate of 98.1%, which is higher than the baseline GR-CNN’s 97.7%."
    conditions:
      <<: *accuracy_grattnet
      kernels: *kernels_table3
      dataset: *dataset_named
      dataset_images: *images_cornell
      split_mode: *split_cornell
      folds: *folds_cornell
      train_share: *train_share_cornell
      scoring: *scoring_val_best
      runs: *runs_five

  - id: t3.grcnn.cornell.acc
    table: Table 3
    quantity: grasp detection accuracy
    model: grcnn
    dataset: cornell
    claimed: 97.7
    unit: percent
    number: stated
    resolution: 0.1
    checks: [accuracy]
    source: "The GR-AttNet achieves an accuracy rate of 98.1%, which is higher than the baseline GR-CNN’s 97.7%."
    conditions:
      <<: *accuracy_grcnn
      dataset: *dataset_named
      dataset_images: *images_cornell
      split_mode: *split_cornell
      folds: *folds_cornell
      train_share: *train_share_cornell
      scoring: *scoring_val_best
      runs: *runs_open

  - id: t3.ggcnn.cornell.acc
    table: Table 3
    quantity: grasp detection accuracy
    model: ggcnn
    dataset: cornell
    claimed: 73
    unit: percent
    number: stated
    resolution: 1
    checks: [accuracy]
    source: "Morrison’s GG-CNN [8] (Generative Grasping Convolutional Neural Network) was the first to map a depth image directly to pixel-wise grasp quality, angle, and width via a fully convolutional network, achieving 73% accuracy on the Cornell dataset."
    conditions:
      architecture: *arch_ggcnn
      width: *width_full
      input_size: *input_300_ggcnn
      dataset: *dataset_named
      dataset_images: *images_cornell
      data_source: *real_data
      split_mode: *split_open
      folds: *folds_open
      train_share: *train_share_open
      protocol: *protocol_public
      iou_threshold: *iou_025
      angle_limit: *angle_30
      grasps_scored: *top_1
      scoring: *scoring_open
      weights: *weights_trained
      runs: *runs_open

  - id: t3.grattnet.params
    table: Table 3
    quantity: parameter count
    model: grattnet
    dataset: "-"
    claimed: 2800000
    unit: params
    number: stated
    resolution: 100000
    kernels: [3, 7]
    variants: [paper, released]
    checks: [params]
    source: "In addition, compared with other large-scale networks, GR-AttNet has only 2.8M parameters."
    conditions:
      <<: *params_grattnet
      kernels: *kernels_table3

  - id: t3.grcnn.params
    table: Table 3
    quantity: parameter count
    model: grcnn
    dataset: "-"
    claimed: 1900000
    unit: params
    number: stated
    resolution: 100000
    variants: [paper]
    checks: [params]
    source: "[14] added early RGB-D fusion and residual bottlenecks to GG-CNN, boosting accuracy on the Cornell Grasping Dataset to 97.7% with only 1.9 M parameters."
    conditions:
      architecture: *arch_grcnn
      width: *width_full

  - id: t3.grattnet.cornell.time
    table: Table 3
    quantity: inference time per image
    model: grattnet
    dataset: cornell
    claimed: 148
    unit: ms
    number: stated
    resolution: 1
    kernels: [3, 7]
    tolerance: *tolerance_10
    measures: pipeline
    device_class: gpu
    checks: [timing]
    source: "In contrast, the method proposed in this paper only takes 148 ms and 163 ms to complete inference in practical testing."
    conditions:
      <<: *timing_grattnet
      kernels: *kernels_table3
      dataset: *dataset_named
      dataset_images: *images_cornell
      device_class: *device_gpu

  # --- Table 4: Jacquard --------------------------------------------------------
  - id: t4.grattnet.jacquard.acc
    table: Table 4
    quantity: grasp detection accuracy
    model: grattnet
    dataset: jacquard
    claimed: 94.9
    unit: percent
    number: stated
    resolution: 0.1
    checks: [accuracy]
    source: "GR-AttNet achieves an accuracy rate of 94.9%, which is also higher than the baseline GR-CNN’s 94.6%."
    conditions:
      <<: *accuracy_grattnet
      kernels: *kernels_open
      dataset: *dataset_named
      dataset_images: *images_jacquard
      split_mode: *split_jacquard
      folds: *folds_jacquard
      train_share: *train_share_jacquard
      scoring: *scoring_val_best
      runs: *runs_open

  - id: t4.grcnn.jacquard.acc
    table: Table 4
    quantity: grasp detection accuracy
    model: grcnn
    dataset: jacquard
    claimed: 94.6
    unit: percent
    number: stated
    resolution: 0.1
    checks: [accuracy]
    source: "GR-AttNet achieves an accuracy rate of 94.9%, which is also higher than the baseline GR-CNN’s 94.6%."
    conditions:
      <<: *accuracy_grcnn
      dataset: *dataset_named
      dataset_images: *images_jacquard
      split_mode: *split_jacquard
      folds: *folds_jacquard
      train_share: *train_share_jacquard
      scoring: *scoring_val_best
      runs: *runs_open

  - id: t4.grattnet.jacquard.time
    table: Table 4
    quantity: inference time per image
    model: grattnet
    dataset: jacquard
    claimed: 163
    unit: ms
    number: stated
    resolution: 1
    tolerance: *tolerance_10
    measures: pipeline
    device_class: gpu
    checks: [timing]
    source: "In contrast, the method proposed in this paper only takes 148 ms and 163 ms to complete inference in practical testing."
    conditions:
      <<: *timing_grattnet
      kernels: *kernels_open
      dataset: *dataset_table4
      dataset_images: *images_jacquard
      device_class: *device_gpu

  - id: t4.grcnn.time.reported
    table: Table 4
    quantity: inference time per image as reported by Kumra et al.
    model: grcnn
    dataset: jacquard
    claimed: 20
    unit: ms
    number: stated
    resolution: 1
    tolerance: *tolerance_10
    measures: kernel
    device_class: gpu
    checks: [timing]
    source: "Although the baseline method is theoretically capable of achieving an inference speed of 20 ms, we found that its actual running speed is about 200 ms in our tests."
    conditions:
      <<: *timing_grcnn
      dataset: *dataset_table4
      dataset_images: *images_jacquard
      device_class: *device_gpu_kumra

  - id: t4.grcnn.time.measured
    table: Table 4
    quantity: inference time per image as measured by the authors
    model: grcnn
    dataset: jacquard
    claimed: 200
    unit: ms
    number: stated
    resolution: 1
    tolerance: *tolerance_about
    measures: pipeline
    device_class: gpu
    checks: [timing]
    source: "Although the baseline method is theoretically capable of achieving an inference speed of 20 ms, we found that its actual running speed is about 200 ms in our tests."
    conditions:
      <<: *timing_grcnn
      dataset: *dataset_table4
      dataset_images: *images_jacquard
      device_class: *device_gpu

  - id: t4.latency_bound
    table: Section "GR-AttNet training results"
    quantity: latency bound for conveyor picking that GR-AttNet's inference time meets
    model: grattnet
    dataset: "-"
    claimed: 200
    unit: ms
    number: stated
    resolution: 1
    bound: upper
    refs: [t3.grattnet.cornell.time, t4.grattnet.jacquard.time]
    measures: pipeline
    device_class: gpu
    checks: [bound, timing]
    source: "As reported in Zeng [35] and Vidovič [36], a 200 ms vision-to-actuation latency is the upper bound for 0.5m/s conveyor picking to keep error < 10 mm."
    conditions:
      <<: *timing_grattnet
      kernels: *kernels_open
      dataset: *dataset_named
      dataset_images: *images_open
      device_class: *device_gpu

  # --- Paired comparisons: is a claimed improvement distinguishable at the paper's sample size? ---
  - id: t3.grattnet_vs_grcnn.cornell.paired
    table: Table 3
    quantity: GR-AttNet's improvement over GR-CNN on Cornell
    model: grattnet
    dataset: cornell
    claimed: 0.4
    unit: percent
    number: {derived: "98.1 - 97.7: the difference of the two stated accuracies"}
    resolution: 0.1
    refs: [t3.grattnet.cornell.acc, t3.grcnn.cornell.acc]
    images:
      - count: 1035
        basis: stated
        reason: "the paper's Cornell: \"containing 1,035 RGB-D images and 8,019 grasping annotations\"; five-fold cross-validation scores every image once per run"
      - count: 885
        basis: derived
        reason: "the labelled images the public code reads: its file list (pcd*cpos.txt) holds 885 images, ids 0100-0949 and 1000-1034; five-fold cross-validation scores each once per run"
    checks: [paired]
    source: "The GR-AttNet achieves an accuracy rate of 98.1%, which is higher than the baseline GR-CNN’s 97.7%."
    conditions:
      runs:
        value: 5
        basis: derived
        reason: "Table 3's 98.1% is Table 2's figure, an average of five independent experiments; the pooled reading takes each image as scored once per run"

  - id: t4.grattnet_vs_grcnn.jacquard.paired
    table: Table 4
    quantity: GR-AttNet's improvement over GR-CNN on Jacquard
    model: grattnet
    dataset: jacquard
    claimed: 0.3
    unit: percent
    number: {derived: "94.9 - 94.6: the difference of the two stated accuracies"}
    resolution: 0.1
    refs: [t4.grattnet.jacquard.acc, t4.grcnn.jacquard.acc]
    images:
      - count: 5350
        basis: assumed
        reason: "the paper gives no split: the public GR-ConvNet code's validation part, the last 10% of the sorted files, as the paper presets take it (split 'ordered', train_fraction 0.9) of the at least 53,500 images they require (the paper's 54,000 read as rounded to the nearest thousand)"
    checks: [paired]
    source: "GR-AttNet achieves an accuracy rate of 94.9%, which is also higher than the baseline GR-CNN’s 94.6%."
    conditions:
      runs:
        value: 5
        basis: assumed
        reason: "not stated for Table 4; assumed: five runs, as Table 2's kernel experiments"

  # --- Multi-object Cornell ----------------------------------------------------
  - id: multicornell.grattnet.acc
    table: Section "GR-AttNet training results"
    quantity: grasp detection accuracy
    model: grattnet
    dataset: multi-cornell
    claimed: 89.2
    unit: percent
    number: stated
    resolution: 0.1
    checks: [accuracy]
    source: "Moreover, we tested the proposed method on the Multi-Cornell dataset [33] and achieved an accuracy of 89.2%, with some of the grasping results shown in Fig 6-8."
    conditions:
      <<: *accuracy_grattnet
      kernels: *kernels_open
      dataset: *dataset_named
      dataset_images: *images_multi
      split_mode: *split_open
      folds: *folds_open
      train_share: *train_share_open
      scoring: *scoring_transfer
      runs: *runs_open

  # --- Table 5: PyBullet simulation -----------------------------------------------
  - id: t5.sim.trials
    table: Table 5
    quantity: trials per case (1, 5, 10, 15 objects)
    model: grattnet
    dataset: simulation
    claimed: 50
    unit: count
    number: stated
    resolution: 1
    checks: [simulation]
    source: "In simulation, we conducted 50 trials for each of the four cases of grasping 1, 5, 10 and 15 objects."
    conditions:
      <<: *simulation_grattnet

  - id: t5.sim.1obj.success
    table: Table 5
    quantity: grasp success rate with its Wilson 95% interval (1 object)
    model: grattnet
    dataset: simulation
    claimed: 79.7
    interval: [68.1, 87.8]
    unit: percent
    number: stated
    resolution: 0.1
    trials: 50
    objects: 1
    checks: [wilson, simulation]
    source: "For single-object grasping, the success rate of 79.7% yields a 95% CI of [68.1%, 87.8%], indicating a relatively reliable performance."
    conditions:
      <<: *simulation_grattnet

  - id: t5.sim.5obj.success
    table: Table 5
    quantity: grasp success rate with its Wilson 95% interval (5 objects)
    model: grattnet
    dataset: simulation
    claimed: null
    interval: [72.8, 81.7]
    unit: percent
    number: stated
    resolution: 0.1
    trials: 50
    objects: 5
    checks: [wilson, simulation]
    source: "However, as the number of objects increases, the CIs widen significantly: for 5, 10, and 15 objects, the 95% CIs are [72.8%, 81.7%], [63.6%, 71.0%], and [40.4%, 45.2%], respectively."
    conditions:
      <<: *simulation_grattnet

  - id: t5.sim.10obj.success
    table: Table 5
    quantity: grasp success rate with its Wilson 95% interval (10 objects)
    model: grattnet
    dataset: simulation
    claimed: null
    interval: [63.6, 71.0]
    unit: percent
    number: stated
    resolution: 0.1
    trials: 50
    objects: 10
    checks: [wilson, simulation]
    source: "However, as the number of objects increases, the CIs widen significantly: for 5, 10, and 15 objects, the 95% CIs are [72.8%, 81.7%], [63.6%, 71.0%], and [40.4%, 45.2%], respectively."
    conditions:
      <<: *simulation_grattnet

  - id: t5.sim.15obj.success
    table: Table 5
    quantity: grasp success rate with its Wilson 95% interval (15 objects)
    model: grattnet
    dataset: simulation
    claimed: null
    interval: [40.4, 45.2]
    unit: percent
    number: stated
    resolution: 0.1
    trials: 50
    objects: 15
    checks: [wilson, simulation]
    source: "However, as the number of objects increases, the CIs widen significantly: for 5, 10, and 15 objects, the 95% CIs are [72.8%, 81.7%], [63.6%, 71.0%], and [40.4%, 45.2%], respectively."
    conditions:
      <<: *simulation_grattnet

  - id: t5.sim.halfwidth_4x
    table: Section "Simulation results"
    quantity: Wilson 95% half-width with four times the trials
    model: grattnet
    dataset: simulation
    claimed: 5.6
    unit: percent
    number: stated
    resolution: 0.1
    factor: 4
    refs: [t5.sim.1obj.success, t5.sim.5obj.success, t5.sim.10obj.success, t5.sim.15obj.success]
    checks: [halfwidth]
    source: "According to the Wilson formula estimation, if the number of trials is increased to four times, the half-width of the 95% CI can be reduced to approximately ±5.6%, and further verification will be conducted through supplementary experiments."

  - id: abstract.sim.success_over_50
    table: Abstract
    quantity: simulated grasp success rate in every scenario (lower bound)
    model: grattnet
    dataset: simulation
    claimed: 50
    unit: percent
    number: stated
    resolution: 1
    bound: lower
    refs: [t5.sim.1obj.success, t5.sim.5obj.success, t5.sim.10obj.success, t5.sim.15obj.success]
    checks: [bound, simulation]
    source: "Simulations further validate over 50% success rates across different scenario complexities."
    conditions:
      <<: *simulation_grattnet

  - id: conclusion.sim.severe_occlusion_50
    table: Conclusion
    quantity: simulated grasp success rate under severe occlusion (15 objects; lower bound)
    model: grattnet
    dataset: simulation
    claimed: 50
    unit: percent
    number: stated
    resolution: 1
    bound: lower
    refs: [t5.sim.15obj.success]
    checks: [bound, simulation]
    source: "The network shows good adaptability in the grasping task of different numbers of objects in the simulated environment, and still achieves a 50% grasping success rate in the face of severe occlusion."
    conditions:
      <<: *simulation_grattnet
