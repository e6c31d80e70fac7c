"""From the arms' signals to pokes: pairing, forward kinematics, the sensor model, poke detection, ``Poke``.

Pairing joint states with wrenches, forward kinematics, the sensor model (zeroing, Sigma_m), poke detection and the
``Poke`` record it produces; analytic pokes for tests and the demo (``synthetic``).

May import: ``common``, ``geometry``.
"""
