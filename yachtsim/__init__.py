"""yachtsim: sailing-yacht simulator on the ORC VPP force model.

One import name for the whole project: ``yachtsim.forces``, ``yachtsim.vpp``,
``yachtsim.sim``, ``yachtsim.logs`` and ``yachtsim.scenarios``. An installed wheel
holds them under ``yachtsim/`` (pyproject's ``package-dir`` maps the repository's
top-level folders there). In a source checkout they are siblings of this folder, so
``__path__`` is extended to the checkout root, which lets ``python -m pytest`` and
scripts run from the checkout import ``yachtsim.forces`` without an install.
"""

from pathlib import Path as _Path

__version__ = "0.2.0"

#: The project's sub-packages (each a top-level folder of the repository).
SUBPACKAGES = ("forces", "vpp", "sim", "logs", "scenarios")


def _extend_path_in_checkout() -> None:
    root = _Path(__file__).resolve().parent.parent
    if (root / "pyproject.toml").is_file() and all(
            (root / name / "__init__.py").is_file() for name in SUBPACKAGES):
        if not any((_Path(p) / "forces" / "__init__.py").is_file() for p in __path__):
            __path__.append(str(root))


_extend_path_in_checkout()
