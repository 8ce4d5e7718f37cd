"""Arms from URDF files, read with yourdfpy (``pip install "ftw[urdf]"``).

The chain runs from ``base`` to ``tip``; fixed joints are folded into the links, the joints
named in ``lock`` are set to the angles given, and the rest must be revolute (or continuous)
joints about parallel axes: :func:`ftw.spatial.reduce.reduce_chain` does the reduction.
"""

from __future__ import annotations

import collections
import contextlib
import io
import logging
import math
import os
from pathlib import Path

import numpy as np

from ftw._compat import import_uninterrupted
from ftw._validation import FtwInputError
from ftw.spatial.reduce import PLANAR_TOLERANCE_DEG, ChainJoint, SpatialChain, reduce_chain, short_list

__all__ = ["from_urdf", "urdf_chain"]

_MOVABLE = {"revolute", "continuous", "prismatic"}


def _yourdfpy():
    try:
        yourdfpy = import_uninterrupted("yourdfpy")
        import_uninterrupted("lxml.etree")
    except ImportError:
        raise FtwInputError("urdf", 'reading URDF files needs yourdfpy: pip install "ftw[urdf]"') from None
    return yourdfpy


MAX_URDF_BYTES = 256 * 1024**2  # a URDF larger than this is not a robot description


def _shown(path) -> str:
    """The path as the user gave it, on one line and not too long, for messages."""
    text = " ".join(os.fspath(path).split()) if isinstance(path, (str, os.PathLike)) else repr(path)
    return text if len(text) <= 120 else text[:117] + "..."


def _read(path: Path) -> bytes:
    try:
        with open(path, "rb") as file:  # once: a FIFO or <(...) cannot be read twice
            data = file.read(MAX_URDF_BYTES + 1)
    except OSError as error:
        raise FtwInputError("urdf", f"{_shown(path)}: cannot read it ({error.strerror or error})") from None
    if len(data) > MAX_URDF_BYTES:
        raise FtwInputError(
            "urdf", f"{_shown(path)}: more than {MAX_URDF_BYTES // 1024**2} MiB: not a URDF file"
        )
    if not data.strip():
        raise FtwInputError("urdf", f"{_shown(path)}: the file is empty")
    return data


def _repeated(names) -> list[str]:
    """The names that occur more than once, sorted."""
    return sorted(name for name, count in collections.Counter(names).items() if count > 1)


def _load(path: Path, base: str | None = None):
    yourdfpy = _yourdfpy()
    data = _read(path)
    from lxml import etree

    try:  # strict first: yourdfpy's parser recovers from broken XML and reads what is left
        tree = etree.fromstring(
            data, etree.XMLParser(resolve_entities=False, no_network=True, huge_tree=False)
        )
    except etree.XMLSyntaxError as error:
        detail = " ".join(str(error).split())[:200]
        raise FtwInputError("urdf", f"{_shown(path)}: not well-formed XML ({detail})") from None
    root = _check_structure(tree, _shown(path), base)
    quiet = logging.getLogger("yourdfpy")
    level = quiet.level
    quiet.setLevel(logging.CRITICAL)
    try:
        robot = yourdfpy.URDF.load(
            io.BytesIO(data),
            build_scene_graph=True,
            load_meshes=False,
            build_collision_scene_graph=False,
            load_collision_meshes=False,
        )
    except Exception as error:  # lxml, KeyError, ValueError ...: every parse failure is the file's
        detail = " ".join(str(error).split()) or error.__class__.__name__
        raise FtwInputError(
            "urdf", f"{_shown(path)}: not a URDF file ftw can read ({detail[:200]})"
        ) from None
    finally:
        quiet.setLevel(level)
    if not robot.robot.links:
        raise FtwInputError("urdf", f"{_shown(path)}: the file describes no links")
    for joint in robot.robot.joints:
        values = [joint.origin] + ([] if joint.axis is None else [joint.axis])
        if not all(np.isfinite(np.asarray(v, dtype=float)).all() for v in values if v is not None):
            raise FtwInputError(
                "urdf", f"joint {joint.name} of {_shown(path)} has a non-finite origin or axis"
            )
    return robot, root


_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")


def _numbers(text, count: int):
    """``count`` floats from an attribute's text, or None (float() alone would read "0.3_5" as 0.35)."""
    words = str(text).split()
    try:
        values = [float(v) for v in words if "_" not in v]
    except ValueError:
        return None
    return values if len(values) == count == len(words) else None


def _check_structure(tree, shown: str, base: str | None) -> str | None:
    """What the URDF format requires of the tags ftw reads, said in its words before yourdfpy reads them.

    yourdfpy reports these as Python errors ("list index out of range" for an unknown joint type,
    "('name')" for a file that is not a robot); every link a joint names must exist, and the
    links must form a tree with one root (a loop has none; with two roots the chain's first link
    must be named, ``base``).  Returns the root (None for a file of no links).
    """
    if _tag(tree) != "robot":
        raise FtwInputError(
            "urdf", f"{shown}: not a URDF file (its top element is <{_tag(tree)}>, not <robot>)"
        )
    if tree.tag.startswith("{"):
        namespace = tree.tag[1 : tree.tag.index("}")]
        raise FtwInputError(
            "urdf",
            f"{shown}: its elements are in the XML namespace {namespace!r}, and URDF's are in none "
            '(remove xmlns="..." from <robot>)',
        )
    if not tree.get("name"):
        raise FtwInputError("urdf", f"{shown}: <robot> has no name (URDF requires <robot name=...>)")
    links = [link.get("name") for link in tree.findall("link")]
    if any(name is None for name in links):
        raise FtwInputError("urdf", f"{shown}: a <link> has no name")
    for kind, names in (("link", links), ("joint", [joint.get("name") for joint in tree.findall("joint")])):
        repeated = _repeated(name for name in names if name is not None)
        if repeated:
            raise FtwInputError(
                "urdf", f"{shown}: {kind} names must be unique; {', '.join(repeated)} repeats"
            )
    known = set(links)
    children, parents = [], set()
    for joint in tree.findall("joint"):
        name = joint.get("name")
        if name is None:
            raise FtwInputError("urdf", f"{shown}: a <joint> has no name")
        kind = joint.get("type")
        if kind not in _JOINT_TYPES:
            raise FtwInputError(
                "urdf", f"{shown}: joint {name} has type {kind!r}; URDF joints are {', '.join(_JOINT_TYPES)}"
            )
        ends = {}
        for tag in ("parent", "child"):
            element = joint.find(tag)
            link = None if element is None else element.get("link")
            if link is None:
                raise FtwInputError("urdf", f"{shown}: joint {name} has no <{tag} link=...>")
            if link not in known:
                raise FtwInputError("urdf", f"{shown}: joint {name}'s {tag} link {link!r} is not defined")
            ends[tag] = link
        if ends["child"] == ends["parent"]:
            raise FtwInputError("urdf", f"{shown}: joint {name} joins link {ends['child']!r} to itself")
        children.append(ends["child"])
        parents.add(ends["parent"])
        limit = joint.find("limit")
        for attribute in ("lower", "upper", "effort", "velocity"):
            text = None if limit is None else limit.get(attribute)
            if text is not None and _numbers(text, 1) is None:
                raise FtwInputError(
                    "urdf", f"{shown}: joint {name}'s <limit {attribute}={text!r}> is not a number"
                )
        for tag, attribute in (("origin", "xyz"), ("origin", "rpy"), ("axis", "xyz")):
            element = joint.find(tag)
            text = None if element is None else element.get(attribute)
            if text is not None and _numbers(text, 3) is None:
                raise FtwInputError(
                    "urdf", f"{shown}: joint {name}'s <{tag} {attribute}={text!r}> is not three numbers"
                )
    twice = _repeated(children)
    if twice:
        raise FtwInputError("urdf", f"{shown}: link {twice[0]} is the child of two joints (a loop)")
    below = set(children)
    roots = [name for name in links if name not in below]
    if links and not roots:
        raise FtwInputError(
            "urdf", f"{shown}: every link is the child of a joint, so the joints form a loop (no root link)"
        )
    # A link joined to nothing (a leftover "dummy") is no tree of its own: the root is the one
    # with joints below it, when there is one.
    trees = [name for name in roots if name in parents] or roots
    if len(trees) > 1 and base is None:
        raise FtwInputError(
            "base",
            f"{shown} has {len(trees)} root links ({short_list(trees)}): not one tree; choose the chain's "
            "first link with --base",
        )
    return trees[0] if trees else None


def _tag(element) -> str:
    """An element's tag without its namespace."""
    tag = element.tag if isinstance(element.tag, str) else "?"
    return tag.rsplit("}", 1)[-1]


def _chain_joints(robot, path: Path, base: str, tip: str):
    """The joints from ``base`` to ``tip``, base first."""
    joints_by_child = {j.child: j for j in robot.robot.joints}
    chain, link, seen = [], tip, {tip}
    while link != base:
        joint = joints_by_child.get(link)
        if joint is None:
            raise FtwInputError("tip", f"link {tip!r} is not below link {base!r} in {path.name}")
        chain.append(joint)
        link = joint.parent
        if link in seen:
            raise FtwInputError("urdf", f"{path.name}: the links above {tip!r} form a loop at {link!r}")
        seen.add(link)
    return chain[::-1]


def _leaves_below(robot, base: str) -> list[str]:
    children: dict[str, list[str]] = {}
    for joint in robot.robot.joints:
        children.setdefault(joint.parent, []).append(joint.child)
    leaves, stack, seen = [], [base], set()
    while stack:
        link = stack.pop()
        if link in seen:
            raise FtwInputError("urdf", f"the links below {base!r} form a loop at {link!r}")
        seen.add(link)
        below = children.get(link, [])
        if not below:
            leaves.append(link)
        stack.extend(below)
    return sorted(leaves)


def urdf_chain(path, *, base: str | None = None, tip: str | None = None) -> SpatialChain:
    """The serial chain of a URDF file from ``base`` (default its root link) to ``tip``.

    ``tip`` may be left out when only one leaf link lies below the base.
    """
    if isinstance(path, bytes) or not isinstance(path, (str, os.PathLike)):
        raise FtwInputError("urdf", f"expected the path of a URDF file, got {type(path).__name__}")
    if not os.fspath(path).strip():
        raise FtwInputError("urdf", "expected a path, got an empty string")
    for name, value in (("base", base), ("tip", tip)):
        if value is not None and not isinstance(value, str):
            raise FtwInputError(name, f"expected a link name, got {value!r}")
    path = Path(path)
    robot, root = _load(path, base)
    links = set(robot.link_map)
    if base is None:
        base = root or robot.base_link
    elif base not in links:
        raise FtwInputError("base", f"{path.name} has no link {base!r} (links: {short_list(links)})")
    if tip is None:
        leaves = _leaves_below(robot, base)
        if len(leaves) != 1:
            raise FtwInputError(
                "tip",
                f"{path.name} branches below {base!r}: choose the tip link, one of {short_list(leaves)}",
            )
        tip = leaves[0]
    elif tip not in links:
        raise FtwInputError("tip", f"{path.name} has no link {tip!r} (links: {short_list(links)})")
    joints = []
    for joint in _chain_joints(robot, path, base, tip):
        if joint.type == "fixed":
            continue
        if joint.type not in _MOVABLE:
            raise FtwInputError(
                "urdf",
                f"joint {joint.name} of {path.name} is {joint.type}; ftw needs a serial chain of "
                "revolute joints (continuous and locked prismatic joints are fine)",
            )
        if joint.mimic is not None:
            raise FtwInputError(
                "urdf",
                f"joint {joint.name} of {path.name} mimics {joint.mimic.joint}; ftw cannot reduce "
                "a chain with coupled joints",
            )
        if np.linalg.norm(joint.axis) < 1e-12:
            raise FtwInputError("urdf", f"joint {joint.name} of {path.name} has a zero axis")
        lower = upper = None
        if joint.type != "continuous":
            if joint.limit is None or joint.limit.lower is None or joint.limit.upper is None:
                raise FtwInputError(
                    "urdf",
                    f"joint {joint.name} of {path.name} is {joint.type} without <limit lower upper>; "
                    'give its limits, or make it type="continuous" if it turns freely',
                )
            lower, upper = float(joint.limit.lower), float(joint.limit.upper)
            if not (math.isfinite(lower) and math.isfinite(upper)) or lower > upper:
                raise FtwInputError(
                    "urdf", f"joint {joint.name} of {path.name}: limits [{lower}, {upper}] are not a range"
                )
        joints.append((joint, ChainJoint(joint.name, joint.type, lower, upper)))
    actuated = set(robot.actuated_joint_names)

    def frames(q):
        configuration = dict.fromkeys(robot.actuated_joint_names, 0.0)
        for (joint, _), value in zip(joints, q, strict=True):
            if joint.name in actuated:
                configuration[joint.name] = float(value)
        with contextlib.redirect_stdout(None):
            robot.update_cfg(configuration)
        points, axes = [], []
        for joint, _ in joints:
            frame = robot.get_transform(joint.child, base)  # the joint frame is its child link's
            points.append(frame[:3, 3])
            axis = frame[:3, :3] @ np.asarray(joint.axis, dtype=float)
            axes.append(axis / np.linalg.norm(axis))
        return np.array(points).reshape(-1, 3), np.array(axes).reshape(-1, 3), robot.get_transform(tip, base)

    name = robot.robot.name or path.stem
    return SpatialChain(name, path.name, "URDF", tuple(j for _, j in joints), frames)


def from_urdf(
    path,
    *,
    base: str | None = None,
    tip: str | None = None,
    lock=None,
    nominal=None,
    tool=None,
    failures=None,
    tolerate: int = 1,
    planar_tolerance: float = PLANAR_TOLERANCE_DEG,
    details: bool = False,
):
    """A planar arm from a URDF file, reduced the way the paper reduces the PA-10.

    Parameters
    ----------
    path : str or Path
        The URDF file.
    base, tip : str, optional
        Link names: the chain's first and last link (default the root, and the only leaf).
    lock : dict of str to float, optional
        Joints to lock: ``{"S1": 0, "S3": 0}``, degrees in the URDF's own joint coordinates
        (metres for a prismatic joint).  Every other movable joint is free.
    nominal : sequence of float, optional
        θ* of the free joints, degrees in the URDF's joint coordinates (default all 0).
    tool : (3,) array_like, optional
        Tool point in the tip link's frame, metres (default its origin).
    failures, tolerate : optional
        As for :class:`ftw.Arm` (ftw's joint numbers 1 ... n, in chain order).
    planar_tolerance : float
        Largest angle in degrees between free axes taken as parallel (default 0.01).
    details : bool
        Also return the :class:`~ftw.spatial.reduce.PlanarReduction` (joint names, offsets,
        the planarity found).

    Returns
    -------
    Arm, or (Arm, PlanarReduction) with ``details=True``

    Raises
    ------
    FtwInputError
        Naming the file, joint or link that is wrong: a file that does not parse, a missing link,
        an unknown lock, a prismatic free joint, free axes that are not parallel.
    """
    chain = urdf_chain(path, base=base, tip=tip)
    arm, reduction = reduce_chain(
        chain,
        lock=lock,
        nominal=nominal,
        tool=tool,
        failures=failures,
        tolerate=tolerate,
        planar_tolerance=planar_tolerance,
    )
    return (arm, reduction) if details else arm
