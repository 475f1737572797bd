"""Timing: timers, the host record, the inference bench, the re-implemented public loop, job times and cost (workflow/rules/timing.smk)."""
