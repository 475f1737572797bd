$schema: "https://json-schema.org/draft/2020-12/schema"
title: grasprepro workflow configuration
type: object
additionalProperties: false
required: [preset, datasets, splits, models, training, experiments, evaluation, timing, simulation]
definitions:
  name_list:
    type: array
    items: {type: string}
    minItems: 1
  int_list:
    type: array
    items: {type: integer, minimum: 0}
    minItems: 1
  evaluation_resources:
    type: object
    additionalProperties: false
    properties:
      mem_mb: {type: integer, minimum: 100}
      runtime: {type: integer, minimum: 1}       # minutes besides the images
      s_per_image: {type: number, minimum: 0}   # seconds per image the job reads
properties:
  preset:
    type: string
    pattern: "^[A-Za-z0-9_-]+$"
  rehearsal: {type: boolean}  # a rehearsal of another preset (grasprepro rehearsal); its datasets say so too
  datasets:
    type: object
    minProperties: 1
    additionalProperties:
      type: object
      additionalProperties: false
      required: [format, source, crop_size]
      properties:
        format: {enum: [cornell, jacquard, multi]}  # grasprepro.data.formats.FORMATS (tests/models/test_model_vocabularies.py)
        source: {enum: [synthetic, download, manual]}
        crop_size: {type: integer, minimum: 16}
        jacquard_depth: {enum: [perfect, stereo]}
        manifest_name: {type: string}
        expected_images: {type: integer, minimum: 1}
        min_images: {type: integer, minimum: 1}
        expected_rectangles: {type: integer, minimum: 1}
        subset: {type: boolean}
        metres_per_pixel: {type: [number, "null"], exclusiveMinimum: 0}
        folder: {type: string, pattern: "^[A-Za-z0-9_-]+$"}  # synthetic only: under resources/datasets/ (default: the name)
        rehearsal: {type: boolean}  # synthetic only: a rehearsal's stand-in (its results say so, the audit gives no verdict)
        synthetic:
          type: object
          additionalProperties: false
          required: [n_images, seed]
          properties:
            n_images: {type: integer, minimum: 1}
            seed: {type: integer, minimum: 0}
            size: {type: integer, minimum: 32}
            views_per_object: {type: integer, minimum: 1}
            min_objects: {type: integer, minimum: 1}
            max_objects: {type: integer, minimum: 1}
  splits:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [mode]
      properties:
        mode: {enum: [image, object, sequential, ordered]}
        k: {type: integer, minimum: 1}
        seed: {type: integer, minimum: 0}
        test_fraction: {type: number, minimum: 0, exclusiveMaximum: 1}
        train_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
  models:
    type: object
    minProperties: 1
    additionalProperties:
      type: object
      additionalProperties: false
      required: [name]
      properties:
        name: {enum: [grcnn, grattnet, ggcnn, ggcnn2]}    # grasprepro.models.spec.ARCHITECTURES (tested)
        kernels: {type: array, items: {type: integer}, minItems: 2}
        variant: {enum: [paper, released]}               # grasprepro.models.spec.VARIANTS (tested)
        gate: {enum: [softmax, sigmoid]}                 # grasprepro.models.spec.GATES (tested)
        width_mult: {type: number, exclusiveMinimum: 0}
        input_size: {type: integer, minimum: 32}      # this model's own (GG-CNN: 300, as its public code)
        width_target: {enum: [public, scale150]}      # this model's own (GG-CNN: scale150 = clip(0, 150) / 150)
  training:
    type: object
    additionalProperties: false
    required: [width_mult, input_size, epochs, batches_per_epoch, batch_size, lr, lr_schedule, augment, bf16,
               channels_last, width_target, peak_distance, resources]
    properties:
      width_mult: {type: number, exclusiveMinimum: 0}
      input_size: {type: integer, minimum: 32}
      epochs: {type: integer, minimum: 1}
      batches_per_epoch: {type: integer, minimum: 1}
      batch_size: {type: integer, minimum: 1}
      lr: {type: number, exclusiveMinimum: 0}
      lr_schedule: {enum: [constant, onecycle]}
      augment: {type: boolean}
      bf16: {enum: [auto, true, false]}
      channels_last: {type: boolean}
      width_target: {enum: [public, scale150]}
      peak_distance: {enum: [public, scaled]}
      # worker processes making the batches (grasprepro.plan.resources.loader_workers); auto (the default): threads - 1
      loader_workers:
        oneOf:
          - {enum: [auto]}
          - {type: integer, minimum: 0}
      resources:
        type: object
        additionalProperties: false
        required: [threads, gpu, mem_mb, runtime]
        properties:
          threads: {type: integer, minimum: 1}
          gpu: {type: integer, minimum: 0}
          mem_mb: {type: integer, minimum: 100}
          runtime: {type: integer, minimum: 1}
  experiments:
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [dataset, splits, models, folds, seeds]
      properties:
        dataset: {type: string}
        splits: {$ref: "#/definitions/name_list"}
        models: {$ref: "#/definitions/name_list"}
        folds: {$ref: "#/definitions/int_list"}
        seeds: {$ref: "#/definitions/int_list"}
  transfer:
    type: array
    items:
      type: object
      additionalProperties: false
      required: [train_dataset, split, evaluate_dataset, models, folds, seeds]
      properties:
        train_dataset: {type: string}
        split: {type: string}
        evaluate_dataset: {type: string}
        models: {$ref: "#/definitions/name_list"}
        folds: {$ref: "#/definitions/int_list"}
        seeds: {$ref: "#/definitions/int_list"}
  evaluation:
    type: object
    additionalProperties: false
    required: [num_grasps, iou_threshold, max_angle_deg, protocol]
    properties:
      num_grasps: {type: integer, minimum: 1}
      iou_threshold: {type: number, minimum: 0, maximum: 1}
      max_angle_deg: {type: number, exclusiveMinimum: 0, maximum: 90}
      protocol: {enum: [public, exact, foreground]}  # grasprepro.evaluate.protocol.PROTOCOLS
      also_protocols: {type: array, items: {enum: [public, exact, foreground]}, uniqueItems: true}
      # what the evaluate and baseline rules ask the scheduler for (grasprepro.plan.resources; defaults there):
      # runtime + ceil(images read x s_per_image / 60) minutes
      resources:
        type: object
        additionalProperties: false
        properties:
          evaluate: {$ref: "#/definitions/evaluation_resources"}
          baseline: {$ref: "#/definitions/evaluation_resources"}
  timing:
    type: object
    additionalProperties: false
    required: [cases, repeats, device, targets]
    properties:
      cases:
        type: array
        minItems: 1
        items:
          type: object
          additionalProperties: false
          required: [dataset, models]
          properties:
            dataset: {type: string}
            models: {$ref: "#/definitions/name_list"}
      repeats: {type: integer, minimum: 1}
      device: {enum: [cpu, cuda]}
      targets:
        type: object
        additionalProperties: false
        required: [max_overhead_percent, min_speedup_vs_reference, min_fast_agreement, pipeline_claim]
        properties:
          max_overhead_percent: {type: number, exclusiveMinimum: 0}
          min_speedup_vs_reference: {type: number, exclusiveMinimum: 0}
          min_fast_agreement: {type: number, minimum: 0, maximum: 1}
          pipeline_claim: {type: string}
  simulation:
    type: object
    additionalProperties: false
    required: [objects, trials, chunk, seed, policies, policy_scale]
    properties:
      objects: {type: array, items: {type: integer, minimum: 1}, minItems: 1}
      trials: {type: integer, minimum: 1}
      chunk: {type: integer, minimum: 1}
      seed: {type: integer, minimum: 0}
      policies: {$ref: "#/definitions/name_list"}
      policy_scale: {enum: [metric, pixels]}
