"""Boat data model: frozen dataclasses, TOML loader with validation, derived hull parameters."""

from yachtsim.forces.boat.derive import HullParameters, crew_weight_kg, hull_parameters
from yachtsim.forces.boat.load import boat_from_dict, boat_to_dict, load_boat
from yachtsim.forces.boat.model import (
    Boat,
    Centreboard,
    Crew,
    Dynamics,
    FlyingHeadsail,
    Headsail,
    Hull,
    Hydrofoil,
    Keel,
    Mainsail,
    MassProperties,
    Mizzen,
    Propeller,
    Rig,
    RigConfig,
    Rudder,
    Spinnaker,
    Stability,
    TrimTab,
    WaterBallast,
)

__all__ = [
    "Boat", "Centreboard", "Crew", "Dynamics", "FlyingHeadsail", "Headsail", "Hull",
    "HullParameters", "Hydrofoil", "Keel", "MassProperties", "Mainsail", "Mizzen", "Propeller",
    "Rig", "RigConfig", "Rudder", "Spinnaker", "Stability", "TrimTab", "WaterBallast",
    "boat_from_dict", "boat_to_dict", "crew_weight_kg", "hull_parameters", "load_boat",
]
