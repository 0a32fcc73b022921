"""labfric.contact: the bundled hysteresis-friction solver.

Imports allowed: numpy / scipy / scikit-fem, the core (errors, data tables, readers for measured
profiles), ``labfric.models.viscoelastic`` (the series it is given) and its own modules. Never a
plugin, an instrument reader module, or the runner, report or CLI.
"""
