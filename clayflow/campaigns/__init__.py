"""Campaigns: jobs of many runs, each with its own run folder (statepoint, status, lock):
calibrations, speed/accuracy sweeps and stability maps, the paper study."""
