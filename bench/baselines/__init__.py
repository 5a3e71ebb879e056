"""Baseline planners implemented from their published descriptions (not from the product)."""
