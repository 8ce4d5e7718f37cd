"""Arms from Denavit-Hartenberg models, with the Robotics Toolbox for Python (``pip install "ftw[rtb]"``).

A model is a toolbox ``DHRobot`` (standard or modified DH), one of the toolbox's own DH models
by name (``"UR5"``, ``"Puma560"``), or a DH table in TOML::

    name = "my_arm"
    convention = "standard"        # or "modified" (Craig)
    tool = [0, 0, 0.1]             # optional: tool point in the last frame, metres
    nominal = [0, 90, 90]          # optional: θ* of every joint, degrees (default 0)

    [[joints]]
    name = "J1"                    # optional (default q1, q2, ...)
    a = 0.45                       # metres
    alpha = 0                      # degrees
    d = 0                          # metres
    offset = 0                     # degrees
    qlim = [-94, 94]               # degrees; leave out for a joint that turns freely
    # type = "prismatic"           # then d is the joint variable: give theta (deg), a, alpha;
                                   # offset and qlim in metres

:func:`to_dh` goes the other way: ftw's planar arm as a ``DHRobot``, for the toolbox's plots and
inverse kinematics.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from ftw._compat import import_uninterrupted
from ftw._validation import FtwInputError, check_arm, check_finite_array
from ftw.spatial.reduce import PLANAR_TOLERANCE_DEG, ChainJoint, SpatialChain, reduce_chain

__all__ = ["dh_chain", "from_dh", "load_dh", "to_dh"]

_JOINT_KEYS = {"name", "type", "a", "alpha", "d", "theta", "offset", "qlim"}
_TABLE_KEYS = {"name", "convention", "tool", "nominal", "joints"}


def _rtb():
    try:
        roboticstoolbox = import_uninterrupted("roboticstoolbox")
    except ImportError:
        raise FtwInputError(
            "dh", 'Denavit-Hartenberg models need the Robotics Toolbox for Python: pip install "ftw[rtb]"'
        ) from None
    return roboticstoolbox


def _checked(function, *args, **kwargs):
    """Run a validator; its complaint is about the DH table (the --dh argument)."""
    try:
        return function(*args, **kwargs)
    except FtwInputError as error:
        raise FtwInputError("dh", str(error)) from None


def _number(table: dict, key: str, where: str, default=0.0) -> float:
    value = table.get(key, default)
    return float(_checked(check_finite_array, value, f"{where}: {key}", shape=()))


def load_dh(path):
    """A ``DHRobot`` from a TOML DH table (see the module's docstring); also its tool and θ*.

    Returns
    -------
    (DHRobot, joint names, tool (3,) array or None, nominal (n,) degrees or None)
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8-sig"))
    except OSError as error:
        raise FtwInputError("dh", f"{path}: cannot read it ({error.strerror or error})") from None
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as error:
        raise FtwInputError("dh", f"{path}: not a valid TOML DH table ({error})") from None
    where = path.name
    unknown = set(data) - _TABLE_KEYS
    if unknown:
        raise FtwInputError("dh", f"{where}: unknown key(s) {', '.join(sorted(unknown))}")
    joints = data.get("joints")
    if not isinstance(joints, list) or not joints or not all(isinstance(j, dict) for j in joints):
        raise FtwInputError("dh", f"{where}: expected [[joints]] tables, one per joint, base first")
    convention = data.get("convention", "standard")
    if convention not in ("standard", "modified"):
        raise FtwInputError("dh", f"{where}: convention must be 'standard' or 'modified', got {convention!r}")
    rtb = _rtb()
    links = []
    for k, joint in enumerate(joints, start=1):
        here = f"{where}: joint {k}"
        unknown = set(joint) - _JOINT_KEYS
        if unknown:
            raise FtwInputError("dh", f"{here}: unknown key(s) {', '.join(sorted(unknown))}")
        kind = joint.get("type", "revolute")
        if kind not in ("revolute", "prismatic"):
            raise FtwInputError("dh", f"{here}: type must be 'revolute' or 'prismatic', got {kind!r}")
        name = joint.get("name", f"q{k}")
        if not isinstance(name, str) or not name:
            raise FtwInputError("dh", f"{here}: name must be a string, got {name!r}")
        a, d = _number(joint, "a", here), _number(joint, "d", here)
        alpha = math.radians(_number(joint, "alpha", here))
        offset = _number(joint, "offset", here)
        qlim = joint.get("qlim")
        if qlim is not None:
            qlim = _checked(check_finite_array, qlim, f"{here}: qlim", shape=(2,))
            if qlim[0] > qlim[1]:
                raise FtwInputError("dh", f"{here}: qlim must be [lower, upper], got {qlim.tolist()}")
        if kind == "revolute":
            if "theta" in joint:
                raise FtwInputError("dh", f"{here}: theta is for prismatic joints (revolute: use offset)")
            qlim = None if qlim is None else np.radians(qlim)
            make = rtb.RevoluteMDH if convention == "modified" else rtb.RevoluteDH
            link = make(a=a, alpha=alpha, d=d, offset=math.radians(offset), qlim=qlim, name=name)
        else:
            if "d" in joint:
                raise FtwInputError(
                    "dh", f"{here}: d is the variable of a prismatic joint (give theta, a, alpha)"
                )
            make = rtb.PrismaticMDH if convention == "modified" else rtb.PrismaticDH
            theta = math.radians(_number(joint, "theta", here))
            link = make(a=a, alpha=alpha, theta=theta, offset=offset, qlim=qlim, name=name)
        links.append(link)
    names = [link.name for link in links]
    if len(set(names)) != len(names):
        raise FtwInputError("dh", f"{where}: joint names must differ, got {names}")
    robot = rtb.DHRobot(links, name=str(data.get("name", path.stem)))
    tool = data.get("tool")
    tool = None if tool is None else _checked(check_finite_array, tool, f"{where}: tool", shape=(3,))
    nominal = data.get("nominal")
    if nominal is not None:
        nominal = _checked(check_finite_array, nominal, f"{where}: nominal", shape=(len(links),))
    return robot, names, tool, nominal


def _model(name: str):
    rtb = _rtb()
    models = sorted(n for n in dir(rtb.models.DH) if not n.startswith("_"))
    if name not in models:
        raise FtwInputError(
            "dh",
            f"no file {name!r} and no Robotics Toolbox DH model of that name (models: {', '.join(models)})",
        )
    return getattr(rtb.models.DH, name)()


def dh_chain(robot, source: str | None = None, names=None) -> SpatialChain:
    """The serial chain of a toolbox ``DHRobot``; its joints are ``names``, default q1, q2, ..."""
    rtb = _rtb()
    if not isinstance(robot, rtb.DHRobot):
        raise FtwInputError("dh", f"expected a roboticstoolbox DHRobot, got {type(robot).__name__}")
    names = [f"q{k}" for k in range(1, robot.n + 1)] if names is None else list(names)
    joints = []
    for name, link in zip(names, robot.links, strict=True):
        kind = "revolute" if link.isrevolute else "prismatic"
        qlim = link.qlim
        lower = upper = None
        if qlim is not None:
            lower, upper = (float(v) for v in np.asarray(qlim, dtype=float).reshape(2))
            if math.isnan(lower) or math.isnan(upper) or lower > upper:
                raise FtwInputError("dh", f"joint {name}: qlim must be [lower, upper], got {[lower, upper]}")
            lower = None if not math.isfinite(lower) else lower
            upper = None if not math.isfinite(upper) else upper
        if kind == "revolute" and lower is None and upper is None:
            kind = "continuous"
        joints.append(ChainJoint(name, kind, lower, upper))
    modified = bool(robot.mdh)
    flips = np.array([-1.0 if link.isflip else 1.0 for link in robot.links])

    def frames(q):
        q = np.asarray(q, dtype=float)
        poses = robot.fkine_all(q)  # base, then the frame after each link
        if len(poses) != len(q) + 1:
            raise RuntimeError(f"roboticstoolbox fkine_all gave {len(poses)} frames for {len(q)} joints")
        at = [poses[k + 1 if modified else k].A for k in range(len(q))]
        points = np.array([pose[:3, 3] for pose in at])
        axes = np.array([pose[:3, 2] for pose in at]) * flips[:, None]
        return points, axes, robot.fkine(q).A

    return SpatialChain(robot.name or "dh", source or f"DH model {robot.name}", "DH", tuple(joints), frames)


def from_dh(
    model,
    *,
    lock=None,
    nominal=None,
    tool=None,
    failures=None,
    tolerate: int = 1,
    planar_tolerance: float = PLANAR_TOLERANCE_DEG,
    details: bool = False,
):
    """A planar arm from a Denavit-Hartenberg model, reduced the way the paper reduces the PA-10.

    Parameters
    ----------
    model : DHRobot, str or Path
        A toolbox ``DHRobot``, a TOML DH table (path), or a toolbox DH model's name (``"UR5"``).
    lock : dict of str to float, optional
        Joints to lock, by name (``q1``, ``q2``, ... unless the model names them), in degrees of
        the model's own joint coordinates (metres for prismatic joints).
    nominal : sequence of float, optional
        θ* of the free joints, degrees in the model's coordinates.  Default: the table's
        ``nominal``, else the model's ``qn`` configuration where it has one, else 0.
    tool : (3,) array_like, optional
        Tool point in the last frame, metres (default the table's ``tool``, else the origin of
        the model's tool frame).
    failures, tolerate, planar_tolerance, details
        As for :func:`ftw.from_urdf`.

    Returns
    -------
    Arm, or (Arm, PlanarReduction) with ``details=True``
    """
    table_tool = table_nominal = names = None
    if isinstance(model, (str, Path)):
        if not str(model).strip():
            raise FtwInputError(
                "dh", "expected a DH table (path) or a Robotics Toolbox model name, got an empty string"
            )
        path = Path(model)
        try:
            is_file = path.exists()
        except (OSError, ValueError):  # a name too long for a path, say
            is_file = False
        if "\n" in str(model) or len(str(model)) > 255 and not is_file:
            raise FtwInputError(
                "dh", "expected a DH table (path) or a Robotics Toolbox model name, not a table's text"
            )
        if is_file or path.suffix.lower() == ".toml" or "/" in str(model):
            robot, names, table_tool, table_nominal = load_dh(path)
            source = path.name
        else:
            robot, source = _model(str(model)), f"DH model {model}"
    else:
        robot, source = model, None
    chain = dh_chain(robot, source, names)
    names = [j.name for j in chain.joints]
    if lock is not None and not isinstance(lock, Mapping):
        raise FtwInputError("lock", f"expected a mapping of joint name to angle in degrees, got {lock!r}")
    locked = {} if lock is None else dict(lock)
    given_nominal = nominal
    if nominal is None:
        every = table_nominal
        if every is None and "qn" in getattr(robot, "configs", {}):
            every = np.degrees(np.asarray(robot.configs["qn"], dtype=float))
        if every is not None:
            nominal = [float(every[k]) for k, name in enumerate(names) if name not in locked]
    try:
        arm, reduction = reduce_chain(
            chain,
            lock=lock,
            nominal=nominal,
            tool=table_tool if tool is None else tool,
            failures=failures,
            tolerate=tolerate,
            planar_tolerance=planar_tolerance,
        )
    except FtwInputError as error:
        if error.argument == "nominal" and given_nominal is None:  # the table's own nominal
            raise FtwInputError("dh", f"{source}: nominal: {error.message}") from None
        raise
    return (arm, reduction) if details else arm


def to_dh(arm):
    """The planar arm as a toolbox ``DHRobot`` (standard DH: a_i = l_i, α_i = d_i = 0).

    The physical limits become ``qlim`` (radians) and θ* the configuration ``qn``, so that
    :func:`from_dh` gives the arm back (pass ``failures=`` and ``tolerate=`` again: a DH model
    has no failure set; a joint whose range spans a full turn comes back without limits, which
    reaches the same angles).

    Examples
    --------
    >>> import ftw
    >>> robot = to_dh(ftw.preset("pa10"))  # doctest: +SKIP
    >>> robot.fkine(ftw.preset("pa10").nominal).t.round(3).tolist()  # doctest: +SKIP
    [0.0, 0.5, 0.0]
    """
    check_arm(arm)
    rtb = _rtb()
    links = []
    for k in range(arm.n):
        low, high = float(arm.lower[k]), float(arm.upper[k])
        qlim = None if math.isinf(low) and math.isinf(high) else np.array([low, high])
        links.append(rtb.RevoluteDH(a=float(arm.links[k]), qlim=qlim, name=f"q{k + 1}"))
    robot = rtb.DHRobot(links, name=arm.name)
    robot.addconfiguration("qn", np.asarray(arm.nominal, dtype=float))
    return robot
