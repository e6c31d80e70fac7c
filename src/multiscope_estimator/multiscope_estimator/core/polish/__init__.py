"""The least-squares polish of the filter's point estimate on the recent pokes (not in the paper).

Its residuals (``problem``, ``contact_errors``), start pairs (``starts``), configuration (``config``) and the
competing-answers search (``answers``).

May import: ``common``, ``geometry``, ``sensing``.
"""
