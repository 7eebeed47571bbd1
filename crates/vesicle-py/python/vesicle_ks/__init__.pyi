"""Type stubs of vesicle_ks (the native module vesicle_ks._vesicle_ks)."""

import os
from typing import Any, Dict, Iterable, List, Literal, Mapping, Optional, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

SceneLike = Union["Scene", Mapping[str, Any], str, "os.PathLike[str]"]

class IntegrationError(RuntimeError):
    """A numerical failure of an integrator (the CLI's exit code 1)."""

    t: Optional[float]
    state: Optional[Tuple[float, ...]]
    kind: str
    reason: Optional[str]
    index: Optional[int]

class WorkLimitError(ValueError):
    """The estimated work of a call exceeds its max_work bound (the CLI's exit code 2)."""

    estimate: float
    limit: float

class AccuracyWarning(UserWarning):
    """A run's estimated global error exceeds the documented fraction, or its check failed."""

class Scene:
    """A validated scene (the README's JSON schema); immutable, hashable, picklable."""

    def __init__(self, spec: SceneLike) -> None: ...
    @staticmethod
    def from_json(text: str) -> "Scene": ...
    @staticmethod
    def from_file(path: Union[str, "os.PathLike[str]"]) -> "Scene": ...
    def to_dict(self) -> Dict[str, Any]: ...
    def to_json(self) -> str: ...
    def run(self, max_work: Optional[float] = None, accuracy: bool = True) -> "Trajectory": ...
    @property
    def name(self) -> Optional[str]: ...
    @property
    def times(self) -> npt.NDArray[np.float64]: ...
    @property
    def model(self) -> Dict[str, Any]: ...
    def __eq__(self, other: object) -> bool: ...
    def __hash__(self) -> int: ...
    def __reduce__(self) -> Tuple[Any, Tuple[str]]: ...

class Trajectory:
    """The result of running a scene: read-only numpy arrays, stats, the scene; picklable."""

    def __init__(
        self,
        t: npt.ArrayLike,
        alpha: npt.ArrayLike,
        theta: npt.ArrayLike,
        strobe_n: npt.ArrayLike,
        strobe_t: npt.ArrayLike,
        strobe_alpha: npt.ArrayLike,
        strobe_theta: npt.ArrayLike,
        stats: Dict[str, Any],
        scene: Scene,
        accuracy: Optional[Dict[str, Any]] = None,
        warnings: Optional[Iterable[str]] = None,
    ) -> None: ...
    @property
    def t(self) -> npt.NDArray[np.float64]: ...
    @property
    def alpha(self) -> npt.NDArray[np.float64]: ...
    @property
    def theta(self) -> npt.NDArray[np.float64]: ...
    @property
    def strobe_n(self) -> npt.NDArray[np.uint64]: ...
    @property
    def strobe_t(self) -> npt.NDArray[np.float64]: ...
    @property
    def strobe_alpha(self) -> npt.NDArray[np.float64]: ...
    @property
    def strobe_theta(self) -> npt.NDArray[np.float64]: ...
    @property
    def stats(self) -> Dict[str, Any]: ...
    @property
    def scene(self) -> Scene: ...
    @property
    def model(self) -> Dict[str, Any]: ...
    @property
    def accuracy(self) -> Optional[Dict[str, Any]]: ...
    @property
    def warnings(self) -> Tuple[str, ...]: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def __len__(self) -> int: ...
    def __reduce__(self) -> Tuple[Any, Tuple[Any, ...]]: ...

def run(scene: SceneLike, max_work: Optional[float] = None, accuracy: bool = True) -> Trajectory:
    """Integrate one scene, exactly as `vesicle run SCENE` does, with its error estimate."""

@overload
def run_many(
    scenes: Iterable[SceneLike],
    threads: Optional[int] = None,
    errors: Literal["raise"] = "raise",
    max_work: Optional[float] = None,
    accuracy: bool = True,
) -> List[Trajectory]: ...
@overload
def run_many(
    scenes: Iterable[SceneLike],
    threads: Optional[int] = None,
    *,
    errors: Literal["return"],
    max_work: Optional[float] = None,
    accuracy: bool = True,
) -> List[Union[Trajectory, IntegrationError]]: ...
def steady(
    eta: float, shear: float, v_star: float = 0.9, max_work: Optional[float] = None
) -> Dict[str, Any]:
    """Steady-shear phase (TT/TB/SW) and TT fixed point: the `vesicle steady` document."""

def geometry(v_star: float, alpha: Optional[float] = None) -> Dict[str, Any]:
    """Ellipsoid geometry of the shape family: the `vesicle geometry` document."""

def attractors(
    scene: SceneLike,
    initial_thetas: int = 64,
    initial_alpha: Optional[float] = None,
    periods: int = 4000,
    max_work: Optional[float] = None,
) -> Dict[str, Any]:
    """Attractors of the stroboscopic map and their basins: the `vesicle attractors` document."""

def strobe_fixed_points(
    scene: SceneLike, seeds: int = 48, max_work: Optional[float] = None
) -> Dict[str, Any]:
    """Fixed points of the stroboscopic map: the `vesicle strobe-fixed-points` document."""

def rotation_number(
    scene: SceneLike,
    transient_periods: int = 200,
    periods: int = 1000,
    max_work: Optional[float] = None,
) -> Dict[str, Any]:
    """Pi-rotations of theta per shear period: the `vesicle rotation-number` document."""

def fold(
    eta: float, amplitude: float, precision: float = 1e-5, max_work: Optional[float] = None
) -> Dict[str, Any]:
    """Where the second cycle stops being an attractor: the `vesicle fold` document."""

def distribution(
    scene: SceneLike,
    method: Literal["fokker-planck", "ensemble"] = "fokker-planck",
    periods: int = 10,
    phase: float = 0.0,
    bins: int = 100,
    max_work: Optional[float] = None,
) -> Dict[str, Any]:
    """Angular distribution of a noisy fixed-shape scene: the `vesicle distribution` document."""

def sweep(
    spec: Union[Mapping[str, Any], str, "os.PathLike[str]"],
    out: Union[str, "os.PathLike[str]"],
    client: Optional[Any] = None,
    threads: Optional[int] = None,
) -> Dict[str, Any]:
    """Run a sweep spec into Parquet shards in `out` (locally, or one Dask task per shard)."""
