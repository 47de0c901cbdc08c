"""Experiments that measure the world against the paper: each a map over seeded trials."""
