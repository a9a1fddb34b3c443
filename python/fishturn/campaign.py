"""Campaigns that outgrow one process: fishturn's evaluations mapped over a
``dask.distributed`` cluster in partitions of gait points or runs, returned as a
Dask DataFrame and optionally written as partitioned Parquet (resumable).

>>> from fishturn import campaign
>>> df = campaign.sweep("rigid", "tan2010-exp", grid={"theta_b": np.radians(np.arange(5, 41)), "f": [1, 2, 3]})
>>> df.compute()                                                  # doctest: +SKIP

Every function takes ``client``:

* ``None`` (the default): a ``LocalCluster`` of one single-threaded worker
  process per core, started for the call and closed after it;
* a scheduler address (``"tcp://10.0.0.5:8786"``), or a
  ``dask.distributed.Client`` of any cluster — on SLURM, PBS or LSF through
  ``dask-jobqueue`` (``SLURMCluster``), on Kubernetes through ``dask-kubernetes``;
  the workers need ``fishturn`` installed;
* ``"serial"``: this process, no Dask scheduler (the reference the distributed
  runs are identical to).

Work is split into partitions of ``chunk`` rows, one task each. A partition's
result depends only on its rows (and, for Monte Carlo, on each run's own seed
``(seed, run)``), so the result is **identical** — bit for bit — whatever the
number of workers or partitions, and a task that Dask re-runs after a worker dies
gives the same partition again. With ``path`` each partition is written to
``path/part-NNNNN.parquet`` (atomically: a temporary file renamed), with a
``manifest.json`` describing the campaign; calling again with the same ``path``
computes only the partitions that are missing (a different campaign there is
refused). ``progress=True`` shows Dask's progress bar; the cluster's dashboard
(``client.dashboard_link``) shows the tasks.

Needs the extras: ``pip install 'fishturn[campaign]'`` (dask[distributed],
pyarrow, pandas, SALib). Worked example and measured speed: ``docs/campaigns.md``.
"""

from __future__ import annotations

import hashlib
import json
import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _calibration, _fishturn, _run_options, _sample_matrix, _simulate_many

__all__ = ["evaluate", "simulate", "sweep", "monte_carlo"]

Number = Union[float, int, str]


def _deps():
    try:
        import dask
        import dask.dataframe as dd
        import pandas as pd
    except ImportError:  # pragma: no cover - the extras' message
        raise ImportError("fishturn.campaign needs dask and pandas: pip install 'fishturn[campaign]'") from None
    return dask, dd, pd


# --- one partition: a pure function of its task -----------------------------------


def _ranges(gait: str, body: str) -> Dict[str, Tuple[float, float]]:
    spec = next((g for g in _fishturn.gaits() if g["name"] == gait), None)
    if spec is None:
        raise ValueError(f"unknown gait `{gait}`")
    r = {p["name"]: (p["min"], p["max"]) for p in spec["parameters"]}
    if body == "planar":
        r.update({p["name"]: (p["min"], p["max"]) for p in _fishturn.body_parameters()})
    return r


def _inside(task: Dict[str, Any], rows: np.ndarray) -> np.ndarray:
    """Whether each value of ``rows`` (``rows × names``) is within its parameter's declared range."""
    ranges = _ranges(task["gait"], task["body"])
    lo = np.array([ranges[n][0] for n in task["names"]])
    hi = np.array([ranges[n][1] for n in task["names"]])
    return (rows >= lo) & (rows <= hi)


def _normal_rows(names: Sequence[str], mean: np.ndarray, factor: np.ndarray, seed: int, start: int, stop: int) -> np.ndarray:
    """The parameter rows of Monte Carlo runs ``start..stop``: run ``i`` draws its
    standard normals from its own generator, seeded by ``(seed, i)``."""
    k = len(names)
    out = np.empty((stop - start, k))
    for j, run in enumerate(range(start, stop)):
        z = np.random.default_rng([int(seed), int(run)]).standard_normal(k)
        out[j] = mean + factor @ z
    return out


def _partition(task: Dict[str, Any], start: int, stop: int, rows: Optional[np.ndarray]):
    """Evaluate rows ``start..stop`` of a campaign: a pandas DataFrame with ``run``,
    the sampled parameters and the outputs."""
    _, _, pd = _deps()
    names: List[str] = task["names"]
    if rows is None:  # Monte Carlo: the rows from each run's seed
        rows = _normal_rows(names, np.asarray(task["mean"]), np.asarray(task["factor"]), task["seed"], start, stop)
    rows = np.ascontiguousarray(rows, dtype=np.float64).reshape(stop - start, len(names))
    # rows outside a parameter's declared range (a Monte Carlo draw in a tail) are
    # kept, flagged and not evaluated
    inside = np.ones(stop - start, dtype=bool)
    if task["flag_range"]:
        inside = _inside(task, rows).all(axis=1)
    good = np.ascontiguousarray(rows[inside])
    args = (task["gait"], task["preset"], task["body"], task["body_preset"], names, good)
    if task["kind"] == "simulate":
        cols = _simulate_many(*args, task["options"], task["params"], task["threads"])
    else:
        cols = _fishturn.evaluate(*args, task["params"], task["threads"], task.get("periodic", False))
    frame: Dict[str, Any] = {"run": np.arange(start, stop, dtype=np.int64)}
    for k, name in enumerate(names):
        frame[name] = rows[:, k]
    if task["flag_range"]:
        frame["in_range"] = inside
    for key, col in cols.items():
        col = np.asarray(col)
        full = np.full(stop - start, np.nan) if col.dtype.kind == "f" else np.zeros(stop - start, dtype=col.dtype)
        full[inside] = col
        frame[key] = full
    return pd.DataFrame(frame, index=pd.RangeIndex(start, stop))


def _by_run(part):
    """A partition indexed by its runs (as :func:`_partition` makes it; Parquet
    files are written without the index)."""
    import pandas as pd

    return part.set_index(pd.Index(part["run"].to_numpy(), dtype="int64"))


def _write(df, path: str) -> int:
    """Write a partition atomically (a temporary file renamed over the name)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    tmp = f"{path}.tmp-{os.getpid()}-{os.urandom(4).hex()}"
    pq.write_table(pa.Table.from_pandas(df, preserve_index=False), tmp)
    os.replace(tmp, path)
    return len(df)


def _run_and_write(task: Dict[str, Any], start: int, stop: int, rows: Optional[np.ndarray], path: str) -> int:
    return _write(_partition(task, start, stop, rows), path)


# --- the map -----------------------------------------------------------------------


def _resolve(client: Any):
    """``(client, owned)``: ``None`` for serial."""
    if isinstance(client, str) and client == "serial":
        return None, False
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover
        raise ImportError("fishturn.campaign needs dask.distributed: pip install 'fishturn[campaign]'") from None
    if client is None:
        cluster = LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1, processes=True)
        return Client(cluster), True
    if isinstance(client, str):
        return Client(client), True
    if not hasattr(client, "map"):
        raise ValueError(f"client: expected None, \"serial\", a scheduler address or a dask.distributed.Client, not {type(client).__name__}")
    return client, False


def _manifest(task: Dict[str, Any], n: int, chunk: int, digest: str) -> Dict[str, Any]:
    keep = {k: v for k, v in task.items() if k != "threads"}
    return {"fishturn_campaign": 1, "task": keep, "rows": n, "chunk": chunk, "samples_sha256": digest}


def _run(task: Dict[str, Any], n: int, rows: Optional[np.ndarray], *, client: Any, chunk: int, path: Optional[str], progress: bool):
    dask, dd, pd = _deps()
    if not isinstance(chunk, (int, np.integer)) or chunk < 1:
        raise ValueError(f"chunk: expected a positive number of rows per partition, got {chunk!r}")
    if n < 1:
        raise ValueError("samples: no rows")
    bounds = [(s, min(s + int(chunk), n)) for s in range(0, n, int(chunk))]
    digest = hashlib.sha256(b"" if rows is None else np.ascontiguousarray(rows).tobytes()).hexdigest()
    files: List[str] = []
    todo = list(range(len(bounds)))
    if path is not None:
        path = os.fspath(path)
        os.makedirs(path, exist_ok=True)
        man = _manifest(task, n, int(chunk), digest)
        mpath = os.path.join(path, "manifest.json")
        text = json.dumps(man, sort_keys=True, allow_nan=True)
        if os.path.exists(mpath):
            with open(mpath) as f:
                old = json.load(f)
            if json.dumps(old, sort_keys=True, allow_nan=True) != text:
                diff = sorted(k for k in set(old) | set(man) if old.get(k) != man.get(k))
                raise ValueError(f"path: {path} holds another campaign (its manifest.json differs in {', '.join(diff)})")
        else:
            with open(mpath + ".tmp", "w") as f:
                f.write(text)
            os.replace(mpath + ".tmp", mpath)
        files = [os.path.join(path, f"part-{i:05d}.parquet") for i in range(len(bounds))]
        _clean(path)
        todo = [i for i in todo if not os.path.exists(files[i])]
    piece = lambda i: None if rows is None else rows[bounds[i][0] : bounds[i][1]]
    meta = _partition(task, 0, 0, None if rows is None else rows[:0])
    cl, owned = _resolve(client)
    try:
        if cl is None:
            serial = dict(task)
            parts = []
            for i in range(len(bounds)):
                if path is not None:
                    if i in todo:
                        _run_and_write(serial, *bounds[i], piece(i), files[i])
                else:
                    parts.append(_partition(serial, *bounds[i], piece(i)))
        else:
            dtask = dict(task)
            if dtask["threads"] is None:
                dtask["threads"] = 1  # one single-threaded task per worker thread
            tag = hashlib.sha256((digest + json.dumps(_manifest(task, n, int(chunk), digest), sort_keys=True)).encode()).hexdigest()[:12]
            keys = [f"fishturn-{task['kind']}-{tag}-{i:05d}" for i in (todo if path is not None else range(len(bounds)))]
            if path is not None:
                futures = [
                    cl.submit(_run_and_write, dtask, *bounds[i], piece(i), files[i], key=k, retries=2, pure=False)
                    for i, k in zip(todo, keys)
                ]
            else:
                futures = [
                    cl.submit(_partition, dtask, *bounds[i], piece(i), key=k, retries=2, pure=False)
                    for i, k in zip(range(len(bounds)), keys)
                ]
            if progress:
                from dask.distributed import progress as bar

                bar(futures)
            if path is not None:
                cl.gather(futures)
                parts = []
            elif owned:
                parts = cl.gather(futures)
            else:
                return dd.from_delayed(futures, meta=meta, verify_meta=False)
    finally:
        if owned and cl is not None:
            cluster = getattr(cl, "cluster", None)
            cl.close()
            if cluster is not None:
                cluster.close()
    if path is not None:
        # every partition is written: what a killed worker left half-written goes
        _clean(path)
        return dd.read_parquet(files).map_partitions(_by_run, meta=meta)
    return dd.from_delayed([dask.delayed(p) for p in parts], meta=meta, verify_meta=False)


def _clean(path: str) -> None:
    """Remove temporary files: a worker killed while writing leaves its own, never
    a partition (partitions appear only by the rename)."""
    for name in os.listdir(path):
        if ".parquet.tmp-" in name:
            try:
                os.remove(os.path.join(path, name))
            except FileNotFoundError:
                pass


def _task(kind: str, gait: str, preset: str, body: str, body_preset: Optional[str], names: Sequence[str], params: Mapping[str, Any], threads: Optional[int], **extra: Any) -> Dict[str, Any]:
    # the parameters as the Rust side takes them (numbers or strings), JSON-clean for the manifest
    clean = {str(k): (v if isinstance(v, str) else float(v)) for k, v in params.items()}
    return {"kind": kind, "gait": gait, "preset": preset, "body": body, "body_preset": body_preset,
            "names": list(names), "params": clean, "threads": threads, "flag_range": False, **extra}


def _check_first(task: Dict[str, Any], rows: np.ndarray) -> None:
    """Every row checked against the parameters' ranges before any work, in this
    process (a ``ValueError`` naming the row and the parameter)."""
    ranges = _ranges(task["gait"], task["body"])
    for name in task["names"]:
        if name not in ranges:
            raise ValueError(f"samples: unknown parameter `{name}` for gait `{task['gait']}` ({', '.join(ranges)})")
    bad = np.argwhere(~_inside(task, rows))
    if bad.size:
        r, k = bad[0]
        lo, hi = ranges[task["names"][k]]
        raise ValueError(f"samples: row {r}: `{task['names'][k]}` = {rows[r, k]} is outside its range [{lo}, {hi}]")
    if task["kind"] == "steady":
        # the fixed parameters, on the first row
        _partition(dict(task, threads=1), 0, 1, rows[:1])


def evaluate(
    gait: str = "rigid",
    preset: str = "tan2010-sim",
    *,
    samples: Any,
    body: str = "paper",
    body_preset: Optional[str] = None,
    client: Any = None,
    chunk: int = 4096,
    path: Optional[Union[str, "os.PathLike[str]"]] = None,
    progress: bool = False,
    threads: Optional[int] = None,
    periodic: bool = False,
    **params: Number,
):
    """:func:`fishturn.evaluate` over a cluster: the turn a fish settles into at
    every row of ``samples`` (a dict of equal-length arrays or a DataFrame). A Dask
    DataFrame with ``run`` (the row), the sampled parameters and ``found``,
    ``settling``, ``certified``, ``omega1``, ``v``, ``R``, ``T1``, ``u``, ``beta``,
    ``speed``; with ``periodic=True`` (planar body) also the exact periodic turn's
    ``periodic_found``, ``omega1_periodic``, ``v_periodic``, ``R_periodic``,
    ``T1_periodic``."""
    names, rows = _sample_matrix(samples)
    if periodic and body != "planar":
        raise ValueError('periodic=True: the planar body only (body="planar")')
    task = _task("steady", gait, preset, body, body_preset, names, params, threads, periodic=bool(periodic))
    _check_first(task, rows)
    return _run(task, rows.shape[0], rows, client=client, chunk=chunk, path=path, progress=progress)


def sweep(
    gait: str = "rigid",
    preset: str = "tan2010-sim",
    *,
    grid: Mapping[str, Sequence[Number]],
    **kwargs: Any,
):
    """:func:`evaluate` on the full grid of ``grid``'s arrays (name -> values; the
    first varies slowest). The settling turn at each point — every root, tracked
    into branches, is :func:`fishturn.sweep`'s, on one machine."""
    from . import _angle

    names = list(grid)
    if not names:
        raise ValueError("grid: no parameters")
    axes = [np.array([_angle(x) for x in grid[k]], dtype=np.float64) for k in names]
    for k, a in zip(names, axes):
        if a.ndim != 1 or a.size == 0:
            raise ValueError(f"grid[{k!r}]: expected a non-empty one-dimensional sequence")
    mesh = np.meshgrid(*axes, indexing="ij")
    return evaluate(gait, preset, samples={k: m.reshape(-1) for k, m in zip(names, mesh)}, **kwargs)


def simulate(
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
    client: Any = None,
    chunk: int = 256,
    path: Optional[Union[str, "os.PathLike[str]"]] = None,
    progress: bool = False,
    threads: Optional[int] = None,
    **params: Number,
):
    """:func:`fishturn.simulate_many` over a cluster: a time-domain run of
    ``duration`` s from every row of ``samples``. A Dask DataFrame with ``run``, the
    sampled parameters and ``blew_up``, ``settled``, ``mean_omega1``, ``mean_v``,
    ``R``, ``T1``, ``beta``, ``settling_time``."""
    names, rows = _sample_matrix(samples)
    task = _task("simulate", gait, preset, body, body_preset, names, params, threads,
                 options=_run_options(duration, mass, inertia, initial, drag, tolerance, sideslip))
    _check_first(task, rows)
    # the options and fixed parameters, checked on one short run before any work
    short = dict(task, threads=1, options=dict(task["options"], duration=min(float(duration), 1.0)))
    _partition(short, 0, 1, rows[:1])
    return _run(task, rows.shape[0], rows, client=client, chunk=chunk, path=path, progress=progress)


def monte_carlo(
    gait: str = "rigid",
    preset: str = "tan2010-sim",
    *,
    fit: Any,
    n: int,
    seed: int = 0,
    duration: Optional[float] = None,
    mass: Optional[float] = None,
    inertia: Optional[float] = None,
    initial: Optional[Mapping[str, float]] = None,
    drag: str = "abs",
    tolerance: Optional[float] = None,
    sideslip: Optional[Mapping[str, float]] = None,
    body: str = "paper",
    body_preset: Optional[str] = None,
    client: Any = None,
    chunk: Optional[int] = None,
    path: Optional[Union[str, "os.PathLike[str]"]] = None,
    progress: bool = False,
    threads: Optional[int] = None,
    **params: Number,
):
    """Monte Carlo over a calibration: ``n`` runs, each with the fitted parameters
    drawn from the normal distribution of ``fit``'s estimates and covariance (the
    dict :func:`fishturn.fit` returns, or a ``fit --json`` file; for this gait, body
    and preset), run ``i`` from its own generator seeded by ``(seed, i)``. Without
    ``duration`` each run is the steady turn (:func:`evaluate`'s columns); with it a
    time-domain run (:func:`simulate`'s). A draw outside a parameter's declared
    range is kept with ``in_range = False`` and no outputs."""
    text, source = _calibration(fit)
    c = _fishturn.bind_calibration(gait, preset, body, body_preset, text, source)
    names = list(c["names"])
    for k in names:
        if k in params:
            raise ValueError(f"{k}: `{k}` is estimated in {source}; it is drawn from the fit")
    if not (isinstance(n, (int, np.integer)) and n >= 1):
        raise ValueError(f"n: expected a positive number of runs, got {n!r}")
    cov = np.asarray(c["covariance"], dtype=np.float64)
    w, v = np.linalg.eigh(cov)
    factor = v * np.sqrt(np.clip(w, 0.0, None))  # factor @ factor.T == cov (positive semi-definite)
    extra: Dict[str, Any] = {"mean": list(map(float, c["estimates"])), "factor": factor.tolist(), "seed": int(seed)}
    if duration is not None:
        extra["options"] = _run_options(duration, mass, inertia, initial, drag, tolerance, sideslip)
    task = _task("simulate" if duration is not None else "steady", gait, preset, body, body_preset, names, params, threads, **extra)
    task["flag_range"] = True
    # the fixed parameters and options, checked on the estimates before any work
    est = np.asarray([c["estimates"]], dtype=np.float64)
    check = dict(task, threads=1, flag_range=False, mean=None)
    if duration is not None:
        check["options"] = dict(task["options"], duration=min(float(duration), 1.0))
    _partition(check, 0, 1, est)
    size = chunk if chunk is not None else (256 if duration is not None else 4096)
    return _run(task, int(n), None, client=client, chunk=size, path=path, progress=progress)
