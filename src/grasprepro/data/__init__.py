"""Data: the native dataset formats, verified download, archives, synthetic stand-ins, records and splits (workflow/rules/data.smk)."""
