"""Fault injection for the live estimator: corrupted input streams fed through ``estimator_node``'s callbacks."""
