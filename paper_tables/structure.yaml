# The layout of the paper's Tables 2-5 in "GR-AttNet: Robotic grasping with lightweight spatial attention
# mechanism" (Zhou et al., PLoS One 2025): which rows and which columns each table has, as far as its text says.
#
# The paper's text prints no table body; what each table holds is read from the sentences that describe it.
# Rows are not retyped here: they are the claims of paper_tables/claims.yaml that the table prints (claims.yaml
# owns every number, its model, kernels, dataset, number of objects and its sentence), picked out by `rows`.
# Columns the claims establish point to them (`from_claims`); the others quote the sentence that establishes them.
#
# Each table:
#   paper     the table as the paper names it (the `table` field of its claims)
#   harness   the grasprepro table that renders it (a name of grasprepro.layout.TABLE_NAMES)
#   rows      how the rows follow from the claims:
#               checks  the rows come from the claims of this table with one of these checks
#               keys    the claim fields that tell rows apart (model, kernels, dataset, objects); a claim without a
#                       value for a key ("-", none) gives no row, except that a claim without kernels means any
#                       kernel combination of its model; claims with the same values are one row
#               cross   (optional) keys whose values combine with every combination of the other keys: a row
#                       exists for each value, whether or not a claim names that combination
#               basis   stated | derived | assumed (as in claims.yaml), with its `reason` and the `source`
#                       sentences it rests on (verbatim)
#   unnamed_rows  (optional) rows the text says the table has but does not name, so that no rendered row can be
#               compared with them: `source` (verbatim) and `reason`
#   columns   one entry per column: `id` (grasprepro.report.tables.table.PAPER_COLUMNS says which CSV fields hold it), `header`
#             (what the text calls it), `basis`, `reason`, and either
#               from_claims  {checks: [...], measures: pipeline | kernel}: this table's claims of that check (and
#                            that timing kind) establish the column; their `source` sentences are the quotes
#               source       the sentence that establishes it (verbatim)
#
# A rendered table holds a paper row when one of its run rows matches the row's keys (grasprepro.report.tables.
# table.PAPER_ROW_FIELDS says where the CSV holds each key) and has every column's fields filled
# (grasprepro.report.paper_structure.structure_gaps reports each row and column that fails).

tables:
  - paper: Table 2
    harness: table2
    rows:
      checks: [accuracy]
      keys: [model, kernels, dataset]
      cross: [dataset]
      basis: derived
      reason: "The text names two kernel combinations (3 x 3 + 7 x 7, the best on Cornell; 5 x 5 + 7 x 7, the best on Jacquard) and two datasets. 'The highest accuracy' on each dataset compares every combination on that dataset, so each named combination has an accuracy on both: four rows (or two rows of two accuracy columns)."
      source:
        - "Each convolution kernel combination is tested through five independent experiments, and the results are averaged."
        - "Specifically, in the network architecture proposed in this paper, convolutional kernels of size 3 × 3 and 7 × 7 achieved the highest accuracy, reaching 98.1% on the Cornell Grasping Dataset, with only 2.8M parameters."
        - "On the Jacquard dataset, convolutional kernels of size 5 × 5 and 7 × 7 achieved the highest accuracy of 95.1%, but the number of parameters also increased to 3.1M."
    unnamed_rows:
      source: "By selecting convolutional kernels of different sizes and applying them to the constructed network architecture, detailed records and analyses were conducted during the training and testing processes of the network."
      reason: "The other combinations the table compares are not named. The paper preset adds 3 x 3 + 5 x 5 and 3 x 3 + 5 x 5 + 7 x 7 (the released network.py's default and the three-branch module: the harness's choice), which no paper row is compared with."
    columns:
      - id: accuracy
        header: accuracy (on Cornell and on Jacquard)
        basis: stated
        from_claims: {checks: [accuracy]}
        reason: "The sentences print one accuracy per combination and dataset."
      - id: parameters
        header: number of parameters
        basis: stated
        from_claims: {checks: [params]}
        reason: "The sentences print the parameter count of each named combination."
      - id: validation_loss
        header: mean squared error
        basis: assumed
        source: "Through in-depth analysis, we have determined that the combination of 3 × 3 and 7 × 7 convolutional kernels achieves the highest accuracy and the lowest mean squared error."
        reason: "The text compares a mean squared error per combination, beside the accuracy, and never defines it. Assumed: the validation loss training logs, the only per-combination error the public code records (the released GR-AttNet train.py logs 'Val Loss' from the network's compute_loss, the smooth-L1 losses of the four maps summed, as GR-ConvNet's). It is not a mean squared error; the harness shows its own smooth-L1 validation loss at the best-on-validation epoch, and no claim compares a number with it."

  - paper: Table 3
    harness: table3
    rows:
      checks: [accuracy]
      keys: [model, kernels, dataset]
      basis: stated
      reason: "Table 3's accuracy claims name its rows: GR-AttNet (3 x 3 + 7 x 7, Table 2's figure), GR-CNN and GG-CNN (the introduction's 73%, which claims.yaml places in Table 3: t3.ggcnn.cornell.acc), all on Cornell under five-fold cross-validation."
      source:
        - "Table 3 shows the accuracy rates of different grasping detection models on the Cornell dataset."
        - "The GR-AttNet achieves an accuracy rate of 98.1%, which is higher than the baseline GR-CNN’s 97.7%."
    unnamed_rows:
      source: "In addition, compared with other large-scale networks, GR-AttNet has only 2.8M parameters."
      reason: "The table's other models ('different grasping detection models', 'other large-scale networks') are not named in the text; the harness trains none of them."
    columns:
      - id: accuracy
        header: accuracy
        basis: stated
        from_claims: {checks: [accuracy]}
        reason: "'Table 3 shows the accuracy rates'."
      - id: parameters
        header: number of parameters
        basis: stated
        from_claims: {checks: [params]}
        reason: "The Table 3 paragraph compares the parameter counts of the models."
      - id: time_pipeline
        header: inference time
        basis: derived
        from_claims: {checks: [timing], measures: pipeline}
        reason: "The abstract sets 148 ms beside the Cornell accuracy ('respectively'); claims.yaml places it in Table 3 (t3.grattnet.cornell.time), timed as the whole Python inference pipeline, as the Table 4 paragraph says of the paper's own measurements."

  - paper: Table 4
    harness: table4
    rows:
      checks: [accuracy]
      keys: [model, kernels, dataset]
      basis: stated
      reason: "Table 4's accuracy claims name its rows: GR-AttNet (the kernel combination is not said) and GR-CNN, on Jacquard."
      source:
        - "Table 4 presents the accuracy rates of various models on the Jacquard dataset."
        - "GR-AttNet achieves an accuracy rate of 94.9%, which is also higher than the baseline GR-CNN’s 94.6%."
    unnamed_rows:
      source: "Table 4 presents the accuracy rates of various models on the Jacquard dataset."
      reason: "The table's other models ('various models') are not named in the text."
    columns:
      - id: accuracy
        header: accuracy
        basis: stated
        from_claims: {checks: [accuracy]}
        reason: "'Table 4 presents the accuracy rates'."
      - id: time_pipeline
        header: inference time (the entire Python inference pipeline)
        basis: derived
        from_claims: {checks: [timing], measures: pipeline}
        reason: "The Table 4 paragraph gives the times the authors measured (GR-CNN about 200 ms, GR-AttNet 163 ms), each over the whole pipeline; claims.yaml places them in Table 4."
      - id: time_kernel
        header: inference time (GPU kernel time, as Kumra et al. report it)
        basis: derived
        from_claims: {checks: [timing], measures: kernel}
        reason: "The paragraph sets GR-CNN's reported 20 ms, a GPU kernel time, beside the measured 200 ms; claims.yaml places it in Table 4 (t4.grcnn.time.reported)."

  - paper: Table 5
    harness: table5
    rows:
      checks: [simulation]
      keys: [model, objects]
      basis: stated
      reason: "One row per number of objects (1, 5, 10, 15: the objects of Table 5's claims), each of GR-AttNet's grasps in PyBullet."
      source:
        - "In simulation, we conducted 50 trials for each of the four cases of grasping 1, 5, 10 and 15 objects."
        - "Object grasp poses were predicted using the GR-AttNet network."
    columns:
      - id: trials
        header: trials
        basis: stated
        source: "In simulation, we conducted 50 trials for each of the four cases of grasping 1, 5, 10 and 15 objects."
        reason: "50 trials per case (claim t5.sim.trials); the harness shows the trials each row ran."
      - id: attempts
        header: total number of grasp attempts
        basis: stated
        source: "We recorded the total number of grasp attempts, the types of failure, and the overall success probability; the results are summarized in Table 5."
        reason: "The first of the three quantities Table 5 summarises."
      - id: slippage
        header: Slippage times
        basis: stated
        source: "The term “Slippage times” refers to the number of failures during the grasping process where the gripper comes into contact with other objects, leading to inaccurate recognition and subsequent failure."
        reason: "A type of failure, counted; the text names the column."
      - id: occlusion
        header: Occlusion errors
        basis: stated
        source: "“Occlusion errors” refer to the number of failures where the relationship between objects in terms of depth is not correctly identified."
        reason: "A type of failure, counted; the text names the column."
      - id: recognition
        header: Recognition errors
        basis: stated
        source: "“Recognition errors” refer to the number of failures caused by the generation of unreasonable grasping boxes during the grasping process."
        reason: "A type of failure, counted; the text names the column."
      - id: success_rate
        header: success rate
        basis: stated
        source: "We recorded the total number of grasp attempts, the types of failure, and the overall success probability; the results are summarized in Table 5."
        reason: "The third quantity Table 5 summarises (79.7% for one object: t5.sim.1obj.success)."
      - id: interval
        header: Wilson 95% confidence interval
        basis: derived
        from_claims: {checks: [wilson]}
        reason: "The text computes the intervals 'for the simulation results presented in Table 5' and prints them; whether the table itself prints them is not said. The harness shows its own beside each success rate."
