"""The plan of a preset: the config parsed once into typed jobs, and what is reckoned from a plan (cost, rehearsal,
overheads, job times, the GPU check, the trial times)."""
