"""The report: results loaded strictly, the paper's claims, the audit, Tables 2-5 and the figures (workflow/rules/tables.smk)."""
