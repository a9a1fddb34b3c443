"""Sobol' sensitivity indices (SALib) of fishturn's outputs: which parameters
decide the turn. Sampling and analysis are SALib's (Saltelli's scheme on a
scrambled Sobol' sequence, Jansen's estimators, bootstrap confidence intervals);
the model evaluations are fishturn's, vectorised in Rust. Needs the extras:
``pip install 'fishturn[campaign]'``. Method and a worked example:
``docs/campaigns.md``.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

Number = Union[float, int, str]

#: Outputs of the steady turn (the one a fish settles into, :func:`fishturn.evaluate`).
STEADY_OUTPUTS = ("R", "|R|", "T1", "omega1", "v", "u", "beta", "speed")
#: Outputs of the exact periodic turn (``periodic=True``, the planar body).
PERIODIC_OUTPUTS = ("R", "|R|", "T1", "omega1", "v")
#: Outputs of a time-domain run (:func:`fishturn.simulate_many`).
SIMULATE_OUTPUTS = ("settling_time", "mean_omega1", "mean_v", "sim_R", "sim_T1", "mean_beta")


def _salib():
    try:
        from SALib.analyze import sobol as analyze
        from SALib.sample import sobol as sample
    except ImportError:  # pragma: no cover - the extras' message
        raise ImportError(
            "fishturn.sensitivity needs SALib: pip install 'fishturn[campaign]' (or pip install SALib)"
        ) from None
    return sample, analyze


def sobol(
    func: Callable[[np.ndarray], np.ndarray],
    bounds: Mapping[str, Tuple[float, float]],
    n: int = 1024,
    *,
    seed: int = 0,
    conf_level: float = 0.95,
    num_resamples: int = 200,
) -> Dict[str, Any]:
    """Sobol' first-order and total indices of ``func`` over independent uniform
    inputs in ``bounds`` (name -> ``(lo, hi)``), from ``n`` base samples (a power of
    2; ``n × (k + 2)`` evaluations for ``k`` inputs).

    ``func`` takes the ``rows × k`` sample matrix (columns in the order of
    ``bounds``) and returns one output per row; NaN marks a row without an output
    (for fishturn: no turn the fish settles into, or a run that blew up). Such rows
    are counted, and the base samples they belong to are left out of the analysis
    as a whole (each base sample's ``k + 2`` rows form one estimate), which keeps
    the estimators unbiased for the outputs that exist; the result says how many.

    Returns a dict: ``names``, ``S1``, ``S1_conf``, ``ST``, ``ST_conf`` (numpy arrays;
    ``*_conf`` the half-width of the ``conf_level`` bootstrap interval), ``n``,
    ``evaluations``, ``missing`` (rows without an output), ``dropped`` (base samples
    left out), ``used`` (base samples analysed).
    """
    sample, analyze = _salib()
    names = list(bounds)
    if not names:
        raise ValueError("bounds: no parameters")
    n = int(n)
    if n < 2 or n & (n - 1):
        raise ValueError(f"n: expected a power of 2 (Sobol' sequences balance there), got {n}")
    if not 0.0 < conf_level < 1.0:
        raise ValueError(f"conf_level: expected a probability in (0, 1), got {conf_level}")
    b = []
    for name in names:
        lo, hi = (float(x) for x in bounds[name])
        if not (math.isfinite(lo) and math.isfinite(hi)) or not lo < hi:
            raise ValueError(f"bounds[{name!r}]: ({lo}, {hi}) is empty: expected lo < hi, both finite")
        b.append([lo, hi])
    k = len(names)
    problem = {"num_vars": k, "names": names, "bounds": b}
    x = sample.sample(problem, n, calc_second_order=False, seed=seed)
    y = np.asarray(func(x), dtype=np.float64).reshape(-1)
    if y.shape[0] != x.shape[0]:
        raise ValueError(f"func: returned {y.shape[0]} outputs for {x.shape[0]} rows")
    per = k + 2
    blocks = y.reshape(n, per)
    ok = np.all(np.isfinite(blocks), axis=1)
    missing = int(np.count_nonzero(~np.isfinite(y)))
    used = int(np.count_nonzero(ok))
    if used < 2:
        raise ValueError(
            f"only {used} of {n} base samples have an output at every row ({missing} of {y.size} evaluations "
            "without one): narrow the bounds"
        )
    si = analyze.analyze(
        problem,
        blocks[ok].reshape(-1),
        calc_second_order=False,
        num_resamples=num_resamples,
        conf_level=conf_level,
        print_to_console=False,
        # the bootstrap's seed (SALib leaves a zero seed unseeded: the bootstrap
        # then differs from run to run)
        seed=int(seed) + 1,
    )
    return {
        "names": names,
        "S1": np.asarray(si["S1"]),
        "S1_conf": np.asarray(si["S1_conf"]),
        "ST": np.asarray(si["ST"]),
        "ST_conf": np.asarray(si["ST_conf"]),
        "n": n,
        "evaluations": int(y.size),
        "missing": missing,
        "dropped": n - used,
        "used": used,
        "conf_level": conf_level,
    }


def _bounds_si(gait: str, preset: str, body: str, bounds: Mapping[str, Tuple[Number, Number]]) -> Dict[str, Tuple[float, float]]:
    """Bounds in SI (angles may be strings with a deg/rad suffix), each checked
    against its parameter's declared range."""
    from . import _angle, gaits

    spec = next((g for g in gaits() if g["name"] == gait), None)
    if spec is None:
        raise ValueError(f"unknown gait `{gait}`; the gaits are: {', '.join(g['name'] for g in gaits())}")
    ranges = {p["name"]: (p["min"], p["max"], p["unit"]) for p in spec["parameters"]}
    if body == "planar":
        from . import _fishturn

        for p in _fishturn.body_parameters():
            ranges[p["name"]] = (p["min"], p["max"], p["unit"])
    out = {}
    for name, pair in bounds.items():
        if name not in ranges:
            raise ValueError(
                f"bounds: unknown parameter `{name}` for gait `{gait}` with the {body} body; "
                f"its parameters are: {', '.join(ranges)}"
            )
        try:
            lo, hi = pair
        except (TypeError, ValueError):
            raise ValueError(f"bounds[{name!r}]: expected (lo, hi)") from None
        lo, hi = _angle(lo), _angle(hi)
        mn, mx, unit = ranges[name]
        if not lo < hi:
            raise ValueError(f"bounds[{name!r}]: ({lo}, {hi}) is empty: expected lo < hi")
        if lo < mn or hi > mx:
            raise ValueError(f"bounds[{name!r}]: ({lo}, {hi}) {unit} is outside the range [{mn}, {mx}] {unit} of `{name}`")
        out[name] = (lo, hi)
    return out


def sensitivity(
    gait: str = "rigid",
    preset: str = "tan2010-sim",
    *,
    bounds: Mapping[str, Tuple[Number, Number]],
    output: str = "T1",
    n: int = 1024,
    seed: int = 0,
    conf_level: float = 0.95,
    body: str = "paper",
    body_preset: Optional[str] = None,
    duration: Optional[float] = None,
    mass: Optional[float] = None,
    inertia: Optional[float] = None,
    sideslip: Optional[Mapping[str, float]] = None,
    drag: str = "abs",
    client: Any = "serial",
    chunk: Optional[int] = None,
    threads: Optional[int] = None,
    periodic: bool = False,
    **params: Number,
) -> Dict[str, Any]:
    """Sobol' indices of one output of fishturn over the parameters in ``bounds``
    (name -> ``(lo, hi)``, SI units or angle strings such as ``"5deg"``; uniform and
    independent), the others at ``preset`` and ``params``.

    ``output`` is a steady-turn quantity of the turn the fish settles into
    (``"R"``, ``"|R|"``, ``"T1"``, ``"omega1"``, ``"v"``, and with ``body="planar"``
    ``"u"``, ``"beta"``, ``"speed"``), or a summary of a time-domain run of
    ``duration`` s (``"settling_time"``, ``"mean_omega1"``: the cycle-mean turn rate,
    ``"mean_v"``, ``"sim_R"``, ``"sim_T1"``, ``"mean_beta"``; the body's ``mass`` and
    ``inertia`` as for :func:`fishturn.simulate`). A sample without a turn the fish
    settles into (or whose run blows up, or never settles) has no output: it is
    counted in ``missing``, never silently dropped.

    ``periodic=True`` (with ``body="planar"``): the steady-turn output of the exact
    periodic turn the light body settles into (:func:`fishturn.evaluate`'s
    ``periodic=True``; ``"R"``, ``"|R|"``, ``"T1"``, ``"omega1"``, ``"v"``), a
    sample without one counted in ``missing``.

    ``client``: ``"serial"`` (default: this process, all cores), or anything
    :mod:`fishturn.campaign` takes (``None`` for a ``LocalCluster``, a scheduler
    address, a ``dask.distributed.Client``) to spread the evaluations over a Dask
    cluster in chunks of ``chunk`` rows; the indices are the same either way.

    Returns :func:`sobol`'s dict with ``output`` added.
    """
    if output not in STEADY_OUTPUTS + SIMULATE_OUTPUTS:
        raise ValueError(f"output: unknown `{output}`; expected one of {', '.join(STEADY_OUTPUTS + SIMULATE_OUTPUTS)}")
    if output in ("u", "beta", "speed") and body != "planar":
        raise ValueError(f"output={output!r}: the sway and drift angle need body=\"planar\"")
    if periodic:
        if body != "planar":
            raise ValueError("periodic=True: the exact periodic turn is the planar body's: give body=\"planar\"")
        if output not in PERIODIC_OUTPUTS:
            raise ValueError(f"output={output!r} with periodic=True: expected one of {', '.join(PERIODIC_OUTPUTS)}")
    b = _bounds_si(gait, preset, body, bounds)
    names = list(b)
    simulate = output in SIMULATE_OUTPUTS
    if simulate and duration is None:
        raise ValueError(f"output={output!r} is a time-domain summary: give duration= (s)")

    def func(x: np.ndarray) -> np.ndarray:
        samples = {name: x[:, k] for k, name in enumerate(names)}
        if client == "serial":
            from . import evaluate, simulate_many

            if simulate:
                cols = simulate_many(
                    gait, preset, samples=samples, duration=duration, mass=mass, inertia=inertia,
                    sideslip=sideslip, drag=drag, body=body, body_preset=body_preset, threads=threads, **params,
                )
            else:
                cols = evaluate(
                    gait, preset, samples=samples, body=body, body_preset=body_preset, threads=threads,
                    periodic=periodic, **params,
                )
        else:
            from . import campaign

            if simulate:
                frame = campaign.simulate(
                    gait, preset, samples=samples, duration=duration, mass=mass, inertia=inertia, sideslip=sideslip,
                    drag=drag, body=body, body_preset=body_preset, client=client, chunk=chunk or 256, **params,
                ).compute()
            else:
                frame = campaign.evaluate(
                    gait, preset, samples=samples, body=body, body_preset=body_preset, client=client,
                    chunk=chunk or 4096, periodic=periodic, **params,
                ).compute()
            cols = {c: frame[c].to_numpy() for c in frame.columns}
        return _output(cols, output, periodic)

    out = sobol(func, b, n, seed=seed, conf_level=conf_level)
    out["output"] = output
    out["periodic"] = periodic
    return out


def _output(cols: Mapping[str, np.ndarray], output: str, periodic: bool = False) -> np.ndarray:
    """One output column, NaN where a row has none."""
    if periodic:
        key = "R" if output == "|R|" else output
        y = np.array(cols[f"{key}_periodic"], dtype=np.float64)
        if output == "|R|":
            y = np.abs(y)
        y[~np.asarray(cols["periodic_found"], dtype=bool)] = np.nan
        return y
    if output in SIMULATE_OUTPUTS:
        key = {"sim_R": "R", "sim_T1": "T1", "mean_beta": "beta"}.get(output, output)
        y = np.asarray(cols[key], dtype=np.float64).copy()
        y[np.asarray(cols["blew_up"], dtype=bool)] = np.nan
        return y
    y = np.array(np.abs(cols["R"]) if output == "|R|" else cols[output], dtype=np.float64)
    y[~np.asarray(cols["found"], dtype=bool)] = np.nan
    return y
