"""Agents for the frisbee-gym envs: baselines (random, hand-crafted, search oracle) and SB3 helpers."""
