"""Command line and viewer."""
