"""lab/experiments/active_perception."""
