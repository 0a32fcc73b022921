"""labfric.models: the material and surface numerics that the analyses call.

What it is: time-temperature superposition (``tts``), viscoelastic series and shift laws
(``viscoelastic``), Prony fits and interconversion (``prony_fit``), hyperelastic energies and their
fits (``hyperelastic``), the solver's material at a test temperature (``materials``), surface,
wetting and roughness physics (``surface_physics``), the liquid database (``liquids``), the laser
indentation phases, Maxwell fit and sliding cycles (``indentation``), and signal processing of
instrument channels (``signals``). The prediction's physics (adhesion, wet grip, heat build-up)
belongs here too.

Each module exports its functions and classes; a plugin imports the module it needs
(``from labfric.models import tts``).

Imports allowed: numpy / scipy, the core's error types, units and data tables (``labfric.errors``,
``labfric.units``, ``labfric.data``) and other ``labfric.models`` modules. Never a plugin, an
instrument reader, the solver (``labfric.contact``) or the core's runner, report or CLI
(``tests/test_architecture.py`` checks it).
"""
