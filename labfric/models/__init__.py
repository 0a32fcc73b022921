"""labfric.models: the material and surface numerics that the analyses call.

What it is: time-temperature superposition (``tts``), viscoelastic series and shift laws
(``viscoelastic``), Prony fits and interconversion (``prony_fit``), hyperelastic energies and their
fits (``hyperelastic``), surface, wetting and roughness physics (``surface_physics``) and the liquid
database (``liquids``).

Imports allowed: numpy / scipy, the core's error types and data tables (``labfric.errors``,
``labfric.data``) and other ``labfric.models`` modules. Never a plugin, an instrument reader, the
solver (``labfric.contact``) or the core's runner, report or CLI.
"""
