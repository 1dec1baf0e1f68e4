"""A variant as files ``serialdyn weld`` reads: its robot as a native description, its weld as a seam file.

With them, ``serialdyn weld robot.toml --seam seam.toml`` solves the variant's weld again, outside the
sweep, and gives the forces of its row: every number is written with ``repr``, which reads back to
the same float, so the robot loads bit for bit as the sweep built it (placement, masses, payload).
"""

from __future__ import annotations

import json
import math
import tomllib
from typing import Any

import numpy as np

from serialdyn.model import Robot


def _value(x: Any) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if isinstance(x, (float, np.floating)):
        return repr(float(x))
    if isinstance(x, str):
        return json.dumps(x)
    if isinstance(x, np.ndarray):
        return _value(x.tolist())
    if isinstance(x, (list, tuple)):
        return "[" + ", ".join(_value(v) for v in x) + "]"
    raise TypeError(f"cannot write {x!r} as a TOML value")


def dumps(data: dict) -> str:
    """A TOML text of nested tables, arrays of tables and plain values (numbers, strings, arrays)."""
    lines: list[str] = []

    def table(d: dict, path: tuple[str, ...]) -> None:
        for k, v in d.items():
            if not isinstance(v, dict) and not _tables(v):
                lines.append(f"{_key(k)} = {_value(v)}")
        for k, v in d.items():
            name = ".".join(_key(p) for p in (*path, k))
            if isinstance(v, dict):
                lines.extend(["", f"[{name}]"])
                table(v, (*path, k))
            elif _tables(v):
                for item in v:
                    lines.extend(["", f"[[{name}]]"])
                    table(item, (*path, k))

    table(data, ())
    return "\n".join(lines).lstrip("\n") + "\n"


def _tables(v: Any) -> bool:
    return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)


def _key(k: str) -> str:
    return k if k.replace("_", "").replace("-", "").isalnum() else json.dumps(k)


def robot_toml(robot: Robot) -> str:
    """``robot`` in the native format (``docs/formats.md``): rotations as matrices, inertias about O_k."""
    bodies = []
    for b in robot.bodies:
        body = {"name": b.name, "joint": b.joint.value, "joint_name": b.joint_name, "rotation": b.rotation,
                "offset": b.offset, "mass": b.mass, "com": b.com, "inertia_origin": b.inertia}
        for key in ("q_min", "q_max", "dq_max", "effort_max"):
            if math.isfinite(getattr(b, key)):
                body[key] = getattr(b, key)
        if robot.actuators:
            body["actuator"] = robot.actuators[len(bodies)]
        bodies.append(body)
    data: dict[str, Any] = {"name": robot.name, "gravity": robot.gravity}
    if robot.tip:
        data["tip"] = robot.tip
    data["body"] = bodies
    if robot.points:
        data["point"] = [{"name": p.name, "body": robot.bodies[p.body].name, "position": p.position}
                         for p in robot.points]
    return dumps(data)


def seam_toml(seam_text: str, overrides: dict[str, dict], tool: dict[str, Any]) -> str:
    """The seam file with the study's values in place of its own (``overrides`` as
    :func:`serialdyn.studies.variant.seam_overrides` gives them, None removing a key) and ``tool``
    values set in its ``[tool]`` table."""
    data = tomllib.loads(seam_text)
    for name, values in overrides.items():
        for key, (value, _) in values.items():
            section = data.setdefault(name, {})
            if value is None:
                section.pop(key, None)
            else:
                section[key] = value
    if tool:
        data.setdefault("tool", {}).update(tool)
    return dumps(data)
