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

import gc
import itertools
import math
import operator
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from xml.parsers import expat

import numpy as np

from serialdyn.io._geometry import Transform, axis_rotation, cos_sin_radians, frame_on_axis, rpy_matrices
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
INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
JOINT_PARTS = ("parent", "child", "origin", "axis", "limit", "mimic")
NO_TURN = (0.0, 0.0, 0.0)
X_AXIS = (1.0, 0.0, 0.0)

# Large files (tens of thousands of links) are read in one pass per kind of element that only
# collects elements and attribute texts; the numbers of all elements are then converted, checked
# and combined as arrays. Where a check fails, the element at fault is found by the per-element
# check (`_Reader.floats`), so that the error names the first such element in the file.


class _Reader:
    """The parsed file and its located errors; an element's line is looked up when a message needs it."""

    def __init__(self, path: Path):
        self.path = path
        try:
            self.data = path.read_bytes()
        except OSError as exc:
            raise DescriptionError(f"cannot read: {exc.strerror}", file=path) from None
        builder = ET.TreeBuilder()
        parser = expat.ParserCreate()
        # The builder's own methods, not Python functions: no Python call per element.
        parser.StartElementHandler = builder.start
        parser.EndElementHandler = builder.end
        try:
            parser.Parse(self.data, True)
        except expat.ExpatError as exc:
            raise DescriptionError(f"invalid XML: {expat.errors.messages[exc.code]} (column {exc.offset + 1})",
                                   file=path, line=exc.lineno) from None
        self.root = builder.close()
        self._lines: dict[int, int] | None = None

    def line(self, el: ET.Element | None) -> int | None:
        """The line of ``el``. The lines come from a second pass of the parser, made the first time
        a message needs one: recording them while building the tree took a third of the load time."""
        if el is None:
            return None
        if self._lines is None:
            lines: list[int] = []
            parser = expat.ParserCreate()
            parser.StartElementHandler = lambda _tag, _attrs: lines.append(parser.CurrentLineNumber)
            parser.Parse(self.data, True)
            self._lines = {id(e): n for e, n in zip(self.root.iter(), lines, strict=True)}
        return self._lines.get(id(el))

    def error(self, el: ET.Element | None, element: str | None, what: str) -> DescriptionError:
        return DescriptionError(what, file=self.path, line=self.line(el), element=element)

    def attr(self, el: ET.Element, name: str, element: str) -> str:
        value = el.get(name)
        if value is None or not value.strip():
            raise self.error(el, element, f"<{el.tag}> needs the attribute {name!r}")
        return value.strip()

    def floats(self, el: ET.Element | None, name: str, count: int, element: str, default=None) -> np.ndarray:
        """The attribute ``name`` of one element as ``count`` finite numbers; the located error if not."""
        if el is None or el.get(name) is None:
            if default is None:
                raise self.error(el, element, f"<{'?' if el is None else el.tag}> needs the attribute {name!r}")
            return np.array(default, dtype=float)
        text = el.get(name, "")
        try:
            numbers = [float(t) for t in text.split()]
        except ValueError:
            numbers = None
        if numbers is None or len(numbers) != count or not all(abs(x) <= MAX_NUMBER for x in numbers):
            kind = "a number" if count == 1 else f"{count} numbers separated by spaces"
            raise self.error(el, element, f"<{el.tag} {name}=\"{text}\">: expected {kind} (finite, each "
                                          f"|value| <= {MAX_NUMBER:g})")
        return np.array(numbers)

    def numbers(self, items: Sequence[tuple[ET.Element | None, str]], name: str, count: int,
                default: tuple[float, ...] | None = None) -> np.ndarray:
        """:meth:`floats` of every ``(element, element name)`` of ``items``, shape (len(items), count),
        converted at once."""
        texts = [None if el is None else el.get(name) for el, _ in items]
        if default is not None:
            fallback = " ".join(map(repr, default))
            texts = [fallback if t is None else t for t in texts]
        values = None
        if None not in texts:
            try:
                if count == 1:
                    # float() takes the surrounding blanks that split() would drop, and refuses two numbers.
                    values = np.array(list(map(float, texts)), dtype=float)
                else:
                    words = [t.split() for t in texts]
                    if set(map(len, words)) <= {count}:
                        values = np.array(list(map(float, itertools.chain.from_iterable(words))), dtype=float)
            except ValueError:
                values = None
        if values is not None and bool((np.abs(values) <= MAX_NUMBER).all()):
            return values.reshape(len(items), count)
        # Some text is missing or wrong: checked one by one, the first such element raises its error.
        return np.array([self.floats(el, name, count, element, default) for el, element in items]).reshape(-1, count)

    def scalars(self, items: Sequence[tuple[ET.Element, str]], names: tuple[str, ...]) -> np.ndarray:
        """The attributes ``names`` (at least two) of every element of ``items``, one number each,
        shape (len(items), len(names)), read in one pass."""
        get = operator.itemgetter(*names)
        try:
            texts = [get(el.attrib) for el, _ in items]
            values = np.array(list(map(float, itertools.chain.from_iterable(texts))), dtype=float)
        except (KeyError, ValueError):
            values = None
        if values is not None and bool((np.abs(values) <= MAX_NUMBER).all()):
            return values.reshape(len(items), len(names))
        return np.column_stack([self.numbers(items, name, 1)[:, 0] for name in names])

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

    def parts(self, el: ET.Element, tags: tuple[str, ...], element: str) -> dict[str, ET.Element]:
        """The children of ``el`` with the given tags, by tag; a second child of one tag is an error."""
        found: dict[str, ET.Element] = {}
        for child in el:
            tag = child.tag
            if tag in tags:
                if tag in found:
                    raise self.error(child, element, f"more than one <{tag}>")
                found[tag] = child
        return found


@contextmanager
def _collector_paused() -> Iterator[None]:
    """Python's cycle collector paused while a file is read. The loader makes a few objects per
    element and number and no reference cycles; the collector's passes over them, which grow with
    the file, took 40 % of the time of a 40,000-link file."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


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
    with _collector_paused():
        reader = _Reader(Path(path))
        root = reader.root
        if root.tag != "robot":
            raise reader.error(root, None, f"the root element is <{root.tag}>, expected <robot>")
        xacro = next((el for el in root.iter() if el.tag.startswith("xacro:")), None)
        if xacro is not None:
            raise reader.error(xacro, f"<{xacro.tag}>", "unexpanded xacro; run `xacro` to produce a plain URDF first")
        name = root.get("name") or Path(path).stem
        links = _links(reader)
        joints = _joints(reader, links)
        lock = dict(lock or {})
        _check_locks(reader, joints, lock)
        tree = _tree(reader, links, joints)
        chain = _chain(reader, links, joints, tree, lock, tip)
        return _robot(reader, name, links, joints, tree, chain, lock, tip)


@dataclass
class _Links:
    """Every ``<link>`` in file order (a link is its index here), with its mass properties.

    ``mass`` (N,) in kg; ``com`` (N, 3) in m and ``inertia_com`` (N, 3, 3) in kg m^2 about the
    centre of mass, both in the link's frame; ``inertia_els`` the ``<inertia>`` of each link that
    has an ``<inertial>``.
    """

    names: list[str]
    index: dict[str, int]
    elements: list[ET.Element]
    mass: np.ndarray
    com: np.ndarray
    inertia_com: np.ndarray
    inertia_els: dict[int, ET.Element]


def _links(reader: _Reader) -> _Links:
    names: list[str] = []
    index: dict[str, int] = {}
    elements: list[ET.Element] = []
    inertials: list[tuple[int, ET.Element | None, ET.Element, ET.Element, str]] = []
    for el in reader.root.findall("link"):
        link_name = reader.attr(el, "name", "<link>")
        element = f"link {link_name!r}"
        if link_name in index:
            raise reader.error(el, element, f"a second link named {link_name!r} (the first is at line "
                                            f"{reader.line(elements[index[link_name]])})")
        index[link_name] = len(names)
        names.append(link_name)
        elements.append(el)
        found = el.findall("inertial")
        if len(found) > 1:
            raise reader.error(found[1], element, "more than one <inertial>")
        if found:
            inertial = found[0]
            parts = reader.parts(inertial, ("origin", "mass", "inertia"), element)
            for tag in ("mass", "inertia"):
                if tag not in parts:
                    raise reader.error(inertial, element, f"missing <{tag}>")
            inertials.append((len(names) - 1, parts.get("origin"), parts["mass"], parts["inertia"], element))
    if not names:
        raise reader.error(reader.root, None, "no <link> elements")
    n = len(names)
    mass, com, inertia_com = np.zeros(n), np.zeros((n, 3)), np.zeros((n, 3, 3))
    if inertials:
        rows = np.array([i for i, *_ in inertials])
        origins = [(origin, element) for _, origin, _, _, element in inertials]
        xyz = reader.numbers(origins, "xyz", 3, NO_TURN)
        rpy = reader.numbers(origins, "rpy", 3, NO_TURN)
        masses = reader.numbers([(m, element) for _, _, m, _, element in inertials], "value", 1)[:, 0]
        inertia_items = [(i, element) for _, _, _, i, element in inertials]
        v = reader.scalars(inertia_items, INERTIA_KEYS)
        negative = np.flatnonzero(masses < 0)
        if negative.size:
            _, _, mass_el, _, element = inertials[negative[0]]
            raise reader.error(mass_el, element, f"<mass value=\"{masses[negative[0]]:g}\">: expected a mass >= 0 kg")
        inertia = v[:, [0, 1, 2, 1, 3, 4, 2, 4, 5]].reshape(-1, 3, 3)
        turned = np.flatnonzero(rpy.any(axis=1))
        if turned.size:
            rotation = rpy_matrices(rpy[turned])
            inertia[turned] = rotation @ inertia[turned] @ rotation.transpose(0, 2, 1)
        mass[rows], com[rows], inertia_com[rows] = masses, xyz, inertia
    return _Links(names, index, elements, mass, com, inertia_com, {i: el for i, _, _, el, _ in inertials})


def _check_inertias(reader: _Reader, links: _Links, owner: np.ndarray) -> None:
    """Each link's own inertia, where it enters the chain's dynamics; a warning for the dropped ones.

    Links that stay with the fixed base (``owner`` -1: the root link, a floating base's trunk, the
    other legs of a tree) never move, so their inertia changes no joint force: a non-physical one is
    reported and dropped rather than refused, as exported files often carry placeholders there.
    """
    dropped = []
    for i in _suspects(links, np.fromiter(links.inertia_els, dtype=int, count=len(links.inertia_els))):
        fault = inertia_fault(links.mass[i], links.com[i], links.inertia_com[i])
        if fault is None:
            continue
        name, el = links.names[i], links.inertia_els[i]
        if owner[i] < 0:
            dropped.append(f"{name!r} (line {reader.line(el)}: {fault})")
            continue
        raise reader.error(el, f"link {name!r}", f"<inertia> is not physically realisable: {fault}")
    if dropped:
        warnings.warn(DescriptionWarning(
            f"{reader.path}: non-physical inertias of links that stay with the fixed base, dropped (they change "
            f"no joint force): {'; '.join(dropped)}"), stacklevel=3)


def _suspects(links: _Links, rows: np.ndarray) -> list[int]:
    """The links of ``rows`` whose inertia may fail :func:`serialdyn.model.inertia_fault`, screened
    all at once with a slightly looser tolerance (large files have tens of thousands)."""
    if not rows.size:
        return []
    inertia, com, mass = links.inertia_com[rows], links.com[rows], links.mass[rows]
    size2 = np.maximum(np.einsum("ki,ki->k", com, com), INERTIA_SIZE_FLOOR**2)
    # Half the tolerance: anything near it is checked exactly.
    tol = 0.5 * (INERTIA_RTOL * np.maximum(np.trace(inertia, axis1=1, axis2=2), mass * size2) + INERTIA_ATOL)
    asym = np.abs(inertia - inertia.transpose(0, 2, 1)).max(axis=(1, 2))
    moments = np.linalg.eigvalsh(0.5 * (inertia + inertia.transpose(0, 2, 1)))
    bad = (asym > tol) | (moments[:, 0] < -tol) | (moments[:, 2] > moments[:, 0] + moments[:, 1] + tol)
    return [int(i) for i in rows[bad]]


@dataclass
class _Joints:
    """Every ``<joint>`` in file order (a joint is its index here); links by their index in :class:`_Links`.

    ``xyz`` (N, 3), m, and ``rotation`` (an orientation, or None for none) are the joint's
    ``origin``; ``axis`` (N, 3) its unit axis (as written for fixed joints, whose axis is unused).
    """

    names: list[str]
    index: dict[str, int]
    types: list[str]
    elements: list[ET.Element]
    parent: list[int]
    child: list[int]
    xyz: np.ndarray
    rotation: list[np.ndarray | None]
    axis: np.ndarray
    limits: list[dict[str, float]]
    mimic: list[ET.Element | None]

    def origin(self, j: int) -> Transform:
        return Transform(self.rotation[j], self.xyz[j])


def _joints(reader: _Reader, links: _Links) -> _Joints:
    names: list[str] = []
    index: dict[str, int] = {}
    types: list[str] = []
    elements: list[ET.Element] = []
    parent: list[int] = []
    child: list[int] = []
    origins: list[tuple[ET.Element | None, str]] = []
    axes: list[tuple[ET.Element | None, str]] = []
    limits: list[dict[str, float]] = []
    mimic: list[ET.Element | None] = []
    for el in reader.root.findall("joint"):
        joint_name = reader.attr(el, "name", "<joint>")
        element = f"joint {joint_name!r}"
        if joint_name in index:
            raise reader.error(el, element, f"a second joint named {joint_name!r} (the first is at line "
                                            f"{reader.line(elements[index[joint_name]])})")
        kind = reader.attr(el, "type", element)
        if kind in UNSUPPORTED:
            raise reader.error(el, element, f"type {kind!r}: {UNSUPPORTED[kind]}; supported: {', '.join(SUPPORTED)}")
        if kind not in SUPPORTED:
            raise reader.error(el, element, f"unknown joint type {kind!r}; supported: {', '.join(SUPPORTED)}")
        parts = reader.parts(el, JOINT_PARTS, element)
        ends = []
        for end in ("parent", "child"):
            end_el = parts.get(end)
            if end_el is None:
                raise reader.error(el, element, f"missing <{end}>")
            link_name = reader.attr(end_el, "link", element)
            if link_name not in links.index:
                raise reader.error(end_el, element, f"{end} link {link_name!r} is not defined")
            ends.append(links.index[link_name])
        if ends[0] == ends[1]:
            raise reader.error(el, element, f"link {links.names[ends[0]]!r} is both parent and child")
        index[joint_name] = len(names)
        names.append(joint_name)
        types.append(kind)
        elements.append(el)
        parent.append(ends[0])
        child.append(ends[1])
        origins.append((parts.get("origin"), element))
        axes.append((parts.get("axis"), element))
        limits.append(_limits(reader, parts.get("limit"), el, kind, element))
        mimic.append(parts.get("mimic"))
    xyz = reader.numbers(origins, "xyz", 3, NO_TURN)
    rpy = reader.numbers(origins, "rpy", 3, NO_TURN)
    rotation: list[np.ndarray | None] = [None] * len(names)
    turned = np.flatnonzero(rpy.any(axis=1))
    for j, r in zip(turned.tolist(), rpy_matrices(rpy[turned]), strict=True):
        rotation[j] = r
    axis = reader.numbers(axes, "xyz", 3, X_AXIS)
    for j, kind in enumerate(types):
        if kind in MOVING:
            axis[j] = _unit_axis(reader, axis[j], *axes[j])
    return _Joints(names, index, types, elements, parent, child, xyz, rotation, axis, limits, mimic)


def _unit_axis(reader: _Reader, axis: np.ndarray, axis_el: ET.Element | None, element: str) -> np.ndarray:
    # Scaled first: the norm of a subnormal axis such as 1e-320 0 0 underflows to zero.
    big = float(np.abs(axis).max())
    norm = big * float(np.linalg.norm(axis / big)) if big > 0 else 0.0
    if not norm >= MIN_AXIS_NORM:
        raise reader.error(axis_el, element, f"<axis xyz=\"{'' if axis_el is None else axis_el.get('xyz')}\">: "
                                             f"the joint axis needs a direction, expected a vector of length "
                                             f"about 1 (at least {MIN_AXIS_NORM:g})")
    return axis / norm


def _limits(reader: _Reader, limit_el: ET.Element | None, el: ET.Element, kind: str, element: str
            ) -> dict[str, float]:
    """``<limit>`` as Body's q_min, q_max, dq_max, effort_max.

    Exported URDFs often write ``lower = upper`` and zero effort and velocity for "not given";
    such values leave the limit unknown (infinite), since a joint with no stroke would be fixed.
    """
    if limit_el is None:
        if kind in ("revolute", "prismatic"):
            raise reader.error(el, element, "missing <limit>")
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


def _check_locks(reader: _Reader, joints: _Joints, lock: dict[str, float]) -> None:
    for joint_name, value in lock.items():
        if joint_name not in joints.index:
            raise reader.error(None, f"lock {joint_name!r}", f"no joint named {joint_name!r} in the file")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise reader.error(joints.elements[joints.index[joint_name]], f"joint {joint_name!r}",
                               f"lock: expected a finite number, got {value!r}")
    # Locking a fixed joint holds what is already held.
    for joint_name in [n for n in lock if joints.types[joints.index[n]] not in MOVING]:
        del lock[joint_name]


@dataclass
class _Tree:
    """The links as a tree: ``parent_of[link]``, the joint whose child it is (-1 for the root);
    ``order``, every joint after the joint of its parent link; ``depth[link]``, joints from the root."""

    root: int
    parent_of: list[int]
    order: list[int]
    depth: list[int]

    def path_to(self, link: int, joints: _Joints) -> list[int]:
        """The joints from the root link to ``link``."""
        path: list[int] = []
        while self.parent_of[link] >= 0:
            path.append(self.parent_of[link])
            link = joints.parent[self.parent_of[link]]
        return path[::-1]


def _tree(reader: _Reader, links: _Links, joints: _Joints) -> _Tree:
    """One root, no loops, everything connected."""
    parent_of = [-1] * len(links.names)
    for j, c in enumerate(joints.child):
        first = parent_of[c]
        if first >= 0:
            raise reader.error(joints.elements[j], f"joint {joints.names[j]!r}",
                               f"link {links.names[c]!r} already has the parent joint {joints.names[first]!r} (line "
                               f"{reader.line(joints.elements[first])}): a link with two parents closes a kinematic "
                               f"loop, which a serial chain cannot have")
        parent_of[c] = j
    roots = [i for i, j in enumerate(parent_of) if j < 0]
    if not roots:
        raise reader.error(reader.root, None, "every link has a parent joint: the joints form a closed loop")
    names = links.names
    if len(roots) > 1:
        raise reader.error(links.elements[roots[1]], f"link {names[roots[1]]!r}",
                           f"not connected to the root link {names[roots[0]]!r}: the file describes "
                           f"{len(roots)} separate trees (roots: {', '.join(names[i] for i in roots)})")
    # One walk down from the root reaches every link of a tree; the links it misses hang on a loop.
    # (Walking up from each link instead costs the depth per link: quadratic on long chains.)
    children: list[list[int]] = [[] for _ in names]
    for j, p in enumerate(joints.parent):
        children[p].append(j)
    depth = [-1] * len(names)
    depth[roots[0]] = 0
    order: list[int] = []
    stack = [roots[0]]
    while stack:
        link = stack.pop()
        for j in children[link]:
            c = joints.child[j]
            depth[c] = depth[link] + 1
            order.append(j)
            stack.append(c)
    if len(order) < len(joints.names):
        link = depth.index(-1)
        j = parent_of[link]
        raise reader.error(joints.elements[j], f"joint {joints.names[j]!r}",
                           f"link {names[link]!r} is on a closed loop of joints, not connected to the root "
                           f"link {names[roots[0]]!r}")
    return _Tree(roots[0], parent_of, order, depth)


def _chain(reader: _Reader, links: _Links, joints: _Joints, tree: _Tree, lock: dict[str, float],
           tip: str | None) -> list[int]:
    """The moving joints from the root outwards.

    With ``tip``, the moving joints off the path to it are locked at zero (``lock`` adds to and
    overrides that) and listed in a warning. Without it, every moving joint must lie on one path.
    A ``<mimic>`` joint follows another and is no independent joint: it must be locked or off the
    chain. Every such requirement is reported at once, in command-line syntax.
    """
    moving = [j for j, kind in enumerate(joints.types) if kind in MOVING and joints.names[j] not in lock]
    if tip is not None:
        if tip not in links.index:
            raise reader.error(None, f"tip {tip!r}", "no link of that name in the file")
        path = tree.path_to(links.index[tip], joints)
    else:
        if not moving:
            raise reader.error(reader.root, None, "no moving joint (revolute, continuous or prismatic)")
        path = tree.path_to(joints.child[max(moving, key=lambda j: tree.depth[joints.child[j]])], joints)
    on_path = set(path)
    off = [j for j in moving if j not in on_path]
    if tip is not None and off:
        for j in off:
            lock[joints.names[j]] = 0.0
        warnings.warn(DescriptionWarning(
            f"{reader.path}: {len(off)} joint(s) off the chain to tip link {tip!r} locked at 0 (override with "
            f"--lock JOINT=VALUE): {', '.join(joints.names[j] for j in off)}"), stacklevel=3)
        off = []
    mimics = [j for j in moving if joints.mimic[j] is not None and j in on_path]
    if off or mimics:
        first = (off or mimics)[0]
        problems = []
        if off:
            parents = set(joints.parent)
            leaves = [n for i, n in enumerate(links.names) if i not in parents]
            problems.append(
                f"the tree branches: {len(off)} moving joint(s) are not on the chain from the root link to link "
                f"{links.names[joints.child[path[-1]]]!r} ({', '.join(joints.names[j] for j in off)}); choose the "
                f"chain with --tip LINK (leaf links: {', '.join(leaves[:12])}{', ...' if len(leaves) > 12 else ''}), "
                f"which locks the others at 0")
        for j in mimics:
            mimic = joints.mimic[j]
            problems.append(f"mimic joints are not supported: joint {joints.names[j]!r} (line "
                            f"{reader.line(mimic)}) follows joint {mimic.get('joint')!r}; "
                            f"lock it with --lock {joints.names[j]}=0 or end the chain before it with --tip")
        el = joints.mimic[first] if first in mimics and not off else joints.elements[first]
        raise reader.error(el, f"joint {joints.names[first]!r}", "; ".join(problems))
    chain = [j for j in path if joints.types[j] in MOVING and joints.names[j] not in lock]
    if not chain:
        raise reader.error(reader.root, None, f"no moving joint between the root link and tip link {tip!r}")
    return chain


def _joint_motion(joints: _Joints, j: int, value: float) -> Transform:
    if joints.types[j] == "prismatic":
        return Transform(None, joints.axis[j] * value)
    return Transform(axis_rotation(joints.axis[j], *cos_sin_radians(value)))


def _robot(reader: _Reader, name: str, links: _Links, joints: _Joints, tree: _Tree, chain: list[int],
           lock: dict[str, float], tip: str | None) -> Robot:
    body_of_link = {joints.child[j]: k for k, j in enumerate(chain)}

    # Every link's owner body (-1: the fixed base) and its placement (rotation, position) in the
    # owner's link frame, from the root outwards; a link is a body's frame or rigidly on one.
    count = len(links.names)
    owner = [-1] * count
    rotation: list[np.ndarray] = [np.eye(3)] * count
    position: list[np.ndarray] = [np.zeros(3)] * count
    on_body: list[int] = []
    for j in tree.order:
        c, p = joints.child[j], joints.parent[j]
        if c in body_of_link:
            owner[c] = body_of_link[c]
            continue
        owner[c] = owner[p]
        on_body.append(c)
        step_rotation, step_p = joints.rotation[j], joints.xyz[j]
        if joints.names[j] in lock:
            step = joints.origin(j) @ _joint_motion(joints, j, float(lock[joints.names[j]]))
            step_rotation, step_p = step.rotation, step.p
        r = rotation[p]
        position[c] = position[p] + r @ step_p
        rotation[c] = r if step_rotation is None else r @ step_rotation

    owners = np.array(owner)
    _check_inertias(reader, links, owners)
    n = len(chain)
    mass, first, inertia = _body_masses(links, owners, np.array(rotation), np.array(position), n)
    frames = [frame_on_axis(joints.axis[j]) for j in chain]
    bodies = []
    for k, j in enumerate(chain):
        parent_frame = frames[k - 1] if k > 0 else np.eye(3)
        p = joints.parent[j]
        at_parent = Transform(rotation[p], position[p]) @ joints.origin(j)
        orientation = parent_frame.T @ at_parent.rotation @ frames[k]
        offset = parent_frame.T @ at_parent.p
        com = first[k] / mass[k] if mass[k] > 0 else np.zeros(3)
        element = f"joint {joints.names[j]!r}"

        def err(what: str, el=joints.elements[j], element=element):
            return reader.error(el, element, what)

        bodies.append(make_body(err, name=links.names[joints.child[j]], joint=_JOINT_TYPES[joints.types[j]],
                                rotation=orientation.T, offset=offset, mass=float(mass[k]), com=frames[k].T @ com,
                                inertia=frames[k].T @ inertia[k] @ frames[k], joint_name=joints.names[j],
                                **joints.limits[j]))
    points = _points(links, owners, on_body, position, frames)
    robot_tip = ""
    if tip is not None and tip != links.names[joints.child[chain[-1]]]:
        robot_tip = tip
    return make_robot(lambda what: reader.error(None, None, what), name=name, bodies=tuple(bodies),
                      points=points, tip=robot_tip)


def _body_masses(links: _Links, owner: np.ndarray, rotation: np.ndarray, position: np.ndarray, n: int
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each body's mass (n,), first moment (n, 3) and inertia about its frame origin (n, 3, 3) in
    its link frame, from all its links at once (a body can carry tens of thousands)."""
    on = np.flatnonzero(owner >= 0)
    k, m, rot = owner[on], links.mass[on], rotation[on]
    c = position[on] + np.einsum("kij,kj->ki", rot, links.com[on])
    i_com = rot @ links.inertia_com[on] @ rot.transpose(0, 2, 1)
    # Parallel axes, as model.inertia_about_origin, for every link at once.
    shift = (np.einsum("k,ki,ki->k", m, c, c)[:, None, None] * np.eye(3)
             - m[:, None, None] * np.einsum("ki,kj->kij", c, c))
    mass = np.bincount(k, weights=m, minlength=n)
    first = np.zeros((n, 3))
    np.add.at(first, k, m[:, None] * c)
    inertia = np.zeros((n, 3, 3))
    np.add.at(inertia, k, i_com + shift)
    return mass, first, inertia


def _points(links: _Links, owner: np.ndarray, on_body: list[int], position: list[np.ndarray],
            frames: list[np.ndarray]) -> tuple[BodyPoint, ...]:
    """A point at the origin of every link rigidly on a body (not a body's own link), in the body
    frame, body by body."""
    on = np.array([i for i in on_body if owner[i] >= 0], dtype=int)
    if not on.size:
        return ()
    on = on[np.argsort(owner[on], kind="stable")]
    body = owner[on]
    at = np.einsum("kji,kj->ki", np.array(frames)[body], np.array([position[i] for i in on]))
    return tuple(BodyPoint(links.names[i], k, p) for i, k, p in zip(on.tolist(), body.tolist(), at, strict=True))


_JOINT_TYPES = {"revolute": JointType.REVOLUTE, "continuous": JointType.REVOLUTE, "prismatic": JointType.PRISMATIC}
