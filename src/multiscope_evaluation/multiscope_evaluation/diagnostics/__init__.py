"""Research diagnostics and tuning runs behind ``./multiscope diagnose NAME`` (tuning seeds >= 1000 only)."""
