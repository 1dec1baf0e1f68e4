"""URDF descriptions of serial chains (see docs/formats.md).

Read with the standard library's expat parser, which gives every element its line. Links joined by
``fixed`` joints (and by joints the caller locks) form one rigid body: their masses, centres of
mass and inertias are combined about the origin of the body's moving link. The root link's frame
is T0. Each moving joint's child link frame is turned by a constant rotation that puts its z axis
on the joint axis (exactly, with 0/1 entries, for a coordinate axis), which is our body frame:
URDF's ``origin`` and ``axis`` then become the paper's constant rotation ``a_k`` and offset.

Supported: ``revolute``, ``continuous``, ``prismatic`` and ``fixed`` joints, ``origin`` with
``xyz`` and ``rpy`` (R = Rz(yaw) Ry(pitch) Rx(roll)), joint axes in any direction, ``inertial``
with its own ``origin``, ``limit``. Ignored: visual and collision geometry (meshes), materials,
``dynamics`` (damping, friction), ``safety_controller``, ``calibration``, and the ``gazebo`` and
``transmission`` elements. Rejected with the element and its line: ``floating`` and ``planar``
joints, ``mimic`` joints (unless locked), branching trees (unless the other branches are locked, with
a ``tip`` to choose the chain), closed loops, links that are missing or not connected, unexpanded xacro.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from xml.parsers import expat

import numpy as np

from serialdyn.io._geometry import Transform, axis_rotation, combine_mass, cos_sin_radians, frame_on_axis, rpy_matrix
from serialdyn.io._model import make_body, make_robot
from serialdyn.io.errors import DescriptionError
from serialdyn.model import Body, BodyPoint, JointType, ModelError, Robot

MOVING = ("revolute", "continuous", "prismatic")
SUPPORTED = (*MOVING, "fixed")
UNSUPPORTED = {
    "floating": "a floating joint (free-flying base) is not a serial chain on a fixed base",
    "planar": "planar joints (2 translations and 1 rotation in one joint) are not supported",
}


@dataclass
class _Link:
    name: str
    element: ET.Element
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia_com: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))


@dataclass
class _Joint:
    name: str
    type: str
    element: ET.Element
    parent: str
    child: str
    origin: Transform
    axis: np.ndarray
    limits: dict[str, float]
    mimic: ET.Element | None


class _Reader:
    """The parsed file: elements with their lines, and located errors."""

    def __init__(self, path: Path):
        self.path = path
        self.lines: dict[ET.Element, int] = {}
        try:
            data = path.read_bytes()
        except OSError as exc:
            raise DescriptionError(f"cannot read: {exc.strerror}", file=path) from None
        builder = ET.TreeBuilder()
        parser = expat.ParserCreate()

        def start(tag: str, attrs: dict[str, str]) -> None:
            self.lines[builder.start(tag, attrs)] = parser.CurrentLineNumber

        parser.StartElementHandler = start
        parser.EndElementHandler = builder.end
        try:
            parser.Parse(data, True)
        except expat.ExpatError as exc:
            raise DescriptionError(f"invalid XML: {expat.errors.messages[exc.code]} (column {exc.offset + 1})",
                                   file=path, line=exc.lineno) from None
        self.root = builder.close()

    def error(self, el: ET.Element | None, element: str | None, what: str) -> DescriptionError:
        return DescriptionError(what, file=self.path, line=None if el is None else self.lines.get(el),
                                element=element)

    def attr(self, el: ET.Element, name: str, element: str) -> str:
        value = el.get(name)
        if value is None or not value.strip():
            raise self.error(el, element, f"<{el.tag}> needs the attribute {name!r}")
        return value.strip()

    def floats(self, el: ET.Element | None, name: str, count: int, element: str, default=None) -> np.ndarray:
        if el is None or el.get(name) is None:
            if default is None:
                raise self.error(el, element, f"<{'?' if el is None else el.tag}> needs the attribute {name!r}")
            return np.array(default, dtype=float)
        text = el.get(name, "")
        try:
            values = np.array([float(t) for t in text.split()])
        except ValueError:
            values = None
        if values is None or values.shape != (count,) or not np.all(np.isfinite(values)):
            kind = "a number" if count == 1 else f"{count} numbers separated by spaces"
            raise self.error(el, element, f"<{el.tag} {name}=\"{text}\">: expected {kind}")
        return values

    def one(self, el: ET.Element, tag: str, element: str, required: bool = False) -> ET.Element | None:
        found = el.findall(tag)
        if len(found) > 1:
            raise self.error(found[1], element, f"more than one <{tag}>")
        if not found:
            if required:
                raise self.error(el, element, f"missing <{tag}>")
            return None
        return found[0]

    def origin(self, el: ET.Element | None, element: str) -> Transform:
        if el is None:
            return Transform()
        xyz = self.floats(el, "xyz", 3, element, default=(0.0, 0.0, 0.0))
        rpy = self.floats(el, "rpy", 3, element, default=(0.0, 0.0, 0.0))
        return Transform(rpy_matrix(rpy), xyz)


def load_urdf(path: str | Path, *, tip: str | None = None, lock: Mapping[str, float] | None = None) -> Robot:
    """Read the serial chain of a URDF file.

    Parameters
    ----------
    path : str or Path
    tip : str, optional
        The link that ends the chain. By default the chain ends at the child of the last moving
        joint; every moving joint must then lie on one path from the root.
    lock : mapping of str to float, optional
        Joints held at the given value (rad, or m for prismatic joints) and merged like fixed
        joints, e.g. a gripper's fingers.
    """
    reader = _Reader(Path(path))
    root = reader.root
    if root.tag != "robot":
        raise reader.error(root, None, f"the root element is <{root.tag}>, expected <robot>")
    for el in root.iter():
        if el.tag.startswith("xacro:"):
            raise reader.error(el, f"<{el.tag}>", "unexpanded xacro; run `xacro` to produce a plain URDF first")
    name = root.get("name") or Path(path).stem
    links = _links(reader)
    joints = _joints(reader, links)
    lock = dict(lock or {})
    _check_locks(reader, joints, lock)
    parent_of = _tree(reader, links, joints)
    chain = _chain(reader, links, joints, parent_of, lock, tip)
    return _robot(reader, name, links, joints, parent_of, chain, lock, tip)


def _links(reader: _Reader) -> dict[str, _Link]:
    links: dict[str, _Link] = {}
    for el in reader.root.findall("link"):
        link_name = reader.attr(el, "name", "<link>")
        element = f"link {link_name!r}"
        if link_name in links:
            raise reader.error(el, element, f"a second link named {link_name!r} (the first is at line "
                                            f"{reader.lines[links[link_name].element]})")
        link = _Link(link_name, el)
        inertial = reader.one(el, "inertial", element)
        if inertial is not None:
            origin = reader.origin(reader.one(inertial, "origin", element), element)
            mass_el = reader.one(inertial, "mass", element, required=True)
            mass = float(reader.floats(mass_el, "value", 1, element)[0])
            inertia_el = reader.one(inertial, "inertia", element, required=True)
            v = {k: float(reader.floats(inertia_el, k, 1, element)[0])
                 for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            inertia = np.array([[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]],
                                [v["ixz"], v["iyz"], v["izz"]]])
            _check_mass(reader, mass_el, inertia_el, element, mass, inertia)
            link.mass = mass
            link.com = origin.p
            link.inertia_com = origin.rotation @ inertia @ origin.rotation.T
        links[link_name] = link
    if not links:
        raise reader.error(reader.root, None, "no <link> elements")
    return links


def _check_mass(reader: _Reader, mass_el: ET.Element, inertia_el: ET.Element, element: str, mass: float,
                inertia: np.ndarray) -> None:
    """The model's own checks of a rigid body, reported at the URDF element."""
    if mass < 0:
        raise reader.error(mass_el, element, f"<mass value=\"{mass:g}\">: expected a mass >= 0 kg")
    try:
        Body("check", JointType.REVOLUTE, mass=mass, inertia=inertia)
    except ModelError:
        moments = np.linalg.eigvalsh(inertia)
        if moments.min() < 0:
            why = "a principal moment is negative"
        else:
            why = "the largest exceeds the sum of the other two (triangle inequality); no rigid body has them"
        raise reader.error(inertia_el, element, f"<inertia> is not physically realisable: principal moments "
                                                f"{moments.tolist()} kg m^2 about the centre of mass, {why}") from None


def _joints(reader: _Reader, links: dict[str, _Link]) -> dict[str, _Joint]:
    joints: dict[str, _Joint] = {}
    for el in reader.root.findall("joint"):
        joint_name = reader.attr(el, "name", "<joint>")
        element = f"joint {joint_name!r}"
        if joint_name in joints:
            raise reader.error(el, element, f"a second joint named {joint_name!r} (the first is at line "
                                            f"{reader.lines[joints[joint_name].element]})")
        kind = reader.attr(el, "type", element)
        if kind in UNSUPPORTED:
            raise reader.error(el, element, f"type {kind!r}: {UNSUPPORTED[kind]}; supported: {', '.join(SUPPORTED)}")
        if kind not in SUPPORTED:
            raise reader.error(el, element, f"unknown joint type {kind!r}; supported: {', '.join(SUPPORTED)}")
        ends = {}
        for end in ("parent", "child"):
            end_el = reader.one(el, end, element, required=True)
            ends[end] = reader.attr(end_el, "link", element)
            if ends[end] not in links:
                raise reader.error(end_el, element, f"{end} link {ends[end]!r} is not defined")
        if ends["parent"] == ends["child"]:
            raise reader.error(el, element, f"link {ends['parent']!r} is both parent and child")
        origin = reader.origin(reader.one(el, "origin", element), element)
        axis_el = reader.one(el, "axis", element)
        axis = reader.floats(axis_el, "xyz", 3, element, default=(1.0, 0.0, 0.0))
        norm = float(np.linalg.norm(axis))
        if kind in MOVING and not norm > 0:
            raise reader.error(axis_el, element, "<axis xyz=\"0 0 0\">: the joint axis needs a direction")
        joints[joint_name] = _Joint(joint_name, kind, el, ends["parent"], ends["child"], origin,
                                    axis / norm if norm > 0 else axis, _limits(reader, el, kind, element),
                                    reader.one(el, "mimic", element))
    return joints


def _limits(reader: _Reader, el: ET.Element, kind: str, element: str) -> dict[str, float]:
    """``<limit>`` as Body's q_min, q_max, dq_max, effort_max.

    Exported URDFs often write ``lower = upper`` and zero effort and velocity for "not given";
    such values leave the limit unknown (infinite), since a joint with no stroke would be fixed.
    """
    limit_el = reader.one(el, "limit", element, required=kind in ("revolute", "prismatic"))
    if limit_el is None:
        return {}
    limits: dict[str, float] = {}
    values = {}
    for key in ("lower", "upper", "velocity", "effort"):
        required = key in ("velocity", "effort") and kind != "continuous"
        if limit_el.get(key) is None and required:
            raise reader.error(limit_el, element, f"<limit> needs the attribute {key!r}")
        if limit_el.get(key) is not None:
            values[key] = float(reader.floats(limit_el, key, 1, element)[0])
    if kind != "continuous" and "lower" in values and "upper" in values and values["lower"] != values["upper"]:
        if values["lower"] > values["upper"]:
            raise reader.error(limit_el, element, f"<limit> lower {values['lower']} exceeds upper {values['upper']}")
        limits["q_min"], limits["q_max"] = values["lower"], values["upper"]
    for key, target in (("velocity", "dq_max"), ("effort", "effort_max")):
        if key in values:
            if values[key] < 0:
                raise reader.error(limit_el, element, f"<limit {key}=\"{values[key]}\">: expected a value >= 0")
            if values[key] > 0:
                limits[target] = values[key]
    return limits


def _check_locks(reader: _Reader, joints: dict[str, _Joint], lock: dict[str, float]) -> None:
    for joint_name, value in lock.items():
        if joint_name not in joints:
            raise reader.error(None, f"lock {joint_name!r}", f"no joint named {joint_name!r} in the file")
        joint = joints[joint_name]
        if joint.type not in MOVING:
            raise reader.error(joint.element, f"joint {joint_name!r}", f"lock: a {joint.type} joint cannot be locked")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise reader.error(joint.element, f"joint {joint_name!r}", f"lock: expected a finite number, got {value!r}")
    for joint in joints.values():
        if joint.mimic is not None and joint.name not in lock:
            raise reader.error(joint.mimic, f"joint {joint.name!r}",
                               f"mimic joints are not supported (it follows joint {joint.mimic.get('joint')!r}); "
                               f"lock it at a value, e.g. lock={{{joint.name!r}: 0.0}}")


def _tree(reader: _Reader, links: dict[str, _Link], joints: dict[str, _Joint]) -> dict[str, _Joint]:
    """The parent joint of every link but the root; one root, no loops, everything connected."""
    parent_of: dict[str, _Joint] = {}
    for joint in joints.values():
        if joint.child in parent_of:
            first = parent_of[joint.child]
            raise reader.error(joint.element, f"joint {joint.name!r}",
                               f"link {joint.child!r} already has the parent joint {first.name!r} (line "
                               f"{reader.lines[first.element]}): a link with two parents closes a kinematic "
                               f"loop, which a serial chain cannot have")
        parent_of[joint.child] = joint
    roots = [n for n in links if n not in parent_of]
    if not roots:
        raise reader.error(reader.root, None, "every link has a parent joint: the joints form a closed loop")
    if len(roots) > 1:
        raise reader.error(links[roots[1]].element, f"link {roots[1]!r}",
                           f"not connected to the root link {roots[0]!r}: the file describes "
                           f"{len(roots)} separate trees (roots: {', '.join(roots)})")
    # One walk down from the root reaches every link of a tree; the links it misses hang on a loop.
    # (Walking up from each link instead costs the depth per link: quadratic on long chains.)
    children: dict[str, list[str]] = {}
    for joint in joints.values():
        children.setdefault(joint.parent, []).append(joint.child)
    reached = {roots[0]}
    stack = [roots[0]]
    while stack:
        for child in children.get(stack.pop(), ()):
            if child not in reached:
                reached.add(child)
                stack.append(child)
    for link_name in links:
        if link_name not in reached:
            joint = parent_of[link_name]
            raise reader.error(joint.element, f"joint {joint.name!r}",
                               f"link {link_name!r} is on a closed loop of joints, not connected to the root "
                               f"link {roots[0]!r}")
    return parent_of


def _path_to(link: str, parent_of: dict[str, _Joint]) -> list[_Joint]:
    path: list[_Joint] = []
    while link in parent_of:
        path.append(parent_of[link])
        link = parent_of[link].parent
    return path[::-1]


def _chain(reader: _Reader, links: dict[str, _Link], joints: dict[str, _Joint], parent_of: dict[str, _Joint],
           lock: dict[str, float], tip: str | None) -> list[_Joint]:
    """The moving joints from the root outwards; every other moving joint is an error."""
    moving = [j for j in joints.values() if j.type in MOVING and j.name not in lock]
    if tip is not None:
        if tip not in links:
            raise reader.error(None, f"tip {tip!r}", "no link of that name in the file")
        path = _path_to(tip, parent_of)
    else:
        if not moving:
            raise reader.error(reader.root, None, "no moving joint (revolute, continuous or prismatic)")
        path = max((_path_to(j.child, parent_of) for j in moving), key=len)
    on_path = {j.name for j in path}
    for joint in moving:
        if joint.name not in on_path:
            end = f"tip link {tip!r}" if tip is not None else f"link {path[-1].child!r}"
            advice = (f"lock it (lock={{{joint.name!r}: value}})" if tip is not None else
                      "choose the chain with tip=LINK and lock the joints of the other branches")
            raise reader.error(joint.element, f"joint {joint.name!r}",
                               f"not on the chain from the root link to {end}: the tree branches; {advice}")
    chain = [j for j in path if j.type in MOVING and j.name not in lock]
    if not chain:
        raise reader.error(reader.root, None, f"no moving joint between the root link and tip link {tip!r}")
    return chain


def _joint_motion(joint: _Joint, value: float) -> Transform:
    if joint.type == "prismatic":
        return Transform(None, joint.axis * value)
    return Transform(axis_rotation(joint.axis, *cos_sin_radians(value)))


def _robot(reader: _Reader, name: str, links: dict[str, _Link], joints: dict[str, _Joint],
           parent_of: dict[str, _Joint], chain: list[_Joint], lock: dict[str, float], tip: str | None) -> Robot:
    body_of_link = {j.child: k for k, j in enumerate(chain)}
    children: dict[str, list[_Joint]] = {}
    for joint in joints.values():
        children.setdefault(joint.parent, []).append(joint)

    # Every link's owner body (-1: the fixed base) and its placement in the owner's link frame.
    root = next(n for n in links if n not in parent_of)
    owner: dict[str, int] = {root: -1}
    placement: dict[str, Transform] = {root: Transform()}
    stack = [root]
    while stack:
        link = stack.pop()
        for joint in children.get(link, []):
            if joint.child in body_of_link:
                owner[joint.child] = body_of_link[joint.child]
                placement[joint.child] = Transform()
            else:
                owner[joint.child] = owner[link]
                step = joint.origin
                if joint.name in lock:
                    step = step @ _joint_motion(joint, float(lock[joint.name]))
                placement[joint.child] = placement[link] @ step
            stack.append(joint.child)

    owned: dict[int, list[str]] = {}
    for link_name, k_owner in owner.items():
        owned.setdefault(k_owner, []).append(link_name)
    frames = [frame_on_axis(j.axis) for j in chain]
    bodies = []
    points = []
    for k, joint in enumerate(chain):
        parent_frame = frames[k - 1] if k > 0 else np.eye(3)
        at_parent = placement[joint.parent] @ joint.origin
        orientation = parent_frame.T @ at_parent.rotation @ frames[k]
        offset = parent_frame.T @ at_parent.p
        parts = []
        for link_name in owned.get(k, ()):
            link, place = links[link_name], placement[link_name]
            parts.append((link.mass, place.p + place.rotation @ link.com,
                          place.rotation @ link.inertia_com @ place.rotation.T))
            if link_name != joint.child:
                points.append(BodyPoint(link_name, k, frames[k].T @ place.p))
        mass, com, inertia = combine_mass(parts)
        element = f"joint {joint.name!r}"

        def err(what: str, joint=joint, element=element):
            return reader.error(joint.element, element, what)

        bodies.append(make_body(err, name=joint.child, joint=_JOINT_TYPES[joint.type], rotation=orientation.T,
                                offset=offset, mass=mass, com=frames[k].T @ com,
                                inertia=frames[k].T @ inertia @ frames[k], joint_name=joint.name, **joint.limits))
    robot_tip = ""
    if tip is not None and tip != chain[-1].child:
        robot_tip = tip
    return make_robot(lambda what: reader.error(None, None, what), name=name, bodies=tuple(bodies),
                      points=tuple(points), tip=robot_tip)


_JOINT_TYPES = {"revolute": JointType.REVOLUTE, "continuous": JointType.REVOLUTE, "prismatic": JointType.PRISMATIC}
