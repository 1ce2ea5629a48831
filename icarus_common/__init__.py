"""icarus_common."""
