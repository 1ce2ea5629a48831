"""lab/measure."""
