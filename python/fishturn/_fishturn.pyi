# Stubs of the compiled module; the public, documented API is `fishturn/__init__.py`
# (typed inline, see py.typed), which wraps these.
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

DEFAULT_TOLERANCE: float
MAX_BEAT_RATIO: float
PERIODIC_ACCURACY: float

# (mass, inertia, drag, accuracy) of the periodic turns
_Periodic = Tuple[Optional[float], Optional[float], Optional[str], float]

def gaits() -> List[Dict[str, Any]]: ...
def bodies() -> List[Dict[str, Any]]: ...
def body_parameters() -> List[Dict[str, Any]]: ...
def coefficients(gait: str, preset: str, params: Optional[Mapping[str, Any]] = None) -> Tuple[np.ndarray, np.ndarray]: ...
def fin(
    preset: str,
    params: Optional[Mapping[str, Any]] = None,
    modes: Optional[int] = None,
    arc_nodes: Optional[int] = None,
    time_nodes: Optional[int] = None,
    vary: Optional[Tuple[str, List[float]]] = None,
) -> Any: ...
def steady_turns(
    gait: str,
    preset: str,
    body: str,
    body_preset: Optional[str],
    params: Optional[Mapping[str, Any]] = None,
    uncertainty: Optional[Tuple[str, str]] = None,
    probability: Sequence[str] = ...,
    periodic: Optional[_Periodic] = None,
) -> Dict[str, Any]: ...
def sweep(
    gait: str,
    preset: str,
    vary: Mapping[str, np.ndarray],
    body: str,
    body_preset: Optional[str],
    params: Optional[Mapping[str, Any]] = None,
    uncertainty: Optional[Tuple[str, str]] = None,
    periodic: Optional[_Periodic] = None,
) -> Dict[str, Any]: ...
def simulate(
    gait: str,
    preset: str,
    mass: Optional[float],
    inertia: Optional[float],
    v0: float,
    omega1_0: float,
    u0: float,
    root: Optional[int],
    duration: Optional[float],
    sample: Optional[float],
    drag: str,
    tolerance: Optional[float],
    sideslip: Optional[Tuple[float, float]],
    body: str,
    body_preset: Optional[str],
    params: Optional[Mapping[str, Any]] = None,
    schedule_path: Optional[str] = None,
    schedule_columns: Optional[List[Tuple[str, List[str]]]] = None,
    anchored_fin: bool = False,
    fin_steps: Optional[int] = None,
    fin_loads: Optional[str] = None,
) -> Dict[str, Any]: ...
def follow(
    gait: str,
    preset: str,
    mass: Optional[float],
    inertia: Optional[float],
    task: Tuple[str, List[float]],
    actuate: str,
    limits: Optional[Tuple[float, float]],
    feedforward: bool,
    gains: Optional[Tuple[Optional[float], Optional[float], Optional[float]]],
    map_params: Optional[Mapping[str, Any]],
    lookahead: Optional[float],
    acceptance: Optional[float],
    band: float,
    initial: Tuple[Optional[float], float, float],
    duration: Optional[float],
    sample: Optional[float],
    drag: str,
    tolerance: Optional[float],
    sideslip: Optional[Tuple[float, float]],
    body: str,
    body_preset: Optional[str],
    params: Optional[Mapping[str, Any]] = None,
    speed: Optional[float] = None,
    frequency_limits: Optional[Tuple[float, float]] = None,
    map_model: Optional[str] = None,
    anchored_fin: bool = False,
    fin_steps: Optional[int] = None,
    fin_loads: Optional[str] = None,
) -> Dict[str, Any]: ...
def fit(
    gait: str,
    preset: str,
    data: str,
    free: Sequence[str],
    starts: int,
    body: str,
    body_preset: Optional[str],
    params: Optional[Mapping[str, Any]] = None,
    periodic: Optional[_Periodic] = None,
) -> Dict[str, Any]: ...
def fit_columns(
    gait: str,
    preset: str,
    columns: Sequence[Tuple[str, Sequence[str]]],
    free: Sequence[str],
    starts: int,
    body: str,
    body_preset: Optional[str],
    params: Optional[Mapping[str, Any]] = None,
    periodic: Optional[_Periodic] = None,
) -> Dict[str, Any]: ...
def track(
    t: Sequence[float],
    x: Sequence[float],
    y: Sequence[float],
    heading: Optional[Sequence[float]],
    skip: float,
    loss: str,
    heading_zero: str = "y",
) -> Dict[str, Any]: ...
def design(
    gait: str,
    preset: str,
    targets: Sequence[Tuple[str, float]],
    free: Sequence[Tuple[str, Optional[float], Optional[float]]],
    points: int,
    body: str,
    body_preset: Optional[str],
    params: Optional[Mapping[str, Any]] = None,
    uncertainty: Optional[Tuple[str, str]] = None,
    tolerance: str = "5%",
    periodic: Optional[_Periodic] = None,
    limits: Sequence[Tuple[str, float]] = ...,
    minimise: Optional[str] = None,
) -> Dict[str, Any]: ...
def evaluate(
    gait: str,
    preset: str,
    body: str,
    body_preset: Optional[str],
    columns: Sequence[str],
    values: np.ndarray,
    params: Optional[Mapping[str, Any]] = None,
    threads: Optional[int] = None,
    periodic: bool = False,
) -> Dict[str, np.ndarray]: ...
def simulate_many(
    gait: str,
    preset: str,
    body: str,
    body_preset: Optional[str],
    columns: Sequence[str],
    values: np.ndarray,
    mass: Optional[float],
    inertia: Optional[float],
    initial: Tuple[float, float],
    duration: float,
    drag: str,
    tolerance: Optional[float],
    sideslip: Optional[Tuple[float, float]],
    params: Optional[Mapping[str, Any]] = None,
    threads: Optional[int] = None,
) -> Dict[str, np.ndarray]: ...
def bind_calibration(
    gait: str, preset: str, body: str, body_preset: Optional[str], text: str, source: str
) -> Dict[str, Any]: ...
