"""The body and the Agent Controller (thesis 3.2.2, 3.3.1, 3.3.2).

``load_body("atlas")`` (or a path to any MJCF file) gives a :class:`Body`;
``Controller(body, config)`` drives it with micro-action calls and returns events.
See ``model`` for discovery rules, ``controller`` for timing, driving, memory and pain,
``perception`` for sensor readings; the micro-action definitions and the fig. 15/16 forms of a
macro-action are :mod:`mhbp.actions` (no MuJoCo there).
"""

from __future__ import annotations

from mhbp.body.model import ActuatorInfo, Body, JointInfo, SensorInfo, load_body
from mhbp.body.controller import Controller

__all__ = ["ActuatorInfo", "Body", "Controller", "JointInfo", "SensorInfo", "load_body"]
