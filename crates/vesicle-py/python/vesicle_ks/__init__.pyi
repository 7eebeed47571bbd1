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

class Scene:
    """A validated scene (the README's JSON schema); immutable, hashable, picklable."""

    def __init__(self, spec: SceneLike) -> None: ...
    @staticmethod
    def from_json(text: str) -> "Scene": ...
    @staticmethod
    def from_file(path: Union[str, "os.PathLike[str]"]) -> "Scene": ...
    def to_dict(self) -> Dict[str, Any]: ...
    def to_json(self) -> str: ...
    def run(self) -> "Trajectory": ...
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
    def to_dict(self) -> Dict[str, Any]: ...
    def __len__(self) -> int: ...
    def __reduce__(self) -> Tuple[Any, Tuple[Any, ...]]: ...

def run(scene: SceneLike) -> Trajectory:
    """Integrate one scene, exactly as `vesicle run SCENE` does; releases the GIL."""

@overload
def run_many(
    scenes: Iterable[SceneLike], threads: Optional[int] = None, errors: Literal["raise"] = "raise"
) -> List[Trajectory]: ...
@overload
def run_many(
    scenes: Iterable[SceneLike], threads: Optional[int] = None, *, errors: Literal["return"]
) -> List[Union[Trajectory, IntegrationError]]: ...
def steady(eta: float, shear: float, v_star: float = 0.9) -> Dict[str, Any]:
    """Steady-shear phase (TT/TB/SW) and TT fixed point: the `vesicle steady` document."""

def geometry(v_star: float, alpha: Optional[float] = None) -> Dict[str, Any]:
    """Ellipsoid geometry of the shape family: the `vesicle geometry` document."""
