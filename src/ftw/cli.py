"""Command-line interface: a thin shell over the library (``ftw --help``).

Every number printed here comes from one library call (named in each command's help), and
every user error becomes one line on stderr and exit status 2.
"""

from __future__ import annotations

import contextlib
import errno
import functools
import json
import math
import os
import re
import sys
import warnings
from pathlib import Path

import click
import numpy as np

from ftw._validation import FtwInputError, warn

__all__ = ["main"]

_OPTION_NAMES = {
    "failures": "--fail",
    "robot_file": "--robot-file",
    "from": "--from",
    "to": "--to",
    "task": "--task",
    "journal": "--out",
}


def _fail(message: str, status: int = 2):
    _close_bars()
    with contextlib.suppress(OSError, ValueError):
        click.echo(f"ftw: error: {_one_line(message)}", err=True)
    sys.exit(status)


def _json(value, indent=2) -> str:
    from ftw._io import json_ready

    return json.dumps(json_ready(value), indent=indent, allow_nan=False)


def _one_line(text) -> str:
    text = str(text).encode("utf-8", "backslashreplace").decode("utf-8")  # odd file names print
    return " ".join(text.split())


def _plural(count: int, word: str) -> str:
    return f"{count} {word}" if count == 1 else f"{count} {word}s"


def _set_text(failures, tolerate: int = 1) -> str:
    text = "F = {" + ", ".join(str(f) for f in failures) + "}"
    if tolerate > 1:
        text += f", tolerating {tolerate} locked at once (WF = W0 ∩ every W_S, |S| = {tolerate})"
    return text


def _nonempty(ctx, param, value):
    """Refuse an empty path at once (click would turn it into '.')."""
    if value is not None and not str(value).strip():
        raise FtwInputError(param.name, "expected a path, got an empty string")
    if value is not None and isinstance(param.type, click.Path) and not param.type.dir_okay:
        from ftw._io import refuse_folder_name

        refuse_folder_name(str(value), param.name)  # before Path() drops a trailing slash
    return None if value is None else Path(value)


def _first_reason(unresolved: dict) -> str:
    """Why the first unresolved region did not resolve; its name is not repeated when it is the only one."""
    name, reason = next(iter(unresolved.items()))
    alone = len(unresolved) == 1 and reason.startswith(f"{name}: ")
    return reason[len(name) + 2 :] if alone else reason


def _force_option(function):
    return click.option(
        "--force",
        is_flag=True,
        help="Replace output files that ftw did not write with these same settings.",
    )(function)


def _check_figure_path(path: Path, argument: str = "plot") -> str:
    """The image format of ``path`` from its suffix, refused at once if matplotlib cannot write it."""
    from matplotlib.backend_bases import FigureCanvasBase

    from ftw._io import check_output_path

    check_output_path(path, argument)
    formats = sorted(FigureCanvasBase.get_supported_filetypes())
    kind = path.suffix[1:].lower() or "png"
    if kind not in formats:
        raise FtwInputError(
            argument, f"unknown image format {path.suffix!r}; use one of {', '.join(formats)}"
        )
    return kind


def _argument_text(error: FtwInputError) -> str:
    name = error.argument
    if name == "robot" and _ROBOT_SOURCE[0] != "robot":
        name = _ROBOT_SOURCE[0]
        error = FtwInputError(name, error.message)
    if error.path or name.startswith("-") or any(c in name for c in "/. ") or name.isupper():  # FTW_KERNEL
        return str(error)
    option = _OPTION_NAMES.get(name, "--" + name.replace("_", "-"))
    return option + str(error)[len(name) :]


_ROBOT_KEYS = (
    "robot",
    "robot_file",
    "urdf",
    "dh",
    "lock",
    "base",
    "tip",
    "nominal",
    "tool",
    "planar_tolerance",
)


def _robot_options(function):
    """Where the arm comes from: a preset, a TOML file, or a URDF / DH model reduced by locking joints.

    The command receives them as one ``robot`` mapping (see _load_robot).
    """

    @functools.wraps(function)
    def command(*args, **kwargs):
        kwargs["robot"] = {key: kwargs.pop(key) for key in _ROBOT_KEYS}
        return function(*args, **kwargs)

    options = [
        click.option(
            "--robot", default=None, metavar="NAME", help="Preset robot (default pa10; see `ftw robots`)."
        ),
        click.option(
            "--robot-file",
            type=click.Path(dir_okay=False, path_type=Path),
            default=None,
            help="TOML robot file (links in m; lower, upper, nominal in deg; failures, tolerate optional)",
        ),
        click.option(
            "--urdf",
            type=click.Path(dir_okay=False),
            callback=_nonempty,
            default=None,
            help="URDF file, reduced to a planar arm by --lock (needs ftw[urdf]; library: ftw.from_urdf).",
        ),
        click.option(
            "--dh",
            default=None,
            metavar="FILE|MODEL",
            help="Denavit-Hartenberg table (TOML) or Robotics Toolbox DH model name such as UR5, reduced "
            "by --lock (needs ftw[rtb]; library: ftw.from_dh).",
        ),
        click.option(
            "--lock",
            multiple=True,
            metavar="NAME=DEG",
            help="With --urdf/--dh: lock a joint at an angle in the model's coordinates (metres for a "
            "prismatic joint); listed or repeated: --lock S1=0 S3=0.",
        ),
        click.option("--base", default=None, metavar="LINK", help="With --urdf: the chain's first link."),
        click.option("--tip", default=None, metavar="LINK", help="With --urdf: the chain's last link."),
        click.option(
            "--nominal",
            callback=_numbers,
            default=None,
            metavar="Q1 .. Qn",
            help="With --urdf/--dh: θ* of the free joints, degrees in the model's coordinates.",
        ),
        click.option(
            "--tool",
            callback=_numbers,
            default=None,
            metavar="X Y Z",
            help="With --urdf/--dh: tool point in the tip frame, metres.",
        ),
        click.option(
            "--planar-tolerance",
            type=float,
            default=None,
            metavar="DEG",
            help="With --urdf/--dh: free joint axes this close to parallel count as parallel (0.01).",
        ),
    ]
    for option in reversed(options):
        command = option(command)
    return command


def _limit_options(function):
    function = click.option(
        "--fail",
        "fail",
        type=int,
        multiple=True,
        metavar="J",
        help="Failure-prone joints F (1-based), listed or repeated: --fail 2 3. Default: the robot's.",
    )(function)
    function = click.option(
        "--tolerate",
        type=int,
        default=None,
        metavar="K",
        help="Joints that may lock at once (default the robot's, 1); at most n - 2.",
    )(function)
    function = click.option(
        "--upper",
        callback=_numbers,
        default=None,
        metavar="U1 .. Un",
        help="Artificial upper limits in degrees, one per joint (with --lower, instead of --dtheta).",
    )(function)
    function = click.option(
        "--lower",
        callback=_numbers,
        default=None,
        metavar="L1 .. Ln",
        help="Artificial lower limits in degrees, one per joint (with --upper).",
    )(function)
    function = click.option(
        "--dtheta",
        callback=_numbers,
        default=None,
        metavar="D1 .. Dn",
        help="Symmetric artificial limits θ* ± Δθ, degrees, one per joint.",
    )(function)
    return function


def _numbers(ctx, param, value):
    """A list of numbers given after one option (``--dtheta 24.4 45.1 40.9``; see _gather_argv)."""
    if value is None:
        return None
    if isinstance(value, tuple):  # multiple=True
        return tuple(_numbers(ctx, param, v) for v in value) or None
    tokens = [t for t in value.replace(",", " ").split() if t]
    try:
        return tuple(float(t) for t in tokens)
    except ValueError:
        raise FtwInputError(param.name, f"expected numbers, got {value!r}") from None


def _lock_mapping(lock) -> dict:
    """``("S1=0", "S3=-5")`` as {"S1": 0.0, "S3": -5.0}."""
    out = {}
    for item in lock:
        name, equals, value = item.rpartition("=")
        name = name.strip()
        if item.count("=") > 1:  # S1=0,S3=0
            raise FtwInputError(
                "lock",
                f"expected one NAME=DEG per lock, separated by spaces (--lock S1=0 S3=0), got {item!r}",
            )
        if not equals or not name:
            raise FtwInputError("lock", f"expected NAME=DEG (a joint name and an angle), got {item!r}")
        try:
            if "_" in value:  # float() reads "1_0" as 10
                raise ValueError(value)
            number = float(value)
        except ValueError:
            raise FtwInputError("lock", f"expected NAME=DEG with a number after '=', got {item!r}") from None
        if name in out:
            raise FtwInputError("lock", f"joint {name} is locked twice")
        out[name] = number
    return out


def _load_robot(robot, tolerate=None):
    """The arm a command works on, from the options of _robot_options."""
    from ftw.robot import load_arm, preset

    given = [key for key in ("robot", "robot_file", "urdf", "dh") if robot[key] is not None]
    if len(given) > 1:
        options = " and ".join(_OPTION_NAMES.get(k, "--" + k.replace("_", "-")) for k in given)
        raise FtwInputError(given[1], f"give one robot, not {options}")
    source = given[0] if given else "robot"
    model_options = ("lock", "base", "tip", "nominal", "tool", "planar_tolerance")
    if source not in ("urdf", "dh"):
        for key in model_options:
            if robot[key] not in (None, ()):
                raise FtwInputError(key, "applies to an arm read with --urdf or --dh")
    elif source == "dh":
        for key in ("base", "tip"):
            if robot[key] is not None:
                raise FtwInputError(
                    key, "applies to --urdf (a DH model runs from its base to its last frame)"
                )
    if source == "robot":
        name = robot["robot"]
        if name is not None and not name.strip():
            raise FtwInputError("robot", "expected a preset name (see `ftw robots`), got an empty string")
        arm = preset(name or "pa10")
    elif source == "robot_file":
        try:
            arm = load_arm(robot["robot_file"])
        except FtwInputError as error:
            raise FtwInputError("robot_file", str(error)) from None
    else:
        arm = _reduced_arm(source, robot)
    _ROBOT_SOURCE[0] = source
    if tolerate is not None:
        arm = arm.with_tolerance(tolerate)
    return arm


_ROBOT_SOURCE = ["robot"]  # which option gave the arm: its complaints name that option


def _reduced_arm(source, robot):
    from ftw.spatial import from_dh, from_urdf
    from ftw.spatial.reduce import PLANAR_TOLERANCE_DEG

    if not str(robot[source]).strip():
        raise FtwInputError(source, "expected a path, got an empty string")
    common = {
        "lock": _lock_mapping(robot["lock"]),
        "nominal": robot["nominal"],
        "tool": robot["tool"],
        "planar_tolerance": PLANAR_TOLERANCE_DEG
        if robot["planar_tolerance"] is None
        else robot["planar_tolerance"],
        "details": True,
    }
    if source == "urdf":
        arm, reduction = from_urdf(robot["urdf"], base=robot["base"], tip=robot["tip"], **common)
    else:
        arm, reduction = from_dh(robot["dh"], **common)
    _NOTES.append(reduction.summary())  # shown once the command has succeeded (errors stay one line)
    return arm


_NOTES: list[str] = []


def _load_limits(arm, dtheta, lower, upper):
    from ftw.robot import Limits, symmetric_limits

    if dtheta is not None and (lower is not None or upper is not None):
        raise FtwInputError("dtheta", "give --dtheta or --lower/--upper, not both")
    if dtheta is not None:
        try:
            return symmetric_limits(arm, dtheta)
        except FtwInputError as error:
            if error.argument in ("limits", "lower", "upper"):
                raise FtwInputError("dtheta", error.message) from None
            raise
    if (lower is None) != (upper is None):
        given, missing = ("lower", "upper") if upper is None else ("upper", "lower")
        raise FtwInputError(missing, f"give --{missing} too (with --{given}), one number per joint")
    if lower is None:
        raise FtwInputError("dtheta", f"give Δθ as {arm.n} numbers in degrees, or both --lower and --upper")
    try:
        return Limits.from_degrees(arm, lower, upper)
    except FtwInputError as error:
        if error.argument in ("lower", "upper"):
            raise
        raise FtwInputError("lower", f"(with --upper) {error.message}") from None


def _failures(arm, fail):
    from ftw.membership import failure_set

    return failure_set(arm, list(fail) if fail else None)


_NUMBER_LISTS = (
    "--dtheta",
    "--lower",
    "--upper",
    "--from",
    "--to",
    "--through",
    "--nominal",
    "--tool",
    "--link-bounds",
)


def _is_number(token: str) -> bool:
    try:
        float(token.replace(",", " ").split()[0] if token.strip() else "x")
    except ValueError:
        return False
    return True


def _gather_argv(argv):
    """Let an option take as many numbers as the arm has joints (click gives options fixed counts).

    ``--dtheta 1 2 3 4`` becomes ``--dtheta "1 2 3 4"``; ``--fail 2 3`` becomes ``--fail 2 --fail 3``
    and ``--lock S1=0 S3=0`` becomes ``--lock S1=0 --lock S3=0``.  Numbers run until the next
    token that starts with "-" and is not a number; locks, while tokens hold an "=".
    """
    out, k = [], 0
    while k < len(argv):
        token = argv[k]
        out.append(token)
        k += 1
        if token == "--":
            out.extend(argv[k:])
            break
        if token == "--lock" or token.startswith("--lock="):
            first = token == "--lock"
            if first and k < len(argv) and argv[k].startswith("--"):
                # --lock --dtheta 20 20 20: --lock is given the option's name, which it refuses as
                # NAME=DEG, and --dtheta keeps its numbers (else they were "extra arguments")
                out.append(argv[k])
                continue
            while k < len(argv) and (first or ("=" in argv[k] and not argv[k].startswith("-"))):
                out.extend([argv[k]] if first else ["--lock", argv[k]])
                first = False
                k += 1
        elif token in _NUMBER_LISTS or token == "--fail":
            values = []
            while k < len(argv) and (not argv[k].startswith("-") or _is_number(argv[k])):
                values.append(argv[k])
                k += 1
            if token == "--fail":
                for n, value in enumerate(values):
                    out.extend([value] if n == 0 else ["--fail", value])
            elif values:
                out.append(" ".join(values))
    return out


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="ftw")
def cli():
    """Failure-tolerant workspace of planar robot arms (Naik et al.): areas, sweeps, Pareto fronts.

    Angles are in degrees and lengths in metres.  Bad input gives one line on stderr and exit
    status 2; an exact boundary that cannot be resolved, exit status 3; Ctrl-C, exit status 130
    (SIGTERM 143, SIGHUP 129).
    """


@cli.command()
def robots():
    """List the preset robots and how to bring your own (library: ftw.preset_names, ftw.preset)."""
    from ftw.robot import preset, preset_names

    for name in preset_names():
        arm = preset(name).to_dict()
        click.echo(
            f"{name}: links {arm['links']} m, lower {arm['lower']}°, upper {arm['upper']}°, "
            f"nominal {arm['nominal']}°"
        )
    click.echo(_OWN_ARM)


_OWN_ARM = """
Your own arm, on every command that takes --robot:
  --robot-file arm.toml   links (m), lower, upper, nominal (deg), optional failures, tolerate
                          (see presets/pa10.toml; library: ftw.load_arm)
  --urdf arm.urdf         a URDF file (pip install "ftw[urdf]"; library: ftw.from_urdf)
  --dh table.toml | UR5   a Denavit-Hartenberg table in TOML, or a Robotics Toolbox DH model by
                          name (pip install "ftw[rtb]"; library: ftw.from_dh)
A URDF or DH arm is reduced to a planar one as the paper reduces the PA-10: --lock NAME=DEG ...
locks joints (in the model's own coordinates), the joints left free must turn about parallel
axes; --tip LINK and --base LINK choose the URDF chain, --nominal Q1 .. Qn gives θ* of the free
joints and --tool X Y Z a tool point in the tip frame.  For example:
  ftw area --urdf tests/data/pa10_7dof.urdf --lock S1=0 S3=0 E2=0 W2=0 --tip tool \\
           --nominal 0 90 90 --dtheta 24.4 45.1 40.9"""


def _number(value, width: int, decimals: int = 6) -> str:
    """``value`` right-aligned in ``width``, wider if needed, always with a space before it."""
    if value is None or not np.isfinite(value):
        text = "undefined"
    elif abs(round(value, decimals)) >= 1e9:  # a point far off (1e308 m): not 300 digits
        text = f"{value:.{max(1, min(decimals, width - 9))}e}"  # -1.0e+308 fits a column of 10
    else:
        text = f"{value + 0.0:.{decimals}f}"
        if text.lstrip("-").strip("0.") == "":
            text = text.lstrip("-")
    return " " + text.rjust(width - 1)


def _area_table(result: dict) -> str:
    lines = [f"robot {result['robot']['name']}, method {result['method']}"]
    limits = result["limits"]
    lines.append(
        "limits (deg): "
        + ", ".join(
            f"q{j + 1} [{lo:g}, {hi:g}]"
            for j, (lo, hi) in enumerate(zip(limits["lower"], limits["upper"], strict=True))
        )
    )
    lines.append(f"failure set {_set_text(result['failures'], result['robot'].get('tolerate', 1))}")
    if result["method"] == "grid":
        lines.append(
            f"grid {result['resolution']} x {result['resolution']}, cell {result['cell'] * 1000:.3f} mm"
        )
    grid = result["method"] == "grid"
    singles = [f"A{j + 1}" for j in range(len(result["limits"]["lower"]))]
    sets = [k for k in result if k[:1] == "A" and k[1:].isdigit() and k != "A0" and k not in singles]
    keys = ("A0", "AF", *singles, *sets, "A0max")
    values = [result[k] for k in keys] + ([result["errors"][k] for k in keys] if grid else [])
    width = max([12] + [len(f"{v:.6f}") + 2 for v in values if v is not None and np.isfinite(v)])
    lines.append(f"{'area':<10}{'m^2':>{width}}" + (f"{'± bound':>{width}}" if grid else ""))
    unresolved = {f"A{name[1:]}" for name in result.get("unresolved", {})}
    for key in keys:
        row = f"{key:<10}{' unresolved'.rjust(width) if key in unresolved else _number(result[key], width)}"
        if grid:
            row += _number(result["errors"][key], width)
        lines.append(row)
    if "A0" in unresolved:
        lines.append(f"{'A0/A0max':<10}{' unresolved'.rjust(width)}")
    else:
        lines.append(f"{'A0/A0max':<10}{_number(result['A0_over_A0max'], width)}")
    ratio = result["AF_over_A0"]
    if "AF" in unresolved or "A0" in unresolved:
        lines.append(f"{'AF/A0':<10}{' unresolved'.rjust(width)}")
    else:
        lines.append(f"{'AF/A0':<10}{_number(ratio, width)}" + ("  (A0 = 0)" if ratio is None else ""))
    unseen = [k for k in keys if grid and result[k] == 0 and result["errors"][k] == 0]
    if unseen:
        lines.append(
            f"{', '.join(unseen)} = 0 ± 0: no cell centre lies inside; a part thinner than a cell "
            f"({result['cell'] * 1000:.3f} mm) is not seen (--method exact, or a finer --resolution)"
        )
    return "\n".join(lines)


@cli.command()
@_robot_options
@_limit_options
@click.option(
    "--method",
    type=click.Choice(["grid", "exact"]),
    default="grid",
    show_default=True,
    help="Count grid cells (with an error bound) or integrate the exact boundaries.",
)
@click.option(
    "--resolution", type=int, default=400, show_default=True, help="Grid cells a side (grid method)."
)
@click.option(
    "--gradient",
    is_flag=True,
    help="With --method exact: exact derivatives of every area by each artificial limit, m^2 per degree "
    "(library: ftw.area_gradients).",
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
def area(robot, dtheta, lower, upper, fail, tolerate, method, resolution, gradient, as_json):
    """Areas A0, AF, A1..An (and each A_S with --tolerate) and A0max of one design (library: ftw.areas)."""
    from ftw.measure import areas

    arm = _load_robot(robot, tolerate)
    limits = _load_limits(arm, dtheta, lower, upper)
    failures = _failures(arm, fail)
    if gradient and method != "exact":
        raise FtwInputError("gradient", "needs --method exact (grid areas have no exact derivatives)")
    if gradient and arm.tolerate > 1:
        raise FtwInputError(
            "tolerate",
            f"--gradient needs single failures (--tolerate 1): exact gradients of {arm.tolerate} joints "
            "locking at once are not implemented",
        )
    # seconds to hours: a fine grid, an arm of more joints (8R at 100²: minutes; exact 5R: a
    # minute, tolerating 2: hours), several locks
    slow = (method == "grid" and resolution >= 1000) or arm.moving > 3 or arm.tolerate > 1
    progress = _progress_bar(method) if slow else None
    if method == "exact":
        from ftw.measure.exact import exact_areas

        # What resolves is printed (W0 and A0max for any arm); the rest is named, exit status 3.
        result = exact_areas(arm, limits, failures=failures, partial=True, progress=progress)
    else:
        result = areas(
            arm, limits, method=method, resolution=resolution, failures=failures, progress=progress
        )
    out = result.to_dict()
    out.update({"robot": arm.to_dict(), "limits": limits.to_dict(), "failures": list(failures)})
    unresolved = out.get("unresolved", {})
    if gradient and not unresolved:
        from ftw.measure.gradient import area_gradients

        out.update(area_gradients(arm, limits, failures=failures).per_degree())
    if as_json:
        click.echo(_json(out, indent=2))
    else:
        click.echo(_area_table(out))
        if gradient and not unresolved:
            click.echo(_gradient_table(out, arm.n))
    if unresolved:
        names = ", ".join(unresolved)
        skipped = " (no --gradient without them)" if gradient else ""
        _fail(f"exact areas unresolved for {names}{skipped}: {_first_reason(unresolved)}", status=3)


def _gradient_table(out: dict, n: int) -> str:
    from ftw.measure.gradient import parameter_names

    names = parameter_names(n)
    lines = ["", "gradient, m^2 per degree of each artificial limit"]
    lines.append(f"{'area':<8}" + "".join(f"{name:>11}" for name in names))
    for area_key, table in out["gradient"].items():
        cells = (f"{table[name]:>11.6f}" if math.isfinite(table[name]) else f"{'n/a':>11}" for name in names)
        lines.append(f"{area_key:<8}" + "".join(cells))
    for name, sides in out["one_sided"].items():
        if not any(abs(sides["left"][a] - sides["right"][a]) > 1e-12 for a in sides["left"]):
            continue
        lines.append(
            f"{name}: the boundary changes structure at this design; one-sided derivatives "
            + ", ".join(
                f"{area_key} {sides['left'][area_key]:.6f} / {sides['right'][area_key]:.6f}"
                for area_key in sides["left"]
                if abs(sides["left"][area_key] - sides["right"][area_key]) > 1e-12
            )
            + " (left / right)"
        )
    return "\n".join(lines)


def _angle_cell(arc: dict, joint: int) -> str:
    key = str(joint)
    if arc["joint"] == joint:
        return f"{_number(arc['from'], 1, 3).strip()} to {_number(arc['to'], 1, 3).strip()}"
    if key in arc["fixed"]:
        return _number(arc["fixed"][key], 1, 3).strip()
    return "varies"


def _boundary_tables(boundaries: dict, n: int) -> str:
    lines = []
    for region, rows in boundaries.items():
        title = {
            "W0": "Table II analogue: boundaries of W0",
            "WF": "Table III analogue: boundaries of WF",
        }.get(region, f"boundaries of {region}")
        area = _number(sum(r["area"] for r in rows), 1).strip()
        lines.append(f"{title} ({_plural(len(rows), 'curve')}, area {area} m^2)")
        lines.append(
            f"{'curve':<6}"
            + "".join(f"{f'θ{j} (deg)':<22}" for j in range(1, n + 1))
            + f"{'area m^2':>11}  condition"
        )
        for row in rows:
            cells = "".join(f"{_angle_cell(row, j):<22}" for j in range(1, n + 1))
            lines.append(f"{row['curve']:<6}{cells}{_number(row['area'], 11)}  {row['condition']}")
        lines.append("")
    return "\n".join(lines).rstrip()


@cli.command()
@_robot_options
@_limit_options
@click.option(
    "--json",
    "as_json",
    is_flag=True,
    help="Print one JSON object with lists W0, W1 .. Wn (each W_S with --tolerate), WF.",
)
@click.option(
    "--plot",
    type=click.Path(file_okay=False),
    callback=_nonempty,
    default=None,
    help="Also draw W0 and WF with every curve labelled (Figs. 5-6) into this folder.",
)
@_force_option
def boundary(robot, dtheta, lower, upper, fail, tolerate, as_json, plot, force):
    """Exact boundary curves of W0, W1 .. Wn and WF, as in Tables II-III (library: ftw.exact_boundaries).

    For any number of joints W0, each W_i and WF are exact; with --tolerate 2 or more, each W_S of
    joints locking together too where its candidate curves close (docs/planar-nr.md).  What does
    not resolve is named on one line, exit status 3, never drawn or given a number.
    """
    from ftw.measure.exact import resolved_boundaries

    arm = _load_robot(robot, tolerate)
    limits = _load_limits(arm, dtheta, lower, upper)
    failures = _failures(arm, fail)
    guard = None
    if plot is not None:
        config = [arm.to_dict(), limits.to_dict(), failures]
        guard = _plot_guard(plot, ["fig5_w0", "fig6_wf"], config, force)
    parts, unresolved = resolved_boundaries(arm, limits, failures=failures)
    out = {name: part.to_list() for name, part in parts.items()}
    if as_json:
        out.update(
            {
                "robot": arm.to_dict(),
                "limits": limits.to_dict(),
                "failures": list(failures),
                "areas": {name: part.area for name, part in parts.items()},
            }
        )
        if unresolved:
            out["unresolved"] = unresolved
        click.echo(_json(out, indent=2))
    else:
        click.echo(f"failure set {_set_text(failures, arm.tolerate)}")
        click.echo(_boundary_tables(out, arm.n))
    if plot is not None:
        import matplotlib.pyplot as plt

        from ftw.figures import plot_boundary, save_figure

        for name, region in (("fig5_w0", "W0"), ("fig6_wf", "WF")):
            if region in parts:
                figure = plot_boundary(parts[region])["ax"].figure
            else:  # said on the figure too: an older figure of another design is not left there
                figure, ax = plt.subplots()
                ax.text(
                    0.5,
                    0.5,
                    f"{region} unresolved:\n{unresolved[region]}",
                    ha="center",
                    va="center",
                    wrap=True,
                )
                ax.set_axis_off()
            figure.set_size_inches(9, 5.5)
            for path in save_figure(figure, plot / name, guard=guard):
                click.echo(f"wrote {path}", err=as_json)
            plt.close(figure)
    if unresolved:
        names = ", ".join(unresolved)
        _fail(f"exact boundaries unresolved for {names}: {_first_reason(unresolved)}", status=3)


def _plot_guard(folder, stems, config, force, argument="plot"):
    """Check a folder of figures (PNG and SVG per stem) before any work; the guard writes them."""
    from ftw._io import OutputGuard, check_output_folder, config_key

    check_output_folder(folder, argument)
    guard = OutputGuard(config_key(config), force=force, argument=argument)
    guard.check(*[Path(folder) / f"{stem}{suffix}" for stem in stems for suffix in (".png", ".svg")])
    return guard


@cli.command()
@_robot_options
@click.option(
    "--through",
    "through",
    callback=_numbers,
    multiple=True,
    metavar="D1 .. Dn",
    help="Corners of the path of Δθ (repeat); default P1, P2, P3 of Table I.",
)
@click.option(
    "--samples",
    type=click.IntRange(3, 10_000),
    default=61,
    show_default=True,
    help="Designs sampled along the path (changes between samples are found by bisection).",
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@click.option(
    "--plot",
    type=click.Path(file_okay=False),
    callback=_nonempty,
    default=None,
    help="Also draw Fig. 4 (the exact front along the path) into this folder.",
)
@_force_option
def segment(robot, through, samples, as_json, plot, force):
    """Where the curves of W0 and WF change along a path of designs (library: ftw.boundary_changes)."""
    from ftw.structure import PAPER_SEGMENT, boundary_changes, check_segment_arm

    arm = _load_robot(robot)
    check_segment_arm(arm)  # before --through, which takes three numbers a design
    through = [list(p) for p in through] if through else [list(p) for p in PAPER_SEGMENT]
    if len(through) < 2:
        raise FtwInputError("through", "give at least two designs (three numbers each)")
    guard = None
    if plot is not None:
        guard = _plot_guard(plot, ["fig4_pareto_segment"], [arm.to_dict(), through, samples], force)
    report = boundary_changes(arm, through, samples=samples, argument="through")
    if as_json:
        click.echo(_json(report.to_dict(), indent=2))
    else:
        click.echo(f"path through {len(through)} designs, {samples} samples; A0max = {report.A0max:.6f} m^2")
        counts = report.signatures
        click.echo(
            f"W0 curves along the path: {sorted(set(counts['W0']))}; WF curves: {sorted(set(counts['WF']))}"
        )
        if not report.changes:
            click.echo("the boundary curves of W0 and WF do not change along the path")
        for change in report.changes:
            where = ", ".join(f"{v:.4f}" for v in change.after)
            text = []
            if change.appeared:
                text.append("appears: " + "; ".join(change.appeared))
            if change.vanished:
                text.append("vanishes: " + "; ".join(change.vanished))
            click.echo(f"{change.region} changes at Δθ ≈ [{where}] deg: " + " | ".join(text))
    if plot is not None:
        import matplotlib.pyplot as plt

        from ftw.figures import plot_segment, save_figure

        artists = plot_segment(report)
        for path in save_figure(artists["ax"].figure, plot / "fig4_pareto_segment", guard=guard):
            click.echo(f"wrote {path}", err=as_json)
        plt.close(artists["ax"].figure)


def _isatty(stream) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):  # closed, or not a file
        return False


def _progress_lines(label):
    """A callable printing progress lines on stderr when it is a terminal (None in logs and pipes)."""
    if not _isatty(sys.stderr):
        return None
    return lambda line: click.echo(f"{label}: {line}", err=True)


# Bars on the terminal not yet finished: an error or a stop closes them first, so that the
# terminal gets its cursor back (a bar hides it) and the message a line of its own.
_OPEN_BARS: list = []


def _close_bars() -> None:
    while _OPEN_BARS:
        with contextlib.suppress(OSError, ValueError):
            _OPEN_BARS.pop().__exit__(None, None, None)


def _progress_bar(label):
    if not _isatty(sys.stderr) or os.environ.get("TERM") == "dumb":
        return None  # no bar in logs and pipes, nor on a terminal that cannot move its cursor
    state = {}

    def update(done, total):
        bar = state.get("bar")
        if bar is None:
            bar = click.progressbar(length=total, label=label, file=sys.stderr, show_eta=True)
            _OPEN_BARS.append(bar)  # before it is drawn: a stop at once still closes it
            bar.__enter__()
            state["bar"] = bar
            state["last"] = 0
        bar.update(done - state["last"])
        state["last"] = done
        if done >= total and bar in _OPEN_BARS:
            _OPEN_BARS.remove(bar)
            bar.__exit__(None, None, None)

    return update


def _failure_options(function):
    """--fail and --tolerate (the failure sets S ⊆ F with |S| = k)."""
    function = click.option(
        "--tolerate",
        type=int,
        default=None,
        metavar="K",
        help="Joints that may lock at once (default the robot's, 1); at most n - 2.",
    )(function)
    return click.option(
        "--fail", "fail", type=int, multiple=True, metavar="J", help="Failure-prone joints F (1-based)."
    )(function)


def _lattice_options(function):
    for decorator in reversed(
        [
            click.option(
                "--from",
                "start",
                callback=_numbers,
                default=None,
                metavar="D1 .. Dn",
                help="Smallest Δθ of the lattice, degrees (default 5 for every joint).",
            ),
            click.option(
                "--to",
                "stop",
                callback=_numbers,
                default=None,
                metavar="D1 .. Dn",
                help="Largest Δθ of the lattice, degrees, included when on a step (default: the paper's "
                "90 50 60 for a 3-joint arm; 45, or less where the physical limits are nearer, otherwise).",
            ),
            click.option("--step", type=float, default=5, show_default=True, help="Lattice step, degrees."),
        ]
    ):
        function = decorator(function)
    return function


_MANY_DESIGNS = 100_000  # a lattice larger than this is announced before it is swept


def _lattice_or_limits(ctx, arm, start, stop, step, limits_file):
    """The lattice of --from/--to/--step, or the designs of --limits; refuse a mix of both."""
    from ftw.sweep import Lattice, read_limits

    if limits_file is None:
        return Lattice.for_arm(arm, start, stop, step), None
    given = [
        name
        for name, key in (("--from", "start"), ("--to", "stop"), ("--step", "step"))
        if ctx.get_parameter_source(key) is not click.core.ParameterSource.DEFAULT
    ]
    if given:
        raise FtwInputError("limits", f"give --limits or {'/'.join(given)} (a lattice), not both")
    return None, read_limits(limits_file)


@cli.command()
@_robot_options
@_lattice_options
@click.option(
    "--method",
    type=click.Choice(["grid", "exact"]),
    default="grid",
    show_default=True,
    help="Count grid cells (shared across the lattice) or integrate each design's exact boundary.",
)
@click.option(
    "--resolution", type=int, default=200, show_default=True, help="Grid cells a side (grid method)."
)
@click.option("--workers", type=int, default=None, help="Processes (default: every core).")
@click.option(
    "--scheduler",
    default=None,
    metavar="ADDRESS",
    help='Send the work to a dask.distributed scheduler (tcp://host:8786); needs pip install ".[dask]".',
)
@_failure_options
@click.option(
    "--limits",
    "limits_file",
    type=click.Path(dir_okay=False),
    callback=_nonempty,
    default=None,
    help="Sweep these designs instead of a lattice: CSV with lower1..n, upper1..n in degrees.",
)
@click.option(
    "--out",
    type=click.Path(dir_okay=False),
    callback=_nonempty,
    default="sweep.csv",
    show_default=True,
    help="CSV result; a JSON twin is written beside it.  An interrupted sweep resumes from OUT.partial/.  "
    "/dev/stdout (or /dev/fd/N) writes the CSV alone there, with no twin and no journal; ftw's own "
    "lines then go to stderr.",
)
@_force_option
@click.pass_context
def sweep(
    ctx,
    robot,
    start,
    stop,
    step,
    method,
    resolution,
    workers,
    scheduler,
    fail,
    tolerate,
    out,
    limits_file,
    force,
):
    """Sweep symmetric limits over a lattice of Δθ, or any listed limits (library: ftw.sweep)."""
    from ftw.sweep import sweep as run

    arm = _load_robot(robot, tolerate)
    lattice, limits = _lattice_or_limits(ctx, arm, start, stop, step, limits_file)
    failures = _failures(arm, fail)
    count = len(limits) if lattice is None else math.prod(len(axis) for axis in lattice.axes)
    if lattice is not None and count > _MANY_DESIGNS:  # said before the work, not after it
        values = sorted({len(axis) for axis in lattice.axes})
        each = f"{values[0]} values" if len(values) == 1 else f"{values[0]}-{values[-1]} values"
        click.echo(
            f"ftw: warning: {count:,} designs ({each} of Δθ for each of {arm.n} joints) may take hours; "
            "a larger --step or a narrower --from/--to makes fewer",
            err=True,
        )
    result = run(
        arm,
        lattice,
        limits=limits,
        method=method,
        resolution=resolution,
        workers=workers,
        progress=_progress_bar(f"sweep of {count:,} design{'s' * (count != 1)}"),
        failures=failures,
        scheduler=scheduler,
        out=out,
        force=force,
    )
    unresolved = len(result.meta.get("unresolved", []))
    click.echo(
        f"{_plural(len(result.designs), 'design')}, {int(result.pareto.sum())} Pareto optimal"
        + (f", {unresolved} unresolved (NaN)" if unresolved else "")
        + f"; {_set_text(failures, arm.tolerate)}; A0max = {result.A0max:.6f} m^2"
    )
    click.echo("wrote " + ", ".join(map(str, result.paths)))


@cli.command()
@click.argument("sweep_file", type=click.Path(), callback=_nonempty)
@click.option("--json", "as_json", is_flag=True, help="Print the Pareto-optimal rows as a JSON list.")
def pareto(sweep_file, as_json):
    """List the Pareto-optimal designs of a sweep file (library: ftw.read_sweep, SweepResult.pareto_rows)."""
    from ftw.sweep import read_sweep

    result = read_sweep(sweep_file)
    rows = result.pareto_rows()
    if not rows:  # every design unresolved (NaN) or with A0 = 0: AF/A0 is defined for none
        warn(
            f"{sweep_file}: no design has both A0 > 0 and AF (unresolved designs are NaN), "
            "so there is no Pareto front"
        )
    if as_json:
        click.echo(_json(rows, indent=2))
        return
    n = result.joints
    symmetric = all(np.isfinite(row[f"d{j}"]) for row in rows for j in range(1, n + 1))
    # Symmetric designs by their Δθ; others (asymmetric limits) by [lower, upper] per joint.
    names = [f"d{j}" for j in range(1, n + 1)] if symmetric else [f"q{j} [lo, hi]" for j in range(1, n + 1)]
    width = 6 if symmetric else 18
    click.echo(
        "".join(f"{name:>{width}}" for name in names) + f"{'A0':>10}{'AF':>10}{'A0/A0max':>10}{'AF/A0':>10}"
    )
    for row in rows:
        if symmetric:
            design = "".join(f"{row[f'd{j}']:>6g}" for j in range(1, n + 1))
        else:
            spans = [f"[{row[f'lower{j}']:.2f}, {row[f'upper{j}']:.2f}]" for j in range(1, n + 1)]
            design = "".join(f"{span:>18}" for span in spans)
        ratios = f"{row['A0_over_A0max']:>10.4f}{row['AF_over_A0']:>10.4f}"
        click.echo(f"{design}{row['A0']:>10.4f}{row['AF']:>10.4f}{ratios}")


@cli.command()
@click.argument("sweep_file", type=click.Path(), callback=_nonempty)
@click.option(
    "--out",
    type=click.Path(file_okay=False),
    callback=_nonempty,
    default="figures",
    show_default=True,
    help="Folder for fig2_tradeoff and fig3_tradeoff_normalised (PNG and SVG).",
)
@_force_option
def figures(sweep_file, out, force):
    """Draw Figs. 2 and 3 (PNG and SVG) from a sweep file (library: ftw.figures.sweep_figures)."""
    from ftw.figures import sweep_figures
    from ftw.sweep import read_sweep

    result = read_sweep(sweep_file)
    config = ["figures", result.meta.get("config_key"), result.areas.tolist()]
    stems = ["fig2_tradeoff", "fig3_tradeoff_normalised"]
    for target in (Path(out) / f"{stem}{suffix}" for stem in stems for suffix in (".png", ".svg")):
        _refuse_if_input("out", target, f"{target} would be", [("ftw figures", sweep_file)])
    guard = _plot_guard(out, stems, config, force, argument="out")
    for path in sweep_figures(result, out, guard=guard):
        click.echo(f"wrote {path}")


@cli.command()
@_robot_options
@click.option(
    "--task",
    type=click.Path(dir_okay=False),
    callback=_nonempty,
    default=None,
    help="CSV of task points x, y in metres.",
)
@click.option(
    "--disc", nargs=3, type=float, default=None, metavar="X Y R", help="A disc-shaped task region (m)."
)
@click.option(
    "--polygon",
    type=click.Path(dir_okay=False),
    callback=_nonempty,
    default=None,
    help="CSV of a polygonal task region's vertices x, y (m).",
)
@click.option(
    "--weight",
    type=float,
    default=None,
    help="Recommend by weight*A0/A0max + (1-weight)*AF/A0 instead of the largest min of the two.",
)
@_lattice_options
@click.option(
    "--method",
    type=click.Choice(["grid", "exact"]),
    default="grid",
    show_default=True,
    help="How the designs' areas are computed (coverage is always exact per point).",
)
@click.option(
    "--resolution", type=int, default=200, show_default=True, help="Grid cells a side (grid method)."
)
@_failure_options
@click.option(
    "--limits",
    "limits_file",
    type=click.Path(dir_okay=False),
    callback=_nonempty,
    default=None,
    help="Consider these designs instead of a lattice: CSV with lower1..n, upper1..n (degrees).",
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@click.pass_context
def design(
    ctx,
    robot,
    task,
    disc,
    polygon,
    weight,
    start,
    stop,
    step,
    method,
    resolution,
    fail,
    tolerate,
    limits_file,
    as_json,
):
    """Artificial limits whose WF contains a task, and their trade-offs (library: ftw.design_for_task)."""
    from ftw.design import check_task_reach, design_for_task, disc_points, polygon_points, read_points

    arm = _load_robot(robot, tolerate)
    given = [g for g in (task, disc, polygon) if g is not None]
    if len(given) != 1:
        raise FtwInputError("task", "give exactly one of --task FILE, --disc X Y R, --polygon FILE")
    failures = _failures(arm, fail)
    lattice, limits = _lattice_or_limits(ctx, arm, start, stop, step, limits_file)
    if task is not None:
        points = read_points(task)
        check_task_reach(arm, points, "task")
    elif disc is not None:
        from ftw._validation import check_finite_array

        check_finite_array(disc, "disc")
        if disc[2] <= 0:
            raise FtwInputError("disc", f"the radius R must be > 0 m, got {disc[2]:g}")
        far = float(np.hypot(*disc[:2])) + disc[2]
        if far > arm.reach:
            raise FtwInputError(
                "disc", f"the disc reaches {far:g} m from the base, beyond the arm's reach of {arm.reach:g} m"
            )
        points = disc_points(disc[:2], disc[2])
    else:
        vertices = read_points(polygon, argument="polygon")
        check_task_reach(arm, vertices, "polygon")
        points = polygon_points(vertices)
    result = design_for_task(
        arm,
        points,
        lattice=lattice,
        limits=limits,
        weight=weight,
        method=method,
        resolution=resolution,
        failures=failures,
    )
    if as_json:
        out = result.to_dict()
        out["task_points"] = len(points)
        out["tolerate"] = arm.tolerate
        click.echo(_json(out, indent=2))
        return
    click.echo(
        f"task: {_plural(len(points), 'point')}; {result.covering} of {_plural(result.designs, 'design')} "
        f"keep all of them in WF ({_set_text(failures, arm.tolerate)})"
    )
    if result.recommended is None:
        click.echo(
            result.reason
            or "no design of the lattice covers the task: try a smaller task, another arm, or a finer lattice"
        )
        return
    best = result.recommended
    click.echo(f"recommended ({result.rule}; verified point by point: {'yes' if result.verified else 'NO'}):")
    for j in range(arm.n):
        click.echo(
            f"  joint {j + 1}: [{best.lower[j]:.3f}, {best.upper[j]:.3f}] deg"
            + ("" if best.dtheta is None else f"  (θ* ± {best.dtheta[j]:g})")
        )
    click.echo(
        f"  A0 = {best.A0:.4f} m^2, AF = {best.AF:.4f} m^2, A0/A0max = {best.A0_over_A0max:.4f}, "
        f"AF/A0 = {best.AF_over_A0:.4f}"
    )
    click.echo(f"Pareto-optimal covering designs ({len(result.pareto)}):")
    click.echo(f"{'lower (deg)':>24}  {'upper (deg)':>24}{'A0/A0max':>10}{'AF/A0':>10}")
    for d in result.pareto:
        mark = "  <- recommended" if d is best else ""
        lower = " ".join(f"{v:7.2f}" for v in d.lower)
        upper = " ".join(f"{v:7.2f}" for v in d.upper)
        click.echo(f"{lower:>24}  {upper:>24}{d.A0_over_A0max:>10.4f}{d.AF_over_A0:>10.4f}{mark}")


@cli.command()
@_robot_options
@click.option("--point", nargs=2, type=float, required=True, metavar="X Y", help="Workspace point (m).")
@_limit_options
@click.option(
    "--plot",
    type=click.Path(dir_okay=False),
    callback=_nonempty,
    default=None,
    help="Draw the manifolds in joint space with the limit boxes (format by suffix: .png, .svg, .pdf...).",
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object.")
@_force_option
def manifold(robot, point, dtheta, lower, upper, fail, tolerate, plot, as_json, force):
    """A point's self-motion manifolds and why it is (not) in W0, each Wi, WF (library: ftw.explain_point)."""
    from ftw._io import OutputGuard, config_key
    from ftw._validation import check_finite_array
    from ftw.manifolds import self_motion_manifolds
    from ftw.membership import explain_point

    arm = _load_robot(robot, tolerate)
    point = tuple(check_finite_array(point, "point", shape=(2,)).tolist())
    limits = _load_limits(arm, dtheta, lower, upper) if (dtheta or lower or upper) else None
    failures = _failures(arm, fail)
    if plot is not None:
        kind = _check_figure_path(plot)
        limits_dict = None if limits is None else limits.to_dict()
        guard = OutputGuard(config_key([arm.to_dict(), point, limits_dict]), force=force, argument="plot")
        guard.check(plot)
    manifolds = self_motion_manifolds(arm, point) if arm.n == 3 else None
    out = {"point": list(point)}
    if manifolds is not None:
        out.update({"components": len(manifolds), "branches": [m.branches for m in manifolds]})
    if limits is not None:
        out["failures"] = list(failures)
        out["tolerate"] = arm.tolerate
        out["membership"] = explain_point(arm, point, limits, failures=failures)
    if as_json:
        click.echo(_json(out, indent=2))
    else:
        distance = float(np.hypot(*point))
        shape = (
            _plural(len(manifolds), "self-motion manifold")
            if manifolds is not None
            else "one configuration, not a manifold (at full reach: q2 ... qn = 0, the arm straight)"
            if abs(distance - arm.reach) <= 1e-12 * arm.reach
            else f"a {arm.n - 2}-dimensional self-motion manifold (--plot draws slices of it)"
            if arm.inner_reach <= distance <= arm.reach
            else "no self-motion manifold (out of the arm's reach)"
        )
        click.echo(
            f"x = ({point[0] + 0.0:g}, {point[1] + 0.0:g}) m: {shape}"
            + (f"; failure set {_set_text(failures, arm.tolerate)}" if limits is not None else "")
        )
        width = max((len(name) for name in out.get("membership", {})), default=2) + 1
        for name, entry in out.get("membership", {}).items():
            click.echo(f"  {name + ':':<{width}} {'yes' if entry['member'] else 'no '}  {entry['why']}")
    if plot is not None:
        import matplotlib.pyplot as plt

        from ftw.figures import plot_manifolds

        artists = plot_manifolds(arm, point, limits)
        if artists["empty"]:
            held = {4: "", 5: " with joint 2 at θ*"}.get(arm.n, f" with joints 2-{arm.n - 3} at θ*")
            click.echo(
                f"{_plural(len(artists['empty']), 'slice')} of the plot reach no configuration{held}: "
                + ", ".join(f"θ1 = {a:.1f}°" for a in artists["empty"]),
                err=as_json,
            )
        figure = artists["axes"][0].figure
        with guard.write(plot, "wb") as file:
            figure.savefig(file, format=kind, dpi=150)
        plt.close(figure)
        click.echo(f"wrote {plot}", err=as_json)


@cli.command()
@_robot_options
@_limit_options
@click.option(
    "--points",
    type=click.Path(dir_okay=False),
    callback=_nonempty,
    required=True,
    help="CSV of points in metres: columns x, y (a header naming x and y may give them in any order).",
)
@click.option(
    "--json",
    "as_json",
    is_flag=True,
    help="Print one JSON object: failures, limits and a row per point (x, y, W0, W1..Wn, each W_S, WF).",
)
def check(robot, dtheta, lower, upper, fail, tolerate, points, as_json):
    """Membership of each point in W0, W1..Wn, each W_S (--tolerate) and WF (library: ftw.membership)."""
    from ftw.design import read_points
    from ftw.membership import membership, region_name

    arm = _load_robot(robot, tolerate)
    limits = _load_limits(arm, dtheta, lower, upper)
    failures = _failures(arm, fail)
    xy = read_points(points, argument="points")
    result = membership(arm, xy, limits, failures=failures)
    sets = [region_name(joints) for joints in result.ws]
    regions = ["W0", *[f"W{j + 1}" for j in range(arm.n)], *sets, "WF"]
    masks = [result.w0, *result.wi, *result.ws.values(), result.wf]
    rows = [
        {
            "x": float(p[0]),
            "y": float(p[1]),
            **{name: bool(m[k]) for name, m in zip(regions, masks, strict=True)},
        }
        for k, p in enumerate(xy)
    ]
    if as_json:
        click.echo(
            _json(
                {
                    "failures": list(failures),
                    "tolerate": arm.tolerate,
                    "limits": limits.to_dict(),
                    "points": rows,
                },
                indent=2,
            )
        )
        return
    click.echo(f"failure set {_set_text(failures, arm.tolerate)}")
    width = max(4, *[len(name) + 1 for name in regions])
    click.echo(f"{'x':>10}{'y':>10}" + "".join(f"{name:>{width}}" for name in regions))
    for row in rows:
        flags = "".join(f"{'yes' if row[k] else 'no':>{width}}" for k in regions)
        click.echo(f"{_number(row['x'], 10, 4)}{_number(row['y'], 10, 4)}{flags}")
    click.echo(f"{int(result.wf.sum())} of {_plural(len(rows), 'point')} in WF")


@cli.command()
@_robot_options
@_limit_options
@click.option(
    "--port", type=int, default=5006, show_default=True, help="Port to serve on (0: any free port)."
)
@click.option(
    "--host",
    default="127.0.0.1",
    show_default=True,
    help="Address to listen on; the default is reachable from this machine only.",
)
@click.option("--no-browser", is_flag=True, help="Print the URL but open no browser.")
@click.option(
    "--front",
    type=click.Path(dir_okay=False),
    callback=_nonempty,
    default=None,
    help="Exact front CSV (ftw optimize --algorithm gradient --objective front --out) to draw "
    "instead of computing one.",
)
@click.option(
    "--no-lattice",
    is_flag=True,
    help="Do not compute the exact lattice (5°; 10° for 4R arms) and the exact front for the trade-off plot.",
)
def explore(robot, dtheta, lower, upper, fail, tolerate, port, host, no_browser, front, no_lattice):
    """A live explorer in the browser: limits on sliders, W0 and WF redrawn exactly.

    Library: ftw.explorer.serve (pip install "ftw[explore]").
    """
    from ftw import explorer

    arm = _load_robot(robot, tolerate)
    limits = None
    if dtheta is not None or lower is not None or upper is not None:
        limits = _load_limits(arm, dtheta, lower, upper)
    failures = _failures(arm, fail)
    front_values = None
    if front is not None:
        from ftw.ascent import read_front

        front_values = read_front(front, arm, failures=failures).objectives

    def started(url):
        where = (
            "this machine only"
            if host in explorer.LOOPBACK
            else "other machines too: anyone who can reach it can use it"
        )
        click.echo(f"ftw explore: serving {url} (listening on {host}: {where}); Ctrl-C stops", err=True)
        click.echo(url)
        sys.stdout.flush()

    explorer.serve(
        arm,
        limits,
        failures=failures,
        port=port,
        address=host,
        open_browser=not no_browser,
        front=front_values,
        compute_background=not no_lattice,
        on_start=started,
    )


@cli.command()
@click.option(
    "--out",
    type=click.Path(file_okay=False),
    callback=_nonempty,
    default="reproduction",
    show_default=True,
    help="Folder for the figures, tables, comparison.md, report.html and the cached sweep.csv.",
)
@click.option("--resolution", type=int, default=400, show_default=True, help="Grid of the Figs. 2-3 sweep.")
@click.option(
    "--front-points",
    type=int,
    default=50,
    show_default=True,
    help="Points of the exact Pareto front drawn over Fig. 3 (about 100 s for 50; 0 leaves it out).",
)
@_force_option
def reproduce(out, resolution, front_points, force):
    """Regenerate Figs. 1-6, Tables I-III, a comparison and report.html (library: ftw.reproduce)."""
    from ftw.report import reproduce as run

    paths = run(
        out,
        resolution=resolution,
        front_points=front_points,
        force=force,
        progress=lambda message: click.echo(f"... {message}", err=True),
    )
    click.echo(f"wrote {len(paths)} files to {out}/ (open {out / 'report.html'})")


@cli.command()
@_robot_options
@click.option(
    "--algorithm",
    type=click.Choice(["nsga2", "gradient"]),
    default="nsga2",
    show_default=True,
    help="NSGA-II on both ratios, or SLSQP on exact areas and exact gradients (library: ftw.maximise_area, "
    "ftw.exact_front).",
)
@click.option(
    "--objective",
    type=click.Choice(["AF", "A0", "front"]),
    default="AF",
    show_default=True,
    help="With --algorithm gradient: maximise AF or A0, or trace the exact Pareto front of "
    "(A0/A0max, AF/A0).",
)
@click.option(
    "--points",
    type=click.IntRange(2, 2000),
    default=50,
    show_default=True,
    help="With --objective front: targets along the front (its designs also include the 5° lattice's "
    "undominated ones).",
)
@click.option(
    "--refine",
    type=click.IntRange(0, 20000),
    default=0,
    show_default=True,
    help="With --objective front: this many more solves where the front leaves most area undominated, "
    "then 3 designs between each two neighbours (ftw.exact_front(refine=)).",
)
@click.option(
    "--out",
    type=click.Path(dir_okay=False),
    callback=_nonempty,
    default=None,
    help="With --objective front: write the front's designs and areas to this CSV file.",
)
@click.option(
    "--plot",
    type=click.Path(dir_okay=False),
    callback=_nonempty,
    default=None,
    help="With --objective front: draw the front over Fig. 3 (the exact 5-degree lattice; for more than 3 "
    "joints the grid sweep it was seeded from) to this image.",
)
@click.option(
    "--links",
    type=click.Choice(["fixed", "free"]),
    default="fixed",
    show_default=True,
    help="With --algorithm gradient: co-design the link lengths too (their sum fixed "
    "at the arm's reach, physical limits unchanged).",
)
@click.option(
    "--link-bounds",
    callback=_numbers,
    default=None,
    metavar="MIN MAX",
    help="With --links free: bounds on each link in metres (one pair for all, or one per link; default "
    "5 % to 90 % of the reach).",
)
@click.option(
    "--evaluations",
    type=click.IntRange(1, 100_000),
    default=None,
    help="With --algorithm gradient: at most this many exact evaluations in each local solve (--objective "
    "AF or A0, besides the seeds'; default: no limit for 3 moving joints, 30 for more, where one takes "
    "10-60 s) or in each front point's solve (--objective front; default: no limit for 3, 8 for more).",
)
@_force_option
@click.option("--asymmetric", is_flag=True, help="Optimise [a_i, ā_i] (2n variables) instead of Δθ (n).")
@click.option(
    "--population",
    type=click.IntRange(4, 100_000),
    default=40,
    show_default=True,
    help="Designs per NSGA-II generation.",
)
@click.option(
    "--generations",
    type=click.IntRange(1, 100_000),
    default=30,
    show_default=True,
    help="NSGA-II generations.",
)
@click.option(
    "--seed",
    type=int,
    default=0,
    show_default=True,
    help="Random seed (0 to 4294967295); the same seed gives the same front.",
)
@click.option(
    "--method",
    type=click.Choice(["exact", "grid"]),
    default="exact",
    show_default=True,
    help="How each design's areas are computed.",
)
@click.option(
    "--resolution", type=int, default=100, show_default=True, help="Grid cells a side (grid method)."
)
@click.option(
    "--compare",
    "compare",
    type=click.Path(dir_okay=False),
    callback=_nonempty,
    default=None,
    help="A sweep file of the same problem: print hypervolume and best min ratio beside it.",
)
@click.option("--workers", type=int, default=None, help="Processes (default: every core).")
@_failure_options
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object with the front.")
def optimize(
    robot,
    fail,
    tolerate,
    algorithm,
    objective,
    points,
    refine,
    out,
    plot,
    links,
    link_bounds,
    evaluations,
    force,
    asymmetric,
    population,
    generations,
    seed,
    method,
    resolution,
    compare,
    workers,
    as_json,
):
    """Optimise the limits: NSGA-II, or gradients on exact areas (library: ftw.optimise_limits)."""
    from ftw.optimize import compare_fronts, optimise_limits
    from ftw.sweep import read_sweep

    arm = _load_robot(robot, tolerate)
    if fail:
        arm = arm.with_failures(_failures(arm, fail))
    context = click.get_current_context()

    def given(name):
        source = context.get_parameter_source(name)
        return source is not None and source.name == "COMMANDLINE"

    if algorithm == "gradient":
        for name in ("population", "generations", "seed", "method", "resolution", "compare"):
            if given(name):
                raise FtwInputError(name, "applies to --algorithm nsga2")
        if objective != "front":
            for name in ("points", "refine"):
                if given(name):
                    raise FtwInputError(name, "applies to --objective front")
        codesign = {"links": links == "free", "link_bounds": link_bounds, "refine": refine}
        codesign["evaluations"] = evaluations
        _gradient_optimum(arm, objective, points, (out, plot), force, asymmetric, workers, as_json, codesign)
        return
    for name, value in (
        ("out", out),
        ("plot", plot),
        ("evaluations", evaluations),
        ("link_bounds", link_bounds),
        ("links", None if links == "fixed" else links),
    ):
        if value is not None:
            raise FtwInputError(name, "applies to --algorithm gradient")
    for name in ("objective", "points", "refine"):
        if given(name):
            raise FtwInputError(name, "applies to --algorithm gradient (NSGA-II traces its own front)")
    lattice = read_sweep(compare) if compare is not None else None
    result = optimise_limits(
        arm,
        symmetric=not asymmetric,
        population=population,
        generations=generations,
        seed=seed,
        method=method,
        resolution=resolution,
        workers=workers,
    )
    out = result.to_dict()
    out.setdefault("tolerate", arm.tolerate)
    if lattice is not None:
        out["comparison"] = compare_fronts(result.objectives, lattice.objectives)
    if as_json:
        click.echo(_json(out, indent=2))
        return
    kind = "asymmetric [a_i, ā_i]" if asymmetric else "symmetric Δθ"
    click.echo(
        f"NSGA-II, {kind}, {method} areas, seed {seed}, {_set_text(arm.failures, arm.tolerate)}: "
        f"{_plural(result.evaluations, 'design')} evaluated, {len(result.objectives)} on the front"
    )
    click.echo(f"hypervolume {result.hypervolume:.5f}; best min(A0/A0max, AF/A0) {result.best_balanced:.5f}")
    if lattice is not None:
        c = out["comparison"]
        click.echo(
            f"lattice ({compare}): hypervolume {c['lattice_hypervolume']:.5f}; "
            f"best min {c['lattice_best_min_ratio']:.5f}"
        )
    width = max(26, 9 * arm.n - 1)
    click.echo(f"{'lower (deg)':>{width}}  {'upper (deg)':>{width}}{'A0/A0max':>10}{'AF/A0':>10}")
    for lo, hi, o in zip(result.lower, result.upper, result.objectives, strict=True):
        click.echo(
            f"{' '.join(f'{v:8.3f}' for v in lo):>{width}}  {' '.join(f'{v:8.3f}' for v in hi):>{width}}"
            f"{o[0]:>10.4f}{o[1]:>10.4f}"
        )


def _gradient_optimum(arm, objective, points, files, force, asymmetric, workers, as_json, codesign):
    """``ftw optimize --algorithm gradient``: one optimum, or the exact front (its CSV, its figure)."""
    from ftw.ascent import exact_front, maximise_area

    out, plot = files
    if plot is not None and objective != "front":
        raise FtwInputError("plot", "applies to --objective front")
    if plot is not None and out is not None and Path(plot).resolve() == Path(out).resolve():
        raise FtwInputError("plot", f"{plot} is also --out; give the figure its own file")
    if codesign["link_bounds"] is not None and not codesign["links"]:
        raise FtwInputError("link_bounds", "applies with --links free")
    refine = codesign.pop("refine", 0)
    evaluations = codesign.pop("evaluations", None)
    if objective != "front":
        if out is not None:
            raise FtwInputError("out", "applies to --objective front")
        result = maximise_area(
            arm,
            objective=objective,
            symmetric=not asymmetric,
            workers=workers,
            evaluations=evaluations,
            progress=_progress_lines("optimize"),
            **codesign,
        )
        data = result.to_dict()
        data.update({"robot": arm.to_dict(), "failures": list(arm.failures), "algorithm": "gradient"})
        if as_json:
            click.echo(_json(data))
            return
        click.echo(
            f"gradient (SLSQP on exact areas), {'asymmetric' if asymmetric else 'symmetric'} limits, "
            f"maximise {objective}, {_set_text(arm.failures, arm.tolerate)}: "
            f"{_plural(result.evaluations, 'exact evaluation')}"
        )
        limits = data["lower"], data["upper"]
        click.echo(
            "limits (deg): "
            + ", ".join(
                f"q{j + 1} [{lo:.4f}, {hi:.4f}]" for j, (lo, hi) in enumerate(zip(*limits, strict=True))
            )
        )
        if data["dtheta"] is not None:
            click.echo("dtheta (deg): " + " ".join(f"{v:.4f}" for v in data["dtheta"]))
        if codesign["links"]:
            click.echo(
                f"links (m): {' '.join(f'{v:.6f}' for v in data['links'])} (sum {sum(data['links']):g})"
            )
        click.echo(
            f"A0 {data['A0']:.6f} m^2, AF {data['AF']:.6f} m^2, A0max {data['A0max']:.6f} m^2, "
            f"A0/A0max {data['A0_over_A0max']:.6f}, AF/A0 {data['AF_over_A0']:.6f}"
        )
        if result.stopped:
            click.echo(f"note: {result.stopped} (--evaluations N allows more)")
        return
    from ftw._io import OutputGuard, check_output_path, config_key

    bounds = codesign["link_bounds"]
    from ftw.ascent import FRONT_ALGORITHM, front_budget

    settings = ["front", arm.to_dict(), points, asymmetric, codesign["links"], bounds, FRONT_ALGORITHM]
    # The budget each point's solve had (3 joints: none by default); files of unrefined fronts
    # without one keep their key.
    budget = front_budget(arm, evaluations)
    key = config_key(settings + ([refine] if refine else []) + ([["evaluations", budget]] if budget else []))
    guard = plot_guard = None
    if out is not None:
        check_output_path(out, "out")
        guard = OutputGuard(key, force=force)
        guard.check(out)
    if plot is not None:
        kind = _check_figure_path(plot)
        plot_guard = OutputGuard(key, force=force, argument="plot")
        plot_guard.check(plot)
    bar = _progress_bar("front")
    front = exact_front(
        arm,
        points=points,
        symmetric=not asymmetric,
        workers=workers,
        progress=bar,
        refine=refine,
        evaluations=evaluations,
        **codesign,
    )
    if guard is not None:
        with guard.write(out) as file:
            file.write(front.to_csv())
    if plot_guard is not None:
        from ftw.figures import plot_exact_front

        artists = plot_exact_front(front)
        with plot_guard.write(plot, "wb") as file:
            artists["ax"].figure.savefig(file, format=kind, dpi=150, bbox_inches="tight", pad_inches=0.05)
    objectives = front.objectives
    data = {
        "robot": arm.to_dict(),
        "failures": list(arm.failures),
        "hypervolume": front.hypervolume,
        "evaluations": front.evaluations,
        "front": [
            dict(zip(front.columns(), row, strict=True))
            for row in zip(*front.columns().values(), strict=True)
        ],
    }
    if as_json:
        click.echo(_json(data))
        return
    kind = "asymmetric" if asymmetric else "symmetric"
    if codesign["links"]:
        kind += f" limits, links free (sum {float(np.sum(arm.links)):g} m)"
    else:
        kind += " limits"
    click.echo(
        f"exact front, {kind}, {_set_text(arm.failures, arm.tolerate)}: "
        f"{len(objectives)} designs, hypervolume {front.hypervolume:.6f}, "
        f"{_plural(front.evaluations, 'exact evaluation')}"
    )
    for path in (out, plot):
        if path is not None:
            click.echo(f"wrote {path}")


def _short_helps() -> None:
    """``ftw --help`` lists each command by its first line, whole, without the library pointer.

    (click would cut "Draw Figs. 2 and 3 ..." at the first full stop, "Draw Figs.")
    """
    import re

    for command in cli.commands.values():
        first = (command.help or "").strip().splitlines()[0]
        command.short_help = re.sub(r"\s*\(library: [^)]*\)", "", first).rstrip(".") + "."


_short_helps()


_WARNINGS: list[str] = []


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """Warnings are shown once the command has succeeded: a failing command prints one line."""
    text = _one_line(message)
    if text not in _WARNINGS:
        _WARNINGS.append(text)


def _quiet_stdout() -> None:
    """After stdout failed (a closed pipe, a full disk), send what is left to /dev/null.

    Descriptor 1 itself, also when a file written to it (``--out /dev/stdout``) sent ftw's own
    text to stderr.
    """
    stream = sys.__stdout__ if sys.stdout is sys.stderr else sys.stdout
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, stream.fileno())
    except (OSError, ValueError, AttributeError):
        pass


class _Stopped(BaseException):
    """SIGINT, SIGTERM or SIGHUP arrived (raised by our handler, so click does not intercept it)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _stop(signum, frame):
    raise _Stopped(signum)


def _install_signal_handlers():
    import signal

    from ftw._compat import STOP_WORDS

    previous = {}
    for signum in STOP_WORDS:
        try:
            if signal.getsignal(signum) is signal.SIG_IGN:
                continue  # ignored by whoever started us (`ftw ... &` in a script): keep it so
            previous[signum] = signal.signal(signum, _stop)
        except ValueError:  # not the main thread (an embedding program): leave signals alone
            return previous
    return previous


def _extra_argument_text(error: click.UsageError, argv) -> str:
    """The usage error's message, naming the option before an unexpected extra argument.

    ``--step 10 10`` gives "--step takes 1 value: unexpected extra argument '10'" instead of
    click's "Got unexpected extra argument (10)", which names no option.
    """
    message = error.format_message()
    match = re.fullmatch(r"Got unexpected extra arguments? \((.*)\)", message)
    command = error.ctx.command if error.ctx else None
    if not match or command is None:
        return message
    extra = match.group(1).split(" ")[0]
    options = {name: p for p in command.params if isinstance(p, click.Option) for name in p.opts}
    # The extra argument's place: the last time it follows an option's values in argv.
    for at in range(len(argv) - 1, 0, -1):
        if argv[at] != extra:
            continue
        before = [k for k in range(at) if argv[k] in options]
        if not before:
            break
        name = argv[before[-1]]
        option = options[name]
        takes = 0 if option.is_flag else option.nargs
        if option.multiple or before[-1] + takes >= at:
            continue
        value = "no value" if takes == 0 else f"{takes} value" + ("s" if takes > 1 else "")
        return f"{name} takes {value}: unexpected extra argument {extra!r}"
    return f"unexpected extra argument {extra!r}"


_OUTPUT_OPTIONS = ("--out", "--plot")  # the options that name a file ftw writes
_STAND_INS: dict = {}  # /dev/null in place of a standard stream that was closed, per stream name


# the options that name a file ftw reads
_INPUT_OPTIONS = (
    "--robot-file", "--urdf", "--dh", "--limits", "--points", "--task", "--polygon", "--front", "--compare",
)  # fmt: skip


def _option_values(argv, names):
    """(option, value) for each of ``names`` in ``argv``, as ``--out x`` or ``--out=x``."""
    for at, token in enumerate(argv):
        name, equals, value = token.partition("=")
        if name in names:
            yield name, value if equals else (argv[at + 1] if at + 1 < len(argv) else "")


def _writes_stdout(argv) -> bool:
    """Whether an output option's value (``--out /dev/stdout``, ``--plot=/dev/fd/1``) names descriptor 1."""
    from ftw._io import stream_fd

    return any(stream_fd(value) == 1 for _, value in _option_values(argv, _OUTPUT_OPTIONS))


def _same_file(a, b) -> bool:
    """Whether two paths name one file (one inode: through links, /dev/stdin, /dev/fd/N)."""
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):  # one of them does not exist (yet): not the same file
        return False


def _refuse_if_input(name: str, target, what: str, inputs) -> None:
    """Refuse writing ``target`` (``what`` says which output it is) if it is one of ``inputs``."""
    for given, shown in inputs:
        if _same_file(target, shown):
            also = (
                ""
                if os.path.normpath(shown) in (os.path.normpath(target), Path(target).name)
                else f" ({shown})"
            )
            raise FtwInputError(
                name, f"{what} the file {given} reads{also}; ftw does not write over its input"
            )


def _check_outputs_are_not_inputs(argv) -> None:
    """Refuse an output (or a sweep's JSON twin) that is a file the same command reads.

    ``--force`` replaces files ftw did not write; the robot file or URDF it is reading is never
    one of those (a hostile run had ``ftw sweep --urdf arm.urdf --out arm.urdf --force`` replace it).
    The same file is the same inode (through symbolic and hard links, /dev/stdin, /dev/fd/N); the
    twin is beside the path as given, where ``ftw sweep`` writes it.  ``ftw figures`` checks its
    own figures against its sweep file.
    """
    command = argv[:1]
    numbers = {"--points"} if command == ["optimize"] else set()  # optimize --points is a count
    inputs = [
        (name, value)
        for name, value in _option_values(argv, _INPUT_OPTIONS)
        # regular files only: writing to a terminal or a pipe (also the one a command reads) loses nothing
        if value and name not in numbers and os.path.isfile(value)
    ]
    for name, value in _option_values(argv, _OUTPUT_OPTIONS):
        if not value:
            continue
        _refuse_if_input(name, value, f"{value} is", inputs)
        if command == ["sweep"] and name == "--out":  # only a sweep writes a JSON twin
            try:
                twin = str(Path(value).with_suffix(".json"))
            except ValueError:  # ".", "/": no file name, which the sweep refuses itself
                continue
            _refuse_if_input(name, twin, f"{value}'s JSON twin {Path(twin).name} would be", inputs)


def main(argv=None):
    """Entry point of the ``ftw`` console script."""
    import signal

    from ftw._io import CLOSED_AT_START

    argv = _gather_argv(list(sys.argv[1:] if argv is None else argv))
    # A closed stream (`ftw ... >&-`): nobody reads it.  Filled in order, so that /dev/null takes
    # the number of the stream it stands for and no file of ftw's can; opened once a process (a
    # program calling main() again, or a test, finds the same stand-in, not a new file each time).
    CLOSED_AT_START.clear()
    for fd, name, mode in ((0, "stdin", "r"), (1, "stdout", "w"), (2, "stderr", "w")):
        stream = getattr(sys, name)
        if stream is None or stream is _STAND_INS.get(name):
            CLOSED_AT_START.add(fd)
            if name not in _STAND_INS:
                _STAND_INS[name] = open(os.devnull, mode)  # noqa: SIM115 - lives as long as the process
            setattr(sys, name, _STAND_INS[name])
    stdout = sys.stdout
    if _writes_stdout(argv):
        # A file written to standard output (--out /dev/stdout, --plot /dev/fd/1) has it to itself:
        # what ftw prints goes to stderr (the file is written through descriptor 1 directly).
        sys.stdout = sys.stderr
    previous = _install_signal_handlers()
    try:
        return _main(argv)
    finally:
        _close_bars()  # one left open by an error nobody caught: the terminal's cursor back
        sys.stdout = stdout  # a program (or a test) calling main() again finds its own stdout
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def _main(argv):
    _NOTES.clear()
    _WARNINGS.clear()
    _ROBOT_SOURCE[0] = "robot"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # numerical noise; real problems are checked
        warnings.showwarning = _show_warning
        try:
            if not {"--help", "-h", "--version"} & set(argv):  # help needs no kernel
                from ftw.membership import check_kernel_choice

                check_kernel_choice()  # FTW_KERNEL, for every command (also one that tests no 3R point)
                _check_outputs_are_not_inputs(argv)
            try:
                cli.main(args=argv, prog_name="ftw", standalone_mode=False)
            except SystemExit as error:
                # click exits 1 when stdout is a closed pipe (`ftw pareto | head`), after wrapping
                # it; the reader had what it wanted, so that is a success, not an error.
                if error.code == 1 and "PacifyFlushWrapper" in type(sys.stdout).__name__:
                    _quiet_stdout()
                    sys.exit(0)
                raise
            sys.stdout.flush()
            for note in _WARNINGS:
                with contextlib.suppress(OSError, ValueError):
                    click.echo(f"ftw: warning: {note}", err=True)
            for note in _NOTES:
                with contextlib.suppress(OSError, ValueError):
                    click.echo(f"ftw: {_one_line(note)}", err=True)
        except FtwInputError as error:
            _fail(_argument_text(error))
        except (_Stopped, KeyboardInterrupt, click.exceptions.Abort) as error:
            import signal

            from ftw._compat import STOP_WORDS

            signum = error.signum if isinstance(error, _Stopped) else signal.SIGINT
            word = STOP_WORDS.get(signum, "interrupted")
            resumable = any(a in ("sweep", "reproduce") for a in argv[:1])
            # a sweep's finished parts on disk (click wraps a KeyboardInterrupt in an Abort)
            kept = getattr(error, "ftw_kept", getattr(error.__cause__, "ftw_kept", None))
            if kept == -1:
                text = (
                    f"ftw: {word}; an output that is a device or a stream keeps no journal, so nothing "
                    "was kept: a rerun starts over"
                )
            elif kept == 0:
                text = f"ftw: {word} before any part of the sweep had finished; nothing was kept"
            elif kept is not None:
                text = f"ftw: {word}; {_plural(kept, 'finished part')} kept: rerun the same command to resume"
            else:
                text = f"ftw: {word}" + ("; rerun the same command to resume" if resumable else "")
            if _OPEN_BARS:
                _close_bars()  # its last line ends the bar's line
            elif signum == signal.SIGINT and _isatty(sys.stderr):
                text = "\n" + text  # the terminal echoed ^C where the cursor was: a line of its own
            with contextlib.suppress(OSError, ValueError):
                click.echo(text, err=True)
            sys.exit(128 + signum)
        except click.UsageError as error:
            if type(error).__name__.startswith("NoArgsIsHelp"):  # click >= 8.2: bare `ftw`
                click.echo(error.ctx.get_help() if error.ctx else "", err=True)
                sys.exit(2)
            hint = (
                f" (see `ftw {error.ctx.command.name} --help`)"
                if error.ctx and error.ctx.command.name != "cli"
                else ""
            )
            _fail(_extra_argument_text(error, argv) + hint)
        except click.ClickException as error:
            _fail(error.format_message())
        except BrokenPipeError:
            _quiet_stdout()
            sys.exit(0)
        except OSError as error:
            if error.filename is None and error.errno in (errno.ENOSPC, errno.EIO, errno.EBADF, errno.EDQUOT):
                _quiet_stdout()
                _fail(f"cannot write to standard output ({error.strerror})")
            raise
        except RuntimeError as error:
            from ftw.boundary import BoundaryError

            if not isinstance(error, BoundaryError):
                raise
            _fail(f"cannot compute exact areas for this design: {error}", status=3)
    return 0


if __name__ == "__main__":  # pragma: no cover
    main()
