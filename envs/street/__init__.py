"""envs/street."""
