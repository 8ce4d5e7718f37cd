"""Exact areas by Green's theorem over the exact boundaries (paper Sec. V, Eqs. 8-13).

Each boundary arc contributes ½∫(x dy - y dx) in closed form (:func:`ftw.boundary.arc_area_term`);
the few non-circular corner curves of W2 and W3 (see :mod:`ftw.boundary`) are integrated by
Gauss-Legendre quadrature to rounding error.  The area of a region is the sum over its oriented
loops, holes included (Eq. 8).
"""

from __future__ import annotations

import collections
import dataclasses
import math

import numpy as np

from ftw._validation import FtwInputError, check_arm, check_callback
from ftw.boundary import Boundary, BoundaryError, region_boundary
from ftw.measure.result import Areas, set_keys
from ftw.membership import failure_set, limits_array, region_name
from ftw.robot import Arm

__all__ = [
    "BoundaryError",
    "areas_from_boundaries",
    "exact_areas",
    "exact_areas_many",
    "exact_boundaries",
    "resolved_boundaries",
    "exact_a0max",
    "curve_a_area",
    "curve_s_area",
]

_A0MAX_CACHE: dict = {}
_SAME_AREA = 1e-12  # m², relative above 1 m²: exact areas agree to this, so closer ones are equal


def exact_a0max(arm: Arm) -> float:
    """A0max: the exact area of W0 with physical limits only (cached per arm)."""
    key = (tuple(arm.links), tuple(arm.lower), tuple(arm.upper), tuple(arm.nominal))
    if key not in _A0MAX_CACHE:
        _A0MAX_CACHE[key] = region_boundary(arm, arm.physical, "W0max").area
    return _A0MAX_CACHE[key]


# Wi depends on the artificial limits only through [a_i, ā_i]: a sweep meets each range many times.
_WI_CACHE: collections.OrderedDict = collections.OrderedDict()
_WI_CACHE_SIZE = 2048


def _cached(key, make, *, errors: bool = False) -> Boundary:
    """``make()`` kept in ``_WI_CACHE`` by ``key`` (least recently used out first).

    ``errors``: a :class:`BoundaryError` is kept too, and raised again for the same key.
    """
    found = _WI_CACHE.get(key)
    if found is None:
        try:
            found = make()
        except BoundaryError as error:
            if not errors:
                raise
            found = error
        _WI_CACHE[key] = found
        if len(_WI_CACHE) > _WI_CACHE_SIZE:
            _WI_CACHE.popitem(last=False)
    else:
        _WI_CACHE.move_to_end(key)
    if isinstance(found, BoundaryError):
        raise BoundaryError(str(found))
    return found


def _wi_boundary(arm: Arm, limits: np.ndarray, joint: int) -> Boundary:
    key = (
        tuple(arm.links),
        tuple(arm.lower),
        tuple(arm.upper),
        joint,
        float(limits[joint - 1, 0]),
        float(limits[joint - 1, 1]),
    )
    return _cached(key, lambda: region_boundary(arm, limits, f"W{joint}"))


def _ws_boundary(arm: Arm, limits: np.ndarray, name: str) -> Boundary:
    """W_S of several joints locking together, cached by the ranges of the joints of S.

    A sweep over an n-dimensional lattice meets each combination of S's ranges many times (a
    W_S costs seconds).  An unresolved W_S is cached too, as its error.
    """
    joints = [int(c) - 1 for c in name[1:]]
    key = (
        tuple(arm.links),
        tuple(arm.lower),
        tuple(arm.upper),
        tuple(arm.nominal),  # the W_S test cuts its locks' ranges every 0.25° from θ*
        name,
        *[(float(limits[j, 0]), float(limits[j, 1])) for j in joints],
    )
    return _cached(key, lambda: region_boundary(arm, limits, name), errors=True)


def _post_failure_regions(arm: Arm, failures=None) -> list[str]:
    """W1 ... Wn, each W_S of the arm's tolerance, and WF."""
    singles = [f"W{j}" for j in range(1, arm.n + 1)]
    sets = [region_name(joints) for joints in arm.failure_sets(failures)] if arm.tolerate > 1 else []
    return [*singles, *sets, "WF"]


def resolved_boundaries(
    arm: Arm, limits, *, failures=None, progress=None
) -> tuple[dict[str, Boundary], dict[str, str]]:
    """The exact boundaries that resolve into closed loops, and why each other one does not.

    ``progress(done, total)``, if given, is called before the first region and after each
    (W0, W1 ... Wn, each W_S, WF: from milliseconds for 3R to hours for a 5R arm tolerating 2).

    Returns
    -------
    (parts, unresolved)
        ``parts`` maps region names (``"W0"``, ``"W1"``, ..., ``"WF"``) to their :class:`Boundary`;
        ``unresolved`` maps each region left out to the reason.  W0 and each single-failure W_i
        are exact for any number of joints (W_i cached by [a_i, ā_i], as a sweep meets each range
        many times).  The W_S of several joints locking together (tolerance k ≥ 2) resolve
        where the candidate families of one lock suffice, checked against the membership test
        on a lattice (:func:`ftw.boundary.regions._set_boundary`); WF then needs all of them.
    """
    check_arm(arm).check_tolerate()  # a 2-joint arm: no failure leaves it an area
    limits = limits_array(limits, arm)
    failures = failure_set(arm, failures)
    check_callback(progress, "progress", "a function of (done, total)")
    parts, unresolved = {}, {}
    regions = _post_failure_regions(arm, failures)
    sets = regions[arm.n : -1]  # each W_S of the arm's tolerance (none for 1)
    total = 1 + len(regions)

    def report():
        if progress:
            progress(len(parts) + len(unresolved), total)

    def attempt(name, make):
        try:
            parts[name] = make()
        except BoundaryError as error:
            unresolved[name] = str(error)
        report()

    report()

    attempt("W0", lambda: region_boundary(arm, limits, "W0"))
    for j in range(1, arm.n + 1):
        attempt(f"W{j}", lambda j=j: _wi_boundary(arm, limits, j))
    for name in sets:
        attempt(name, lambda name=name: _ws_boundary(arm, limits, name))
    needed = sets if arm.tolerate > 1 else [f"W{j}" for j in failures]
    missing = [name for name in ("W0", *needed) if name in unresolved]
    if missing:
        unresolved["WF"] = f"WF needs {', '.join(missing)}: {unresolved[missing[0]]}"
        report()
    else:
        attempt("WF", lambda: region_boundary(arm, limits, "WF", failures=failures, parts=parts))
    return parts, unresolved


def exact_boundaries(arm: Arm, limits, *, failures=None, progress=None) -> dict[str, Boundary]:
    """Boundaries of W0, W1, W2, W3 and WF (Tables II-III), each as closed loops of arcs.

    W1-W3 are cached by [a_i, ā_i] (they do not depend on the other joints' artificial limits), so
    a sweep computes each only once per range.

    Raises
    ------
    BoundaryError
        When a region's boundary cannot be resolved into closed loops (and for a tolerance of two
        or more joints locking at once: :func:`resolved_boundaries` gives what does resolve).
    """
    check_arm(arm)
    parts, unresolved = resolved_boundaries(arm, limits, failures=failures, progress=progress)
    if unresolved:
        raise BoundaryError(next(iter(unresolved.values())))
    return parts


def exact_areas(
    arm: Arm, limits, *, failures=None, boundaries: bool = True, partial: bool = False, progress=None
) -> Areas:
    """A0, AF, A1 ... An (and each A_S of the arm's tolerance) and A0max from the exact boundaries.

    Eqs. 8-13 of the paper, for any number of joints.

    Parameters
    ----------
    arm : Arm
    limits : Limits or (n, 2) array (radians)
    failures : sequence of int, optional, keyword-only
    boundaries : bool, keyword-only
        Include the boundary arcs (as JSON-ready lists) in ``details["boundary"]``.
    partial : bool, keyword-only
        Return what resolves instead of raising: the areas of regions left unresolved are NaN and
        ``details["unresolved"]`` (present only then) maps each to the reason (with a tolerance of
        two or more joints locking together, a W_S whose boundary needs curves outside the
        candidate families is NaN, and so is WF).
    progress : callable(done, total), optional, keyword-only
        Called before the first region and after each (:func:`resolved_boundaries`).

    Raises
    ------
    BoundaryError
        Without ``partial``, when a region's boundary cannot be resolved (never a wrong number).

    Examples
    --------
    >>> from ftw.robot import preset, symmetric_limits
    >>> arm = preset("pa10")
    >>> areas = exact_areas(arm, symmetric_limits(arm, [24.4, 45.1, 40.9]))
    >>> round(areas.A0, 4), round(areas.AF, 4)
    (0.9932, 0.2223)
    >>> four = preset("planar4r")
    >>> round(exact_areas(four, symmetric_limits(four, [20] * 4)).AF, 6)
    0.321353
    >>> two = four.with_tolerance(2)  # six pairs locking together: about 20-30 s
    >>> some = exact_areas(two, symmetric_limits(two, [20] * 4), partial=True)  # doctest: +SKIP
    >>> round(some.A0, 6), round(some.sets["A12"], 6), round(some.AF, 6), "unresolved" in some.details
    ... # doctest: +SKIP
    (0.609269, 0.295019, 0.016017, False)
    """
    if not partial:
        parts = exact_boundaries(arm, limits, failures=failures, progress=progress)
        return areas_from_boundaries(arm, parts, boundaries=boundaries)
    parts, unresolved = resolved_boundaries(arm, limits, failures=failures, progress=progress)
    try:
        a0max = exact_a0max(arm)
    except BoundaryError as error:  # the physical workspace itself: NaN, the rest still exact
        a0max, unresolved = math.nan, {**unresolved, "W0max": str(error)}
    result = areas_from_boundaries(arm, parts, boundaries=boundaries, failures=failures, a0max=a0max)
    if not unresolved:
        return result
    return dataclasses.replace(result, details={**result.details, "unresolved": unresolved})


def areas_from_boundaries(
    arm: Arm, parts: dict, *, boundaries: bool = False, failures=None, a0max: float | None = None
) -> Areas:
    """The :class:`Areas` of boundaries found by :func:`exact_boundaries` (what exact_areas returns).

    For a caller that draws the boundaries too (the explorer): one computation, both results.  A
    region missing from ``parts`` (unresolved) has a NaN area; ``a0max`` default ``exact_a0max(arm)``.
    """
    if a0max is None:
        a0max = exact_a0max(arm)
    details = {}
    if boundaries:
        details["boundary"] = {name: part.to_list() for name, part in parts.items()}

    def area(name):
        return parts[name].area if name in parts else float("nan")

    a0, af = area("W0"), area("WF")
    if abs(af - a0) <= _SAME_AREA * max(1.0, a0):
        # WF = W0 (no failure costs any of W0), summed over other pieces: without this, AF/A0 of
        # such designs is 1 ± 1e-16 and rounding decides which of them the Pareto front keeps.
        af = a0
    names = _post_failure_regions(arm, failures)
    keys = ("A0", "AF", "A0max", *[f"A{name[1:]}" for name in names[:-1]])
    sets = {f"A{name[1:]}": area(name) for name in names[arm.n : -1]}
    return Areas(
        A0=a0,
        AF=af,
        A0max=a0max,
        Ai=tuple(area(f"W{j}") for j in range(1, arm.n + 1)),
        method="exact",
        # an exact area has no error; an unresolved one has none to give (null in JSON)
        errors={
            key: 0.0 if (key == "A0max" and math.isfinite(a0max)) or f"W{key[1:]}" in parts else math.nan
            for key in keys
        },
        details=details,
        sets=sets,
    )


def exact_areas_many(arm: Arm, limits, *, failures=None) -> np.ndarray:
    """Exact areas of many designs in one call: an (m, n + 2) array, columns A0, AF, A1 ... An.

    With a tolerance of two or more joints locking at once, one more column per failure set
    (``A12``, ``A13``, ... in the order of ``arm.failure_sets(failures)``).

    Parameters
    ----------
    arm : Arm
    limits : (m, n, 2) array of [lower, upper] per joint in RADIANS, or a sequence of Limits
    failures : sequence of int, optional, keyword-only

    Returns
    -------
    (m, n + 2) float array (n + 2 + the number of failure sets with a tolerance of two or
    more); NaN for each area whose boundary cannot be resolved (what
    :func:`exact_areas` raises :class:`BoundaryError` for; the areas that do resolve are kept,
    and AF needs W0 and every W_i of F, or every W_S of the arm's tolerance).  A0max is
    ``exact_a0max(arm)``.

    Examples
    --------
    >>> from ftw.robot import preset, symmetric_limits
    >>> arm = preset("pa10")
    >>> many = exact_areas_many(arm, [symmetric_limits(arm, d) for d in ([24.4, 45.1, 40.9], [5, 5, 5])])
    >>> many.shape, round(float(many[0, 1]), 4)
    ((2, 5), 0.2223)
    """
    check_arm(arm).check_tolerate()
    if isinstance(limits, (str, bytes)) or not hasattr(limits, "__len__"):
        raise FtwInputError(
            "limits", f"expected an (m, {arm.n}, 2) array or a list of Limits, got {type(limits).__name__}"
        )
    if isinstance(limits, np.ndarray) and limits.shape[1:] != (arm.n, 2):
        raise FtwInputError(
            "limits",
            f"expected an (m, {arm.n}, 2) array of [lower, upper] per joint, got shape {limits.shape}",
        )
    designs = [limits_array(one, arm) for one in limits]
    sets = set_keys(arm, failures)
    out = np.full((len(designs), arm.n + 2 + len(sets)), np.nan)
    for k, one in enumerate(designs):
        # what resolves is kept: one W_i that does not close leaves A0 and the other A_j exact
        result = exact_areas(arm, one, failures=failures, boundaries=False, partial=True)
        out[k] = [result.A0, result.AF, *result.Ai, *[result.sets[name] for name in sets]]
    return out


def curve_a_area(arm: Arm, dtheta) -> float:
    """Green's term of Table II's curve a, derived by hand (compare Eq. 16 as printed).

    Curve a: θ1 = Δθ1, θ3 = π/2 - Δθ3, θ2 from π/2 - Δθ2 to π/2 + Δθ2 (for θ* = [0, π/2, π/2]).
    With w = l2 + l3 e^{iθ3}, the integrand ½ Im(conj(x) dx/dθ2) is ½(|w|² + l1 Re(w e^{iθ2})), so

        A_a = Δθ2 (l2² + l3² + 2 l2 l3 sin Δθ3) - l1 l3 sin Δθ2 cos Δθ3.

    Eq. (16) prints ½[π(l2² + l3²) + 2π l2 l3 sin Δθ3 - 2 l1 l3 sin Δθ2 cos Δθ3]: the range of θ2
    (2Δθ2) is replaced by π in the first two terms, which is right only for Δθ2 = 90°.
    """
    d1, d2, d3 = np.radians(dtheta)
    l1, l2, l3 = arm.links
    return float(d2 * (l2**2 + l3**2 + 2 * l2 * l3 * np.sin(d3)) - l1 * l3 * np.sin(d2) * np.cos(d3))


def curve_s_area(arm: Arm, dtheta) -> float:
    """Green's term of Table III's curve s, Eq. (19): θ2 = b̄2, θ3 = π/2 - Δθ3, θ1 from -Δθ1 to b1."""
    d1, d2, d3 = np.radians(dtheta)
    l1, l2, l3 = arm.links
    b1, b2 = arm.lower[0], arm.upper[1]
    return float(
        (b1 + d1)
        / 2
        * (
            l1**2
            + l2**2
            + l3**2
            + 2 * l1 * l2 * np.cos(b2)
            + 2 * l2 * l3 * np.sin(d3)
            + 2 * l1 * l3 * np.sin(d3 - b2)
        )
    )
