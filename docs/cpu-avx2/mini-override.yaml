preset: mini
training:
  epochs: 1
  batches_per_epoch: 2
timing:
  repeats: 2
simulation:
  trials: 1
