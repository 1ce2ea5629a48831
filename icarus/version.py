"""The package version, in a module of its own so the agent can record it without importing the
package it is part of (``icarus/__init__`` imports the agent)."""

__version__ = "0.2.0"
