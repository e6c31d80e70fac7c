"""Verb modules of the multiscope command line (each: add_arguments, run)."""
