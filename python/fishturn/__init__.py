"""fishturn: steady turning of tail-actuated robotic fish.

The same Rust library as the ``fishturn`` command line, with numpy arrays:

>>> import fishturn
>>> a, A = fishturn.coefficients("rigid", "tan2010-exp")
>>> turns = fishturn.steady_turns("rigid", "tan2010-exp", theta_b="30deg")
>>> table = fishturn.sweep("rigid", "tan2010-sim", vary={"theta_b": numpy.linspace(0, 0.7, 1001)})

Parameters are keywords in SI units (see :func:`gaits`); angles may also be
strings with a ``deg`` or ``rad`` suffix (``theta_b="20deg"``). Bad input raises
``ValueError`` with the command line's message.

Campaigns — many gait points or runs: :func:`evaluate` and :func:`simulate_many`
(vectorised in Rust), :func:`sensitivity` (Sobol indices with SALib) and the
:mod:`fishturn.campaign` module (the same on a Dask cluster, to Parquet); the
last two need the extras: ``pip install 'fishturn[campaign]'``.
"""

from __future__ import annotations

import math
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _fishturn

__all__ = [
    "fin",
    "gaits",
    "coefficients",
    "steady_turns",
    "sweep",
    "simulate",
    "follow",
    "fit",
    "track",
    "design",
    "bodies",
    "evaluate",
    "simulate_many",
    "sensitivity",
    "sobol",
    "DEFAULT_TOLERANCE",
    "MAX_BEAT_RATIO",
    "PERIODIC_ACCURACY",
]

#: Default relative tolerance of :func:`simulate` (cycle means reproducible to ~5e-9).
DEFAULT_TOLERANCE: float = _fishturn.DEFAULT_TOLERANCE
#: Largest |ω1|/ω0 of a turn flagged ``valid`` (at most one turn per tail beat).
MAX_BEAT_RATIO: float = _fishturn.MAX_BEAT_RATIO
#: Default accuracy of the beat map of the periodic turns (``periodic=True``).
PERIODIC_ACCURACY: float = _fishturn.PERIODIC_ACCURACY


def _periodic(
    periodic: bool, mass: Optional[float], inertia: Optional[float], drag: Optional[str], accuracy: Optional[float]
) -> Optional[Tuple[Optional[float], Optional[float], Optional[str], float]]:
    """The compiled module's ``periodic`` argument: ``None`` unless ``periodic``."""
    if not periodic:
        given = [n for n, x in (("mass", mass), ("inertia", inertia), ("drag", drag), ("periodic_accuracy", accuracy)) if x is not None]
        if given:
            raise ValueError(f"{', '.join(given)}: only with periodic=True (the exact steady turns)")
        return None
    return (
        None if mass is None else float(mass),
        None if inertia is None else float(inertia),
        drag,
        PERIODIC_ACCURACY if accuracy is None else float(accuracy),
    )

Number = Union[float, int, str]


def gaits() -> List[Dict[str, Any]]:
    """The built-in gaits: a list of dicts with ``name``, ``description``,
    ``parameters`` (each with ``name``, ``unit``, ``default``, ``min``, ``max``,
    ``description``) and ``presets`` (name -> ``description`` and ``values``)."""
    return _fishturn.gaits()


def bodies() -> List[Dict[str, Any]]:
    """The planar body's presets (``body_preset``): for each a ``name``, a
    ``description``, its ``values`` (``M``, ``J``, ``m_x``, ``m_z``, ``J_a``,
    ``S_lat``, ``C_lat``, ``C_L``, ``C_M``; SI units), the ``shape`` they are
    estimated from and the ``sources`` of each value (every one an estimate: the
    paper gives no body)."""
    return _fishturn.bodies()


def coefficients(gait: str = "rigid", preset: str = "tan2010-sim", **params: Number) -> Tuple[np.ndarray, np.ndarray]:
    """The balance coefficients ``(a, A)`` (a0..a5, A0..A5, each a float64 array of
    six) of ``gait`` at ``preset`` with ``params`` overridden, in the paper's
    normalisation (monomials 1, ω1, ω1², v, ω1·v, v²)."""
    return _fishturn.coefficients(gait, preset, params)


Calibration = Union[str, "os.PathLike[str]", Mapping[str, Any]]


def fin(
    preset: str = "film",
    *,
    vary: Optional[Tuple[str, Sequence[Number]]] = None,
    modes: Optional[int] = None,
    arc_nodes: Optional[int] = None,
    time_nodes: Optional[int] = None,
    **params: Union[Number, str],
) -> Any:
    """The passive flexible fin's periodic response on the servo shaft, the body
    held (``fishturn fin``; docs/fin.md): a dict with the figures of
    ``fishturn fin --json`` (``curvature`` {bias, amplitude, phase, max} in 1/m and
    rad, ``resonance_hz``, ``natural_hz``, ``tip``, ``shaft_torque``, ``power``, ...)
    and numpy arrays over one beat: ``time``, ``mean_curvature`` (α(L)/L),
    ``shaft_torque_t``, ``tip_x``, ``tip_z`` and ``modes`` (phases × Legendre modes).

    ``preset`` is ``film`` or ``carbon``; ``params`` override the fin's parameters
    (``theta_b``, ``theta_0``, ``f``, ``L``, ``b``, ``E``, ``thickness``,
    ``rho_fin``, ``C_D``, ``eta``, ``shaft``, ``rho``, ``C_A``; angles may be strings such as
    ``"20deg"``). With ``vary=("f", values)`` a list of such dicts, each point
    continued from the previous (a frequency response). A fin without a periodic
    response raises ValueError saying why."""
    sweep_of = None if vary is None else (str(vary[0]), [float(x) for x in vary[1]])
    return _fishturn.fin(preset, params, modes, arc_nodes, time_nodes, sweep_of)


def _calibration(uncertainty: Optional[Calibration]) -> Optional[Tuple[str, str]]:
    """``uncertainty=``: a fit's JSON file (``fishturn fit --json``) or the dict
    :func:`fit` returns, as (JSON text, where it came from)."""
    import json

    if uncertainty is None:
        return None
    if isinstance(uncertainty, (str, os.PathLike)):
        path = os.fspath(uncertainty)
        try:
            with open(path) as f:
                return f.read(), path
        except OSError as e:
            raise ValueError(f"uncertainty: cannot read {path}: {e}") from None
    if isinstance(uncertainty, Mapping):
        # numpy arrays and scalars (a covariance edited with numpy) as plain lists and floats
        plain = lambda o: o.tolist() if hasattr(o, "tolist") else str(o)
        try:
            return json.dumps(uncertainty, allow_nan=True, default=plain), "uncertainty"
        except (TypeError, ValueError) as e:
            raise ValueError(f"uncertainty: not a fit's result ({e})") from None
    raise ValueError(
        f"uncertainty: expected the path of `fit --json` output or the dict fishturn.fit returns, not {type(uncertainty).__name__}"
    )


def steady_turns(
    gait: str = "rigid",
    preset: str = "tan2010-sim",
    *,
    body: str = "paper",
    body_preset: Optional[str] = None,
    uncertainty: Optional[Calibration] = None,
    probability: Union[None, str, Sequence[str]] = None,
    periodic: bool = False,
    mass: Optional[float] = None,
    inertia: Optional[float] = None,
    drag: Optional[str] = None,
    periodic_accuracy: Optional[float] = None,
    **params: Number,
) -> Dict[str, Any]:
    """Every steady turn, as ``fishturn roots --json``: a dict with ``roots`` (a
    list of dicts with ``omega1``, ``v``, ``R``, ``T1``, ``physical``,
    ``direction``, ``stability``, ``residual``, ``crossing``, ``beat_ratio``,
    ``valid``, ``cluster``), ``verdict``, ``at_infinity``, ``certified``,
    ``certificate``. The turns a fish can settle into (forward, stable, valid) come
    first. ``cluster`` is ``None`` for a simple root, else the count of the cluster
    the point stands for (a double root, or roots closer together than double
    precision separates: then ``certified`` is ``False``).

    ``body="planar"`` is the free planar body (``--body planar``): each turn also
    has ``u`` (sway, m/s), ``beta`` (drift angle, rad), ``speed`` and the
    ``eigenvalues`` of the body's linearisation; its parameters (``M``, ``J``,
    ``m_x``, ``m_z``, ``J_a``, ``S_lat``, ``C_lat``, ``C_L``, ``C_M``, or
    ``spheroid="0.16x0.05"``) go in ``params``, their defaults from ``body_preset``
    (default: the one named as ``preset``).

    ``uncertainty`` is a calibration — the dict :func:`fit` returns, or the path of
    ``fishturn fit --json`` output — for the same gait, body and preset: its
    estimates replace the fitted parameters' values, and each turn gets an
    ``uncertainty`` dict (``omega1``, ``v``, ``R``, ``T1``, with the planar body ``u``,
    ``beta``, ``speed``: each ``{"se", "lo", "hi"}``, the 95 % band; and their
    ``derivatives`` with respect to the fitted parameters) from the fit's covariance
    by the delta method (``roots --uncertainty``). ``probability`` adds, for
    each event (``"|R|<0.3"``, ``"T1>20"``, ``"R=-0.35:-0.25"``; SI units), its
    probability under that covariance: ``uncertainty["probability"][event]``.

    ``periodic=True`` (``roots --periodic``) adds to every root its exact steady
    turn: ``periodic``, the periodic orbit of the time-domain model the root
    becomes at the body's own inertia (continued from the heavy-body limit), a
    dict with the cycle means ``omega1``, ``v`` (``u``, ``beta`` for the planar
    body), ``R`` (the circle through the beat-start positions), ``T1``, the
    within-beat ``pp_omega1``, ``pp_v``, the Floquet ``multipliers`` (``[re, im]``
    pairs), ``stability``, ``averaged_stability``, ``start`` (the state at beat
    phase 0), ``residual``, ``map_error``; or ``None`` beside ``periodic_reason``
    (``"fold at lambda = 0.4351"``, ...) and ``periodic_lambda``. The paper's body
    needs ``mass`` (kg) and ``inertia`` (kg·m²); ``drag`` is ``"square"`` (v², the
    averaged model's, the default) or ``"abs"``; ``periodic_accuracy`` the beat
    map's (default :data:`PERIODIC_ACCURACY`). See ``docs/periodic.md``."""
    events = [] if probability is None else [probability] if isinstance(probability, str) else list(probability)
    spec = _periodic(periodic, mass, inertia, drag, periodic_accuracy)
    return _fishturn.steady_turns(gait, preset, body, body_preset, params, _calibration(uncertainty), events, spec)


def sweep(
    gait: str = "rigid",
    preset: str = "tan2010-sim",
    *,
    vary: Mapping[str, Sequence[float]],
    body: str = "paper",
    body_preset: Optional[str] = None,
    uncertainty: Optional[Calibration] = None,
    periodic: bool = False,
    mass: Optional[float] = None,
    inertia: Optional[float] = None,
    drag: Optional[str] = None,
    periodic_accuracy: Optional[float] = None,
    **params: Number,
) -> Dict[str, np.ndarray]:
    """Every steady turn at every point of a sweep, tracked into branches.

    ``vary`` maps one or two parameter names to arrays of values (SI units, any
    order and spacing; with two, the grid of both, branches tracked along the
    first). Returns a dict of equal-length numpy arrays, one entry per root and
    point — the columns of ``fishturn sweep``'s CSV: the varied parameters,
    ``branch`` (int64), ``omega1``, ``v``, ``R``, ``T1`` (NaN when straight),
    ``physical``, ``direction``, ``stability``, ``residual``, ``certified``,
    ``beat_ratio``, ``valid``, ``event`` (``"appears"``, ``"vanishes"`` or ``""``);
    with ``body="planar"`` also ``u``, ``beta``, ``speed`` (its parameters may be
    varied too). ``pandas.DataFrame(result)`` takes it as is. With
    ``uncertainty`` (a calibration, as for :func:`steady_turns`) also ``se_R``,
    ``R_lo``, ``R_hi``, ``se_T1``, ``T1_lo``, ``T1_hi`` (the planar body: ``se_u``,
    ``se_beta``, ``beta_lo``, ``beta_hi``), NaN at a fold.

    ``periodic=True`` (``sweep --periodic``; ``mass``, ``inertia``, ``drag``,
    ``periodic_accuracy`` as for :func:`steady_turns`) adds every row's periodic
    turn, continued along the swept parameter from the same branch's at the point
    before: ``periodic_omega1``, ``periodic_v``, ``periodic_R``, ``periodic_T1``,
    ``periodic_multiplier`` (the largest modulus), ``periodic_pp_omega1`` (the
    planar body: ``periodic_u``, ``periodic_beta``), NaN where there is none,
    ``periodic_stability`` and ``periodic_reason`` (``""`` where there is one).

    Runs in parallel (rayon, as the CLI) with the GIL released; Ctrl-C raises
    ``KeyboardInterrupt`` between chunks.

    >>> t = sweep("rigid", "tan2010-sim", vary={"theta_b": np.radians(np.arange(0, 41))})
    >>> t["R"][t["physical"]]
    """
    arrays = {}
    for k, v in vary.items():
        a = np.ascontiguousarray(np.asarray(v, dtype=np.float64))
        if a.ndim != 1:
            raise ValueError(f"vary[{k!r}]: expected a one-dimensional array, got shape {a.shape}")
        arrays[k] = a
    spec = _periodic(periodic, mass, inertia, drag, periodic_accuracy)
    out = _fishturn.sweep(gait, preset, arrays, body, body_preset, params, _calibration(uncertainty), spec)
    for k in ("direction", "stability", "event", "periodic_stability", "periodic_reason"):
        if k in out:
            out[k] = np.asarray(out[k], dtype=str)
    return out


def simulate(
    gait: str = "rigid",
    preset: str = "tan2010-sim",
    *,
    mass: Optional[float] = None,
    inertia: Optional[float] = None,
    initial: Union[None, int, Mapping[str, float]] = None,
    duration: Optional[float] = None,
    sample: Optional[float] = None,
    drag: str = "abs",
    tolerance: Optional[float] = None,
    sideslip: Optional[Mapping[str, float]] = None,
    body: str = "paper",
    body_preset: Optional[str] = None,
    schedule: Any = None,
    anchored_fin: bool = False,
    fin_steps: Optional[int] = None,
    fin_loads: Optional[str] = None,
    **params: Number,
) -> Dict[str, Any]:
    """The time-domain model (``fishturn simulate``). ``body="planar"``: the free
    planar body, its mass, inertia, added masses and lateral forces from
    ``body_preset`` and ``params`` (no ``mass``, ``inertia`` or ``sideslip``). Else a
    body of ``mass`` kg and yaw
    ``inertia`` kg·m², from ``initial`` = ``{"v": ..., "omega1": ...}`` (default at
    rest; with ``sideslip`` also ``"u"``) or the index of a steady turn (as
    :func:`steady_turns` lists them), for ``duration`` s (default 400 beats),
    sampled every ``sample`` s (default 1/8 beat), drag ``"abs"`` (v·|v|) or
    ``"square"`` (v², the averaged model's). ``sideslip={"S_lat": m², "C_lat": ...}``
    lets the body slip sideways against the lateral drag ½·ρ·S_lat·C_lat·u·|u|
    (``simulate --sideslip``). ``schedule`` changes gait parameters during the run
    (``simulate --schedule``): a CSV file's path, or columns — a dict of sequences or
    a pandas DataFrame — ``t`` (s, increasing) and one per gait parameter, each row's
    values held from its time on; a change takes effect at the next beat boundary.

    Returns ``t``, ``x``, ``z``, ``heading``, ``v``, ``omega1`` (with ``sideslip``
    also ``u``; with a schedule each scheduled parameter, as in effect at each
    sample; numpy arrays), ``summary`` (a dict as ``simulate --json``'s) and, with a
    schedule, ``segments`` (each stretch's ``start``, ``beats`` and ``values``).

    With ``gait="fin"`` the fin's own dynamics are integrated with the free body
    (``fin_steps`` Radau IIA steps per beat, default 128): the result also has
    ``curvature`` (the fin's mean curvature at each sample, 1/m) and the summary a
    ``fin`` dict; ``fin_loads="lighthill"`` loads the fin by Lighthill's force as
    the body is (``"strip"``, the default: the strip's normal load and drag, as the
    held fin; ``simulate --fin-loads``); ``anchored_fin=True`` prescribes the fin's
    shape on the held body instead (``simulate --anchored-fin``)."""
    root: Optional[int] = None
    v0 = w0 = u0 = 0.0
    keys = {"v", "omega1", "u"} if sideslip is not None or body == "planar" else {"v", "omega1"}
    if isinstance(initial, (int, np.integer)) and not isinstance(initial, bool):
        if initial < 0:
            raise ValueError(f"initial={initial}: a root index counts from 0")
        root = int(initial)
    elif initial is not None:
        unknown = set(initial) - keys
        if unknown:
            hint = " (u needs sideslip)" if "u" in unknown else ""
            raise ValueError(f"initial: unknown key(s) {sorted(unknown)}{hint} (expected {', '.join(sorted(keys))})")
        v0 = float(initial.get("v", 0.0))
        w0 = float(initial.get("omega1", 0.0))
        u0 = float(initial.get("u", 0.0))
    lateral = None
    if sideslip is not None:
        unknown = set(sideslip) - {"S_lat", "C_lat"}
        missing = {"S_lat", "C_lat"} - set(sideslip)
        if unknown or missing:
            raise ValueError(
                f"sideslip: expected the keys S_lat and C_lat"
                f"{'; unknown ' + str(sorted(unknown)) if unknown else ''}{'; missing ' + str(sorted(missing)) if missing else ''}"
            )
        lateral = (float(sideslip["S_lat"]), float(sideslip["C_lat"]))
    as_float = lambda x: None if x is None else float(x)
    schedule_path = schedule_columns = None
    if isinstance(schedule, (str, os.PathLike)):
        schedule_path = os.fspath(schedule)
    elif schedule is not None:
        schedule_columns = _columns(schedule)
    return _fishturn.simulate(
        gait, preset, as_float(mass), as_float(inertia), v0, w0, u0, root, duration, sample, drag, tolerance, lateral,
        body, body_preset, params, schedule_path, schedule_columns, bool(anchored_fin),
        None if fin_steps is None else int(fin_steps), fin_loads,
    )


def follow(
    gait: str = "rigid",
    preset: str = "tan2010-sim",
    *,
    mass: Optional[float] = None,
    inertia: Optional[float] = None,
    heading: Optional[Number] = None,
    turn_rate: Optional[float] = None,
    circle: Optional[float] = None,
    centre: Optional[Tuple[float, float]] = None,
    waypoints: Any = None,
    actuate: str = "theta_b",
    limits: Optional[Tuple[Number, Number]] = None,
    feedforward: bool = True,
    gains: Optional[Mapping[str, float]] = None,
    map_params: Optional[Mapping[str, Number]] = None,
    lookahead: Optional[float] = None,
    acceptance: Optional[float] = None,
    band: float = 2.0,
    speed: Optional[float] = None,
    frequency_limits: Optional[Tuple[float, float]] = None,
    map: Optional[str] = None,
    initial: Optional[Mapping[str, float]] = None,
    duration: Optional[float] = None,
    sample: Optional[float] = None,
    drag: str = "abs",
    tolerance: Optional[float] = None,
    sideslip: Optional[Mapping[str, float]] = None,
    body: str = "paper",
    body_preset: Optional[str] = None,
    anchored_fin: bool = False,
    fin_steps: Optional[int] = None,
    fin_loads: Optional[str] = None,
    **params: Number,
) -> Dict[str, Any]:
    """A closed-loop run (``fishturn follow``): a controller sets the gait
    parameter ``actuate`` once per beat so that the simulated fish does one task —
    ``heading`` (degrees, or a string with a ``deg``/``rad`` suffix), ``turn_rate``
    (rad/s), ``circle`` (signed radius in m, about ``centre`` = ``(x, z)``, default
    the circle tangent to the start) or ``waypoints`` (an ``N × 2`` array of
    ``(x, z)`` in m, or a CSV file with columns ``x``, ``z``).

    The controller: feedforward from the averaged model's steady-turn map (off
    with ``feedforward=False``) plus feedback on the heading error with gains
    placed on the linearised yaw model (``gains={"kp":…, "ki":…, "kd":…}``
    overrides any of them); ``map_params`` builds the map with other parameter
    values (a wrong model, e.g. ``{"Cd": 0.065}``); ``map`` is the model the maps
    come from, ``"paper"`` (the default) or ``"planar"`` (with ``body="planar"``); ``limits`` bounds the command
    (default: the parameter's range). ``speed`` (m/s) also holds the forward speed
    with the beat frequency, within ``frequency_limits`` (Hz; default half to
    twice the gait's ``f``). The plant is :func:`simulate`'s model: the
    same ``mass``, ``inertia``, ``sideslip``, ``body`` … ``initial`` =
    ``{"v":…, "omega1":…, "u":…}`` (default: straight swimming at the map's speed).
    With ``gait="fin"`` the fin is free, as in :func:`simulate` (``fin_steps``
    Radau IIA steps per beat, default 128, ``fin_loads``; its state carries from
    beat to beat), unless ``anchored_fin=True`` prescribes its shape on the held body.

    Returns the trajectory (``t``, ``x``, ``z``, ``heading``, ``v``, ``omega1``,
    ``u`` with sideslip, the actuated parameter, ``f`` with ``speed``,
    ``reference``, ``cross_track`` for paths; numpy arrays), ``beats`` (the
    controller's view of each beat: arrays ``t``, ``heading``, ``mean_heading``,
    ``mean_speed``, ``reference``, ``error``, ``feedforward``, ``command``,
    ``frequency``, ``saturated``, ``leg``), ``summary`` and ``controller`` (dicts as
    ``follow --json``'s)."""
    given = [k for k, v in (("heading", heading), ("turn_rate", turn_rate), ("circle", circle), ("waypoints", waypoints)) if v is not None]
    if len(given) != 1:
        raise ValueError(f"follow: give exactly one task of heading, turn_rate, circle, waypoints (got {given or 'none'})")
    if centre is not None and circle is None:
        raise ValueError("centre: needs circle")
    if heading is not None:
        if isinstance(heading, str):
            h = heading.strip()
            h = h if h.endswith(("deg", "rad")) else h + "deg"
            task = ("heading", [_angle(h)])
        else:
            task = ("heading", [math.radians(float(heading))])
    elif turn_rate is not None:
        task = ("turn_rate", [float(turn_rate)])
    elif circle is not None:
        task = ("circle", [float(circle)] + ([float(centre[0]), float(centre[1])] if centre is not None else []))
    else:
        if isinstance(waypoints, (str, os.PathLike)):
            cols = _columns_of_file(os.fspath(waypoints))
            xz = np.column_stack([cols["x"], cols["z"]])
        else:
            xz = np.asarray(waypoints, dtype=float)
        if xz.ndim != 2 or xz.shape[1] != 2:
            raise ValueError(f"waypoints: expected an N x 2 array of (x, z), got shape {xz.shape}")
        task = ("waypoints", [float(v) for v in xz.reshape(-1)])
    lim = None if limits is None else (_angle(limits[0]), _angle(limits[1]))
    g = None
    if gains is not None:
        unknown = set(gains) - {"kp", "ki", "kd"}
        if unknown:
            raise ValueError(f"gains: unknown key(s) {sorted(unknown)} (expected kp, ki, kd)")
        g = tuple(None if gains.get(k) is None else float(gains[k]) for k in ("kp", "ki", "kd"))
    keys = {"v", "omega1", "u"} if sideslip is not None or body == "planar" else {"v", "omega1"}
    init = (None, 0.0, 0.0)
    if initial is not None:
        unknown = set(initial) - keys
        if unknown:
            raise ValueError(f"initial: unknown key(s) {sorted(unknown)} (expected {', '.join(sorted(keys))})")
        init = (None if "v" not in initial else float(initial["v"]), float(initial.get("omega1", 0.0)), float(initial.get("u", 0.0)))
    lateral = None
    if sideslip is not None:
        if set(sideslip) != {"S_lat", "C_lat"}:
            raise ValueError("sideslip: expected the keys S_lat and C_lat")
        lateral = (float(sideslip["S_lat"]), float(sideslip["C_lat"]))
    as_float = lambda x: None if x is None else float(x)
    return _fishturn.follow(
        gait, preset, as_float(mass), as_float(inertia), task, actuate, lim, bool(feedforward), g,
        None if map_params is None else dict(map_params), as_float(lookahead), as_float(acceptance), float(band), init,
        as_float(duration), as_float(sample), drag, as_float(tolerance), lateral, body, body_preset, params,
        as_float(speed), None if frequency_limits is None else (float(frequency_limits[0]), float(frequency_limits[1])),
        map, bool(anchored_fin), None if fin_steps is None else int(fin_steps), fin_loads,
    )


def fit(
    data: Union[str, os.PathLike, Mapping[str, Sequence[Any]], Any],
    free: Union[str, Sequence[str]],
    gait: str = "rigid",
    preset: str = "tan2010-sim",
    *,
    starts: int = 8,
    body: str = "paper",
    body_preset: Optional[str] = None,
    periodic: bool = False,
    mass: Optional[float] = None,
    inertia: Optional[float] = None,
    drag: Optional[str] = None,
    periodic_accuracy: Optional[float] = None,
    **params: Number,
) -> Dict[str, Any]:
    """Calibrate ``free`` parameters on measured turns (``fishturn fit``): returns
    the report of ``fit --json`` — estimates with standard errors, correlation
    and covariance, χ², dof, per-row residuals.

    ``data`` is the path of a CSV file as the command line takes it, or the same
    table in memory: a dict of columns (``{"theta_b": [...], "f": [...], "R": [...]}``,
    lists or numpy arrays) or a ``pandas``/``polars`` DataFrame. One row per
    experiment: columns named after gait parameters (numbers in SI units, or
    strings such as ``"20deg"``), measured ``R`` and/or ``T1``, optional
    ``sigma_R``, ``sigma_T1``; ``None`` or NaN leaves an optional field empty.
    Errors name the row (counted from 1) and the column: ``data:3, column 2 (f): …``.
    With ``body="planar"`` the body's parameters may be free too (``C_lat``, ``C_L``, …).
    ``periodic=True`` (``fit --periodic``; ``mass``, ``inertia``, ``drag``,
    ``periodic_accuracy`` as for :func:`steady_turns`) calibrates on the periodic
    turns of the time-domain model: the prediction is the periodic turn nearest to
    each measurement, each row's ``periodic`` in the report.

    >>> fishturn.fit({"theta_b": ["10deg", "20deg", "30deg"], "R": [-0.82, -0.41, -0.29]},
    ...              "Cd", "rigid", "tan2010-exp")                       # doctest: +SKIP
    """
    names = [s.strip() for s in free.split(",")] if isinstance(free, str) else list(free)
    spec = _periodic(periodic, mass, inertia, drag, periodic_accuracy)
    if isinstance(data, (str, os.PathLike)):
        return _fishturn.fit(gait, preset, os.fspath(data), names, int(starts), body, body_preset, params, spec)
    return _fishturn.fit_columns(gait, preset, _columns(data), names, int(starts), body, body_preset, params, spec)


def _angle(x: Number) -> float:
    """A number, or a string with a ``deg`` or ``rad`` suffix, in radians."""
    if isinstance(x, str):
        t = x.strip()
        try:
            if t.endswith("deg"):
                return math.radians(float(t[:-3]))
            if t.endswith("rad"):
                return float(t[:-3])
            return float(t)
        except ValueError:
            raise ValueError(f"`{x}` is not a number (an angle may carry a deg or rad suffix)") from None
    return float(x)


def _columns_of_file(path: str) -> Dict[str, List[float]]:
    """The numeric columns of a CSV file (``#`` comments), errors naming the line."""
    import csv

    with open(path, newline="") as f:
        rows = [(i + 1, r) for i, r in enumerate(csv.reader(f)) if r and not r[0].lstrip().startswith("#")]
    if not rows:
        raise ValueError(f"{path}: empty file (expected a header)")
    header = [h.strip() for h in rows[0][1]]
    out: Dict[str, List[float]] = {h: [] for h in header}
    for line, r in rows[1:]:
        if len(r) != len(header):
            raise ValueError(f"{path}:{line}: {len(r)} fields, the header has {len(header)}")
        for j, (h, v) in enumerate(zip(header, r)):
            try:
                out[h].append(float(v))
            except ValueError:
                raise ValueError(f"{path}:{line}, column {j + 1} ({h}): `{v}` is not a number") from None
    for need in ("x", "z"):
        if need not in out:
            raise ValueError(f"{path}: no column `{need}` (the header has: {', '.join(header)})")
    return out


def _columns(data: Any) -> List[Tuple[str, List[str]]]:
    """Named columns of text fields from a dict of sequences or a DataFrame
    (anything with ``columns`` and ``data[name]``), each value written as the
    command line would read it from a file (floats in their shortest round-trip form)."""
    if hasattr(data, "columns") and not isinstance(data, Mapping):
        pairs = [(str(c), data[c]) for c in data.columns]
    elif isinstance(data, Mapping):
        pairs = [(str(c), v) for c, v in data.items()]
    else:
        raise ValueError(
            f"data: expected a CSV path, a dict of columns or a DataFrame, not {type(data).__name__}"
        )
    out = []
    for k, (name, values) in enumerate(pairs, start=1):
        if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
            raise ValueError(f"data, column {k} ({name}): expected a sequence of values, not {type(values).__name__}")
        out.append((name, [_field(name, k, v) for v in values]))
    return out


def _field(name: str, k: int, v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, str):
        return v
    if isinstance(v, (bool, np.bool_)):
        raise ValueError(f"data, column {k} ({name}): expected a number or a string such as '20deg', not {v!r}")
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        x = float(v)
        return "" if math.isnan(x) else repr(x)
    raise ValueError(f"data, column {k} ({name}): expected a number or a string such as '20deg', not {type(v).__name__}")


def track(
    t: Sequence[float],
    x: Sequence[float],
    y: Sequence[float],
    heading: Optional[Sequence[float]] = None,
    *,
    skip: float = 0.0,
    loss: str = "linear",
    heading_zero: str = "y",
) -> Dict[str, Any]:
    """The steady turn of a measured trajectory (``fishturn track``): positions
    ``x``, ``y`` (m) at strictly increasing times ``t`` (s), optionally the heading
    (rad, counter-clockwise positive; zero along ``heading_zero``: ``"y"`` as
    :func:`simulate` writes it, or ``"x"``); ``skip`` drops the first seconds,
    ``loss`` is ``"linear"``, ``"huber"`` or ``"cauchy"``. Returns the report of
    ``track --json`` (centre, ``R`` and ``se_R``, ``omega1``, ``T1``, speed,
    residual, ``straight``, ..., and with a heading the ``drift`` angle: ``mean``,
    ``se``, ``into_turn``)."""
    col = lambda a: np.asarray(a, dtype=np.float64).ravel().tolist()
    h = None if heading is None else col(heading)
    return _fishturn.track(col(t), col(x), col(y), h, float(skip), loss, heading_zero)


def design(
    gait: str = "rigid",
    preset: str = "tan2010-sim",
    *,
    target: Optional[Mapping[str, float]] = None,
    free: Union[str, Sequence[str], Mapping[str, Tuple[float, float]]],
    points: int = 801,
    body: str = "paper",
    body_preset: Optional[str] = None,
    uncertainty: Optional[Calibration] = None,
    tolerance: Union[str, float, Sequence[float]] = "5%",
    periodic: bool = False,
    mass: Optional[float] = None,
    inertia: Optional[float] = None,
    drag: Optional[str] = None,
    periodic_accuracy: Optional[float] = None,
    minimise: Optional[str] = None,
    limit: Optional[Mapping[str, float]] = None,
    **params: Number,
) -> Dict[str, Any]:
    """Every gait that gives a wanted turn (``fishturn design``): ``target`` maps
    ``"R"`` (signed, m), ``"|R|"`` or ``"T1"`` (s) to values (one, or R and T1);
    ``free`` names one or two parameters (their declared ranges) or maps them to
    ``(lo, hi)`` in SI units. Returns the report of ``design --json``:
    ``designs`` (values, turn, branch, error), ``curves`` (two free, one target),
    ``reachable`` and ``scanned``.

    With ``uncertainty`` (a calibration, as for :func:`steady_turns`) the report
    also has ``uncertainty``: for each design the ``probability`` that its true
    turn meets every target within ``tolerance`` (``"5%"`` of the target, or
    absolute values in the targets' units, one or one per target) and the turn's
    bands; ``curves``: the probability at every point of every curve.

    ``periodic=True`` (``design --periodic``; ``mass``, ``inertia``, ``drag``,
    ``periodic_accuracy`` as for :func:`steady_turns`) designs on the periodic
    turns of the time-domain model: each design's ``turn`` is then the periodic
    turn's cycle means, with ``periodic`` and the ``averaged`` root beside it.

    ``limit`` maps outputs of the gait (the gait ``fin``: ``"shaft_torque_max"``,
    ``"shaft_torque"``, ``"power"``, ``"curvature_max"``) to their largest allowed
    values (``design --limit``): designs over one move to ``excluded``, and each
    design gets ``outputs``. ``minimise="T1"`` (the fastest turn) or ``"|R|"`` (the
    tightest) instead of ``target`` (``design --minimise``) returns the best value
    of the one free parameter among the turns a fish settles into, within the
    limits: ``best`` and every ``candidates`` (``at``: ``"minimum"``,
    ``{"limit": name}``, ``"range_end"`` or ``"branch_end"``)."""
    if (target is None) == (minimise is None):
        raise ValueError("design: give target= or minimise=, not both nor neither")
    if isinstance(free, str):
        spec = [(s.strip(), None, None) for s in free.split(",")]
    elif isinstance(free, Mapping):
        spec = [(k, float(lo), float(hi)) for k, (lo, hi) in free.items()]
    else:
        spec = [(s, None, None) for s in free]
    targets = [(k, float(v)) for k, v in (target or {}).items()]
    limits = [(k, float(v)) for k, v in (limit or {}).items()]
    if isinstance(tolerance, str):
        tol = tolerance
    elif isinstance(tolerance, (int, float)):
        tol = repr(float(tolerance))
    else:
        tol = ",".join(repr(float(t)) for t in tolerance)
    per = _periodic(periodic, mass, inertia, drag, periodic_accuracy)
    return _fishturn.design(
        gait,
        preset,
        targets,
        spec,
        int(points),
        body,
        body_preset,
        params,
        _calibration(uncertainty),
        tol,
        per,
        limits,
        minimise,
    )


def _sample_matrix(samples: Any) -> Tuple[List[str], np.ndarray]:
    """Parameter names and a C-contiguous ``rows × names`` float64 matrix from a
    dict of equal-length sequences or a DataFrame."""
    if hasattr(samples, "columns") and not isinstance(samples, Mapping):
        names = [str(c) for c in samples.columns]
        cols = [np.asarray(samples[c], dtype=np.float64) for c in samples.columns]
    elif isinstance(samples, Mapping):
        names = [str(k) for k in samples]
        cols = [np.asarray(v, dtype=np.float64) for v in samples.values()]
    else:
        raise ValueError(f"samples: expected a dict of columns or a DataFrame, not {type(samples).__name__}")
    if not names:
        raise ValueError("samples: no parameter columns")
    for name, c in zip(names, cols):
        if c.ndim != 1:
            raise ValueError(f"samples[{name!r}]: expected a one-dimensional array, got shape {c.shape}")
        if len(c) != len(cols[0]):
            raise ValueError(f"samples[{name!r}]: {len(c)} values, {names[0]!r} has {len(cols[0])}")
    return names, np.ascontiguousarray(np.column_stack(cols))


def evaluate(
    gait: str = "rigid",
    preset: str = "tan2010-sim",
    *,
    samples: Any,
    body: str = "paper",
    body_preset: Optional[str] = None,
    threads: Optional[int] = None,
    periodic: bool = False,
    **params: Number,
) -> Dict[str, np.ndarray]:
    """The steady turn a fish settles into at many gait points at once.

    ``samples`` maps parameter names to equal-length arrays (SI units; a dict or a
    DataFrame): row ``i`` is the gait point with those values, the others from
    ``preset`` and ``params``. Each row's turn is the first of its roots that is
    forward, stable and valid (the fastest). Returns arrays ``found`` (bool: the row
    has such a turn), ``settling`` (how many it has), ``certified``, ``omega1``,
    ``v``, ``R``, ``T1``, ``u``, ``beta``, ``speed`` (NaN where none). Every value is
    checked against its range first (``ValueError`` naming the row and parameter);
    rows run in parallel (``threads``, default all cores) with the GIL released.

    With ``periodic=True`` (the planar body only: ``body="planar"``) each row's turn
    is also continued to the exact periodic turn of the time-domain model, which a
    light body settles into (``fishturn roots --body planar --periodic``): arrays
    ``periodic_found``, ``omega1_periodic``, ``v_periodic``, ``R_periodic``,
    ``T1_periodic`` (NaN where it is not found or does not settle).
    """
    names, m = _sample_matrix(samples)
    return _fishturn.evaluate(gait, preset, body, body_preset, names, m, params, threads, periodic)


def simulate_many(
    gait: str = "rigid",
    preset: str = "tan2010-sim",
    *,
    samples: Any,
    duration: float,
    mass: Optional[float] = None,
    inertia: Optional[float] = None,
    initial: Optional[Mapping[str, float]] = None,
    drag: str = "abs",
    tolerance: Optional[float] = None,
    sideslip: Optional[Mapping[str, float]] = None,
    body: str = "paper",
    body_preset: Optional[str] = None,
    threads: Optional[int] = None,
    **params: Number,
) -> Dict[str, np.ndarray]:
    """A time-domain run (:func:`simulate`) from every row of ``samples`` (as for
    :func:`evaluate`), each for ``duration`` s from ``initial`` = ``{"v", "omega1"}``
    (default at rest). Returns arrays ``blew_up``, ``settled``, ``mean_omega1``,
    ``mean_v`` (the cycle means over the last beats), ``R``, ``T1``, ``beta`` (the
    mean drift angle with sideslip) and ``settling_time`` (s: the end of the first
    beat from which every beat's mean turn rate stays within 2 % of the cycle
    mean; NaN if it never does)."""
    names, m = _sample_matrix(samples)
    options = _run_options(duration, mass, inertia, initial, drag, tolerance, sideslip)
    return _simulate_many(gait, preset, body, body_preset, names, m, options, params, threads)


def _run_options(duration, mass, inertia, initial, drag, tolerance, sideslip) -> Dict[str, Any]:
    """The options of :func:`simulate_many`, checked, as plain JSON-able values
    (a campaign's manifest records them)."""
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration: expected a positive number of seconds, got {duration!r}")
    init = dict(initial or {})
    unknown = set(init) - {"v", "omega1"}
    if unknown:
        raise ValueError(f"initial: unknown key(s) {sorted(unknown)} (expected v, omega1)")
    lateral = None
    if sideslip is not None:
        if set(sideslip) != {"S_lat", "C_lat"}:
            raise ValueError("sideslip: expected the keys S_lat and C_lat")
        lateral = [float(sideslip["S_lat"]), float(sideslip["C_lat"])]
    f = lambda x: None if x is None else float(x)
    return {"duration": float(duration), "mass": f(mass), "inertia": f(inertia),
            "initial": [float(init.get("v", 0.0)), float(init.get("omega1", 0.0))], "drag": drag,
            "tolerance": f(tolerance), "sideslip": lateral}


def _simulate_many(gait, preset, body, body_preset, names, rows, o: Mapping[str, Any], params, threads):
    """:func:`simulate_many` on a checked matrix with :func:`_run_options`' options."""
    return _fishturn.simulate_many(
        gait, preset, body, body_preset, names, rows, o["mass"], o["inertia"], tuple(o["initial"]), o["duration"],
        o["drag"], o["tolerance"], None if o["sideslip"] is None else tuple(o["sideslip"]), params, threads,
    )


from ._sensitivity import sensitivity, sobol  # noqa: E402
