"""Evaluation: the predictor, the crop, the rectangle metric over a dataset, scoring and post-processing (workflow/rules/evaluate.smk)."""
