import os
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

Number = Union[float, int, str]

DEFAULT_TOLERANCE: float
MAX_BEAT_RATIO: float

def gaits() -> List[Dict[str, Any]]: ...
def coefficients(gait: str = "rigid", preset: str = "tan2010-sim", **params: Number) -> Tuple[np.ndarray, np.ndarray]: ...
def steady_turns(gait: str = "rigid", preset: str = "tan2010-sim", **params: Number) -> Dict[str, Any]: ...
def sweep(
    gait: str = "rigid", preset: str = "tan2010-sim", *, vary: Mapping[str, Sequence[float]], **params: Number
) -> Dict[str, np.ndarray]: ...
def simulate(
    gait: str = "rigid",
    preset: str = "tan2010-sim",
    *,
    mass: float,
    inertia: float,
    initial: Union[None, int, Mapping[str, float]] = None,
    duration: Optional[float] = None,
    sample: Optional[float] = None,
    drag: str = "abs",
    tolerance: Optional[float] = None,
    **params: Number,
) -> Dict[str, Any]: ...
def fit(
    data: Union[str, os.PathLike],
    free: Union[str, Sequence[str]],
    gait: str = "rigid",
    preset: str = "tan2010-sim",
    *,
    starts: int = 8,
    **params: Number,
) -> Dict[str, Any]: ...
def track(
    t: Sequence[float],
    x: Sequence[float],
    y: Sequence[float],
    heading: Optional[Sequence[float]] = None,
    *,
    skip: float = 0.0,
    loss: str = "linear",
) -> Dict[str, Any]: ...
def design(
    gait: str = "rigid",
    preset: str = "tan2010-sim",
    *,
    target: Mapping[str, float],
    free: Union[str, Sequence[str], Mapping[str, Tuple[float, float]]],
    points: int = 801,
    **params: Number,
) -> Dict[str, Any]: ...
