"""The training recipe's keys: which keys of the config's ``training`` block make up the recipe.

The workflow passes these keys to ``grasprepro train --recipe-json`` (formatted by the plan, :mod:`grasprepro.plan`) and
:meth:`grasprepro.train.training.TrainSettings.from_recipe` takes exactly them. Importing this module imports
nothing beyond the standard library: building the workflow's DAG reads it.
"""

from __future__ import annotations

#: Keys of the config's ``training`` block that are the recipe (the others: width_mult goes to the
#: model spec, input_size to the view, peak_distance to the decoder, resources to the scheduler).
RECIPE_KEYS = ("epochs", "batches_per_epoch", "batch_size", "lr", "lr_schedule", "augment", "bf16", "channels_last",
               "width_target")
