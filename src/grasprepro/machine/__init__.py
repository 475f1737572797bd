"""The process and the machine it runs on: the host's CPU and its share of it, a job's own clock, a process tree's
memory (shared infrastructure beneath the stages)."""
