"""lab/experiments."""
