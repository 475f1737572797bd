"""Simulation: PyBullet UR5 grasp trials, their policies, summaries and the paired comparison (workflow/rules/simulate.smk)."""
