"""The particle filter of the paper: segmentation, CPFGrasp, the losses, SCOPE and MultiSCOPE (Algorithms 1-3).

Tool segmentation and CLP initialisation, CPFGrasp and its friction-cone fit, the losses, SCOPE per poke and
MultiSCOPE over pokes, resampling, and the filter's configuration (``config``).

May import: ``common``, ``geometry``, ``sensing``, ``polish``.
"""
