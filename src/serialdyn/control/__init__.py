"""Closed-loop seam tracking: a plant, sensors, controllers with serialdyn's model inside, and the
loop that runs them (``serialdyn track``). See ``docs/control.md``."""

from serialdyn.control.controllers import Controller, ControllerKind, SeamCorrection
from serialdyn.control.plant import Actuators, Friction, Mismatch, Payload, true_robot
from serialdyn.control.scenario import (
    DEFAULT,
    Deviation,
    DeviationKind,
    Direction,
    Integrator,
    Scenario,
    ToolForce,
    load_scenario,
)
from serialdyn.control.sensors import Encoders, SeamSensor
from serialdyn.control.tracking import TrackError, TrackResult, default_actuators, prepare, simulate, track

__all__ = [
    "DEFAULT",
    "Actuators",
    "Controller",
    "ControllerKind",
    "Deviation",
    "DeviationKind",
    "Direction",
    "Encoders",
    "Friction",
    "Integrator",
    "Mismatch",
    "Payload",
    "Scenario",
    "SeamCorrection",
    "SeamSensor",
    "ToolForce",
    "TrackError",
    "TrackResult",
    "default_actuators",
    "load_scenario",
    "prepare",
    "simulate",
    "track",
    "true_robot",
]
