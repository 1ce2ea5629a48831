"""lab/run."""
