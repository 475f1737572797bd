"""Training one model on one fold (workflow/rules/train.smk)."""
