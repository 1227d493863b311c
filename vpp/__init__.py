"""Steady-state VPP on the project's force model (ORC chapters 3, 7, 8). See docs/vpp.md.

Modules: ``model`` (the force interface and its implementation on forces.aero / forces.hydro),
``equilibrium`` (batched Newton / Broyden, modes ``orc`` and ``balanced``), ``optimise`` (FLAT /
REEF / crew / TWA search), ``grids`` (polars, ``steady_state``, ``trim_table``, ``optimum_vmg``),
``polar`` (data type + JSON), ``vmc`` (7.2.1), ``handicap`` (chapter 8), ``exports`` (CSV, .pol,
Expedition, orc-data, certificate), ``plots`` (PNG). Nothing heavy is imported here.
"""
