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
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from xml.parsers import expat

import numpy as np

from serialdyn.io._geometry import Transform, axis_rotation, cos_sin_radians, frame_on_axis, rpy_matrix
from serialdyn.io._model import make_body, make_robot
from serialdyn.io.errors import DescriptionError, DescriptionWarning
from serialdyn.model import (
    INERTIA_ATOL,
    INERTIA_RTOL,
    INERTIA_SIZE_FLOOR,
    MAX_NUMBER,
    BodyPoint,
    JointType,
    Robot,
    inertia_fault,
)

MOVING = ("revolute", "continuous", "prismatic")
MIN_AXIS_NORM = 1e-9
"""Shortest joint axis taken as a direction: shorter ones are typos or rounding, not unit vectors."""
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
    inertia_el: ET.Element | None = None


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
        # Plain floats first, one array at the end: a large file has hundreds of thousands of these.
        try:
            numbers = [float(t) for t in text.split()]
        except ValueError:
            numbers = None
        if numbers is None or len(numbers) != count or not all(abs(x) <= MAX_NUMBER for x in numbers):
            kind = "a number" if count == 1 else f"{count} numbers separated by spaces"
            raise self.error(el, element, f"<{el.tag} {name}=\"{text}\">: expected {kind} (finite, each "
                                          f"|value| <= {MAX_NUMBER:g})")
        return np.array(numbers)

    def scalar(self, el: ET.Element, name: str, element: str) -> float:
        """One finite number, as a Python float (the common case of ``floats``, without an array)."""
        text = el.get(name)
        try:
            x = float(text)
        except (TypeError, ValueError):
            x = math.nan
        if not abs(x) <= MAX_NUMBER:
            return float(self.floats(el, name, 1, element)[0])
        return x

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
        return Transform(rpy_matrix(rpy) if rpy.any() else None, xyz)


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
            mass = reader.scalar(mass_el, "value", element)
            inertia_el = reader.one(inertial, "inertia", element, required=True)
            v = {k: reader.scalar(inertia_el, k, element)
                 for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
            inertia = np.array([[v["ixx"], v["ixy"], v["ixz"]], [v["ixy"], v["iyy"], v["iyz"]],
                                [v["ixz"], v["iyz"], v["izz"]]])
            if mass < 0:
                raise reader.error(mass_el, element, f"<mass value=\"{mass:g}\">: expected a mass >= 0 kg")
            link.mass = mass
            link.com = origin.p
            link.inertia_com = origin.rotation @ inertia @ origin.rotation.T
            link.inertia_el = inertia_el
        links[link_name] = link
    if not links:
        raise reader.error(reader.root, None, "no <link> elements")
    return links


def _check_inertias(reader: _Reader, links: dict[str, _Link], owner: dict[str, int]) -> None:
    """Each link's own inertia, where it enters the chain's dynamics; a warning for the dropped ones.

    Links that stay with the fixed base (the root link, a floating base's trunk, the other legs of
    a tree) never move, so their inertia changes no joint force: a non-physical one is reported and
    dropped rather than refused, as exported files often carry placeholders there.
    """
    dropped = []
    for link in _suspects([link for link in links.values() if link.inertia_el is not None]):
        fault = inertia_fault(link.mass, link.com, link.inertia_com)
        if fault is None:
            continue
        if owner.get(link.name, -1) < 0:
            dropped.append(f"{link.name!r} (line {reader.lines.get(link.inertia_el)}: {fault})")
            continue
        raise reader.error(link.inertia_el, f"link {link.name!r}", f"<inertia> is not physically realisable: {fault}")
    if dropped:
        warnings.warn(DescriptionWarning(
            f"{reader.path}: non-physical inertias of links that stay with the fixed base, dropped (they change "
            f"no joint force): {'; '.join(dropped)}"), stacklevel=3)


def _suspects(links: list[_Link]) -> list[_Link]:
    """The links whose inertia may fail :func:`serialdyn.model.inertia_fault`, screened for all links
    at once with a slightly looser tolerance (large files have tens of thousands)."""
    if not links:
        return []
    inertia = np.array([link.inertia_com for link in links])
    com = np.array([link.com for link in links])
    mass = np.array([link.mass for link in links])
    size2 = np.maximum(np.einsum("ki,ki->k", com, com), INERTIA_SIZE_FLOOR**2)
    # Half the tolerance: anything near it is checked exactly below.
    tol = 0.5 * (INERTIA_RTOL * np.maximum(np.trace(inertia, axis1=1, axis2=2), mass * size2) + INERTIA_ATOL)
    asym = np.abs(inertia - inertia.transpose(0, 2, 1)).max(axis=(1, 2))
    moments = np.linalg.eigvalsh(0.5 * (inertia + inertia.transpose(0, 2, 1)))
    bad = (asym > tol) | (moments[:, 0] < -tol) | (moments[:, 2] > moments[:, 0] + moments[:, 1] + tol)
    return [links[i] for i in np.flatnonzero(bad)]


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
        # Scaled first: the norm of a subnormal axis such as 1e-320 0 0 underflows to zero.
        big = float(np.abs(axis).max())
        norm = big * float(np.linalg.norm(axis / big)) if big > 0 else 0.0
        if kind in MOVING and not norm >= MIN_AXIS_NORM:
            raise reader.error(axis_el, element, f"<axis xyz=\"{'' if axis_el is None else axis_el.get('xyz')}\">: "
                                                 f"the joint axis needs a direction, expected a vector of length "
                                                 f"about 1 (at least {MIN_AXIS_NORM:g})")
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
            values[key] = reader.scalar(limit_el, key, element)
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
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise reader.error(joint.element, f"joint {joint_name!r}", f"lock: expected a finite number, got {value!r}")
    # Locking a fixed joint holds what is already held.
    for joint_name in [n for n in lock if joints[n].type not in MOVING]:
        del lock[joint_name]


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
    """The moving joints from the root outwards.

    With ``tip``, the moving joints off the path to it are locked at zero (``lock`` adds to and
    overrides that) and listed in a warning. Without it, every moving joint must lie on one path.
    A ``<mimic>`` joint follows another and is no independent joint: it must be locked or off the
    chain. Every such requirement is reported at once, in command-line syntax.
    """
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
    off = [j for j in moving if j.name not in on_path]
    if tip is not None and off:
        for joint in off:
            lock[joint.name] = 0.0
        warnings.warn(DescriptionWarning(
            f"{reader.path}: {len(off)} joint(s) off the chain to tip link {tip!r} locked at 0 (override with "
            f"--lock JOINT=VALUE): {', '.join(j.name for j in off)}"), stacklevel=3)
        off = []
    mimics = [j for j in moving if j.mimic is not None and j.name in on_path]
    if off or mimics:
        first = (off or mimics)[0]
        problems = []
        if off:
            leaves = [n for n in links if n not in {j.parent for j in joints.values()}]
            problems.append(
                f"the tree branches: {len(off)} moving joint(s) are not on the chain from the root link to link "
                f"{path[-1].child!r} ({', '.join(j.name for j in off)}); choose the chain with --tip LINK "
                f"(leaf links: {', '.join(leaves[:12])}{', ...' if len(leaves) > 12 else ''}), which locks the "
                f"others at 0")
        for joint in mimics:
            problems.append(f"mimic joints are not supported: joint {joint.name!r} (line "
                            f"{reader.lines.get(joint.mimic)}) follows joint {joint.mimic.get('joint')!r}; "
                            f"lock it with --lock {joint.name}=0 or end the chain before it with --tip")
        element = f"joint {first.name!r}"
        el = first.mimic if first in mimics and not off else first.element
        raise reader.error(el, element, "; ".join(problems))
    chain = [j for j in path if j.type in MOVING and j.name not in lock]
    if not chain:
        raise reader.error(reader.root, None, f"no moving joint between the root link and tip link {tip!r}")
    return chain


def _combine(links: dict[str, _Link], placement: dict[str, Transform], names: list[str]
             ) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, centre of mass and inertia about the body frame origin of the links ``names`` (one
    array operation for all: a body can carry tens of thousands of fixed links)."""
    if not names:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    m = np.array([links[n].mass for n in names])
    rot = np.array([placement[n].rotation for n in names])
    origin = np.array([placement[n].p for n in names])
    c = origin + np.einsum("kij,kj->ki", rot, np.array([links[n].com for n in names]))
    i_com = np.einsum("kij,kjl,kml->kim", rot, np.array([links[n].inertia_com for n in names]), rot)
    # Parallel axes, as model.inertia_about_origin, for every link at once.
    shift = (np.einsum("k,ki,ki->k", m, c, c)[:, None, None] * np.eye(3)
             - m[:, None, None] * np.einsum("ki,kj->kij", c, c))
    mass = float(m.sum())
    return mass, (m @ c) / mass if mass > 0 else np.zeros(3), (i_com + shift).sum(axis=0)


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

    _check_inertias(reader, links, owner)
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
        names = owned.get(k, [])
        for link_name in names:
            if link_name != joint.child:
                points.append(BodyPoint(link_name, k, frames[k].T @ placement[link_name].p))
        mass, com, inertia = _combine(links, placement, names)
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
