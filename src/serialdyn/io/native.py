"""The native TOML description, in the seed paper's notation (see docs/formats.md).

Each ``[[body]]`` gives the constant rotation ``a_k`` (frame k-1 coordinates to frame k
coordinates), the offset ``p_k`` (O_k in frame k-1 at q_k = 0), the joint acting along or about
the local z axis, and the mass properties in frame k, exactly as :class:`serialdyn.model.Body`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from serialdyn.io import _toml as T
from serialdyn.io._model import make_body, make_robot
from serialdyn.model import STANDARD_GRAVITY, BodyPoint, JointType, Robot

LIMIT_KEYS = ("q_min", "q_max", "dq_max", "effort_max")


def load_native(path: str | Path, source: T.Document) -> Robot:
    """A robot from a native TOML description read from ``path``."""
    top = T.Table(source, source.data, (), None)
    name = top.get("name", T.string, default=Path(path).stem)
    gravity = top.get("gravity", T.vec3, default=np.array([0.0, 0.0, -STANDARD_GRAVITY]))
    tip = top.get("tip", T.string, default="")
    top.has("body")
    top.has("point")
    top.finish()

    bodies = []
    actuators = []
    tables = T.array_of_tables(source, source.data, "body", "body")
    for table in tables:
        body, actuator = _body(table)
        bodies.append(body)
        actuators.append(actuator)
    if any(actuators):
        # A body without an actuator name keeps its joint's name.
        actuators = [a or b.joint_name for a, b in zip(actuators, bodies, strict=True)]
        _unique(tables, actuators, "actuator", "actuator name")
    _unique(tables, [b.name for b in bodies], "name", "body name")
    _unique(tables, [b.joint_name for b in bodies], "joint_name", "joint name")
    index = {b.name: k for k, b in enumerate(bodies)}

    points = []
    tables = T.array_of_tables(source, source.data, "point", "point", required=False)
    for table in tables:
        point_name = table.get("name", T.string, required=True)
        table.element = f"{table.element} ({point_name!r})"
        body = table.get("body", T.string, required=True)
        if body not in index:
            raise table.error("body", f"no body named {body!r}; bodies: {', '.join(index)}")
        position = table.get("position", T.vec3, required=True)
        table.finish()
        points.append(BodyPoint(point_name, index[body], position))
    _unique(tables, [p.name for p in points], "name", "point name")
    if tip and tip not in {p.name for p in points}:
        valid = ", ".join(p.name for p in points) or "none"
        raise top.error("tip", f"no [[point]] named {tip!r}; points: {valid}")

    return make_robot(lambda what: source.error((), None, what), name=name, bodies=tuple(bodies), gravity=gravity,
                      points=tuple(points), tip=tip, actuators=tuple(actuators) if any(actuators) else ())


def _unique(tables: list[T.Table], names: list[str], key: str, what: str) -> None:
    seen: set[str] = set()
    for table, name in zip(tables, names, strict=True):
        if name in seen:
            raise table.error_at(key, f"{what} {name!r} is used twice; names must be unique")
        seen.add(name)


def _body(table: T.Table):
    name = table.get("name", T.string, required=True)
    table.element = f"{table.element} ({name!r})"
    joint = JointType(table.get("joint", T.choice(*(j.value for j in JointType)), required=True))
    joint_name = table.get("joint_name", T.string, default=f"q_{name}")
    actuator = table.get("actuator", T.string, default="")
    rotation = table.get("rotation", T.rotation, default=np.eye(3))
    offset = table.get("offset", T.vec3, default=np.zeros(3))
    mass = table.get("mass", T.number, required=True)
    com = table.get("com", T.vec3, default=np.zeros(3))
    inertia, inertia_key = T.read_inertia(table, mass, com)
    limits = {key: table.get(key, T.number) for key in LIMIT_KEYS}
    table.finish()

    def err(what: str):
        key = next((k for k in ("rotation", "mass", "com", "inertia", *LIMIT_KEYS) if what.startswith(k)), None)
        return table.error_at(inertia_key if key == "inertia" else key, what)

    return make_body(err, name=name, joint=joint, rotation=rotation, offset=offset, mass=mass, com=com,
                     inertia=inertia, joint_name=joint_name,
                     **{k: v for k, v in limits.items() if v is not None}), actuator
