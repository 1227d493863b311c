"""yachtsim: sailing-yacht simulator on the ORC VPP force model."""

__version__ = "0.1.0"
