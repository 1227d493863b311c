"""Sweeps: design studies, fleets and Monte Carlo runs, on Dask (``yachtsim sweep``).

One module per job:

* :mod:`.names` - dotted parameter names (``rig.p_m``, ``headsails[0].hlp_m``);
* :mod:`.design` - lists, ranges, distributions; factorial, zip, Latin hypercube, random;
* :mod:`.spec` - the sweep file (:func:`load_sweep`);
* :mod:`.variants` - every variant, validated by the boat and scenario loaders;
* :mod:`.tasks` - what one variant computes (polar, certificate, run);
* :mod:`.engine` - chunks on a local Dask cluster, a remote one, or in this process;
* :mod:`.journal` - finished chunks beside the output, for ``--resume``;
* :mod:`.results` - the results table (Parquet / CSV) and the summary of random draws;
* :mod:`.plot` - the quick chart;
* :mod:`.runner` - all of it in order (:func:`execute`).

``docs/sweep.md`` describes the sweep file and the command.
"""

from yachtsim.sim.sweep.spec import SweepSpec, load_sweep
from yachtsim.sim.sweep.variants import Variant, build_variants

__all__ = ["SweepSpec", "Variant", "build_variants", "load_sweep"]
