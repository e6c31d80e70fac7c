"""Where to poke next and when to stop (not in the paper: its closing question).

Candidate lines and their ranking (``ranking``, ``ranked``), the experimental design, the predicted outcomes, the
look-ahead, the probe's lead (``probe_touch``), the stopping rule and their configuration (``config``).

May import: ``common``, ``geometry``, ``sensing``, ``polish``, ``filter``.
"""
