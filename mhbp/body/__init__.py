"""The body and the Agent Controller (thesis 3.2.2, 3.3.1, 3.3.2).

``load_body("atlas")`` (or a path to any MJCF file) gives a :class:`Body`;
``Controller(body, config)`` drives it with micro-action calls and returns events.
See ``_model`` for discovery rules, ``microactions`` for the micro-action definitions,
``controller`` for timing, driving, memory and pain, ``perception`` for sensor readings,
``macro`` for the JSON (fig. 15) and source (fig. 16) forms of a macro-action.
"""

from __future__ import annotations

from mhbp.body.model import ActuatorInfo, Body, JointInfo, SensorInfo, load_body
from mhbp.body.controller import Controller

__all__ = ["ActuatorInfo", "Body", "Controller", "JointInfo", "SensorInfo", "load_body"]
