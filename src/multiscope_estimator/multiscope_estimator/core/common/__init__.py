"""What every room of the core shares: its exceptions (``errors``) and the one place loops are compiled (``jit``).

May import: nothing of the core.
"""
