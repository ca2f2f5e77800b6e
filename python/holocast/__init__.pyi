# Type stubs of the holocast module (its C++ part, _holocast, has no annotations of its own).
from os import PathLike
from types import TracebackType
from typing import Any, Iterator, Literal, Sequence, overload

import numpy as np
import numpy.typing as npt

__version__: str

# SI floats (metres, radians, seconds), or the CLI's texts with their unit ("635nm", "0.01deg").
Length = float | str
Angle = float | str
Duration = float | str
Matrix4 = npt.ArrayLike
Backend = Literal["auto", "vulkan", "fast-cpu", "cpu"]
Quality = Literal["full", "balanced", "interactive", "preview"]

class Scene:
    @staticmethod
    def load(path: str | PathLike[str], fit: Length | None = None, camera: str | None = None) -> Scene: ...
    @property
    def path(self) -> str: ...
    @property
    def fit(self) -> float | None: ...
    @property
    def camera(self) -> str | None: ...
    @property
    def time(self) -> float: ...
    @property
    def animation(self) -> str | None: ...
    @property
    def loop(self) -> bool: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def nodes(self) -> list[dict[str, Any]]: ...
    @property
    def animations(self) -> list[dict[str, Any]]: ...
    def bounds(
        self, pitch: Length | None = None, wavelength: Length | None = None
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]] | tuple[None, None]: ...
    def pose(self, t: float, animation: int | str | Sequence[int | str] | None = None, loop: bool = False) -> Scene: ...
    def set_node_offset(self, node: int | str, offset: tuple[float, float, float] | Matrix4) -> None: ...
    def node_offset(self, node: int | str) -> npt.NDArray[np.float64]: ...
    def clear_node_offsets(self) -> None: ...

@overload
def render(
    scene: Scene,
    size: tuple[int, int] | str | None = None,
    pitch: Length | None = None,
    wavelength: Length = 635e-9,
    theta_step: Angle = ...,
    quality: Quality = "interactive",
    stride: int | None = None,
    offset: tuple[int, int] | str = (0, 0),
    seed: int = 1,
    phase_field: Literal["lattice", "zero"] = "lattice",
    backend: Backend = "auto",
    device: int | str | None = None,
    *,
    slm: str | None = None,
    source: Literal["hit", "cell", "auto"] = "auto",
    phase_cell: Length = "auto",
    ka: float = 0.2,
    kd: float = 0.8,
    kernel: Literal["auto", "per-ray", "coherent", "plain"] = "auto",
    force: bool = False,
    progress: bool = False,
    full_output: Literal[False] = False,
) -> npt.NDArray[np.complex64]: ...
@overload
def render(
    scene: Scene,
    size: tuple[int, int] | str | None = None,
    pitch: Length | None = None,
    wavelength: Length = 635e-9,
    theta_step: Angle = ...,
    quality: Quality = "interactive",
    stride: int | None = None,
    offset: tuple[int, int] | str = (0, 0),
    seed: int = 1,
    phase_field: Literal["lattice", "zero"] = "lattice",
    backend: Backend = "auto",
    device: int | str | None = None,
    *,
    slm: str | None = None,
    source: Literal["hit", "cell", "auto"] = "auto",
    phase_cell: Length = "auto",
    ka: float = 0.2,
    kd: float = 0.8,
    kernel: Literal["auto", "per-ray", "coherent", "plain"] = "auto",
    force: bool = False,
    progress: bool = False,
    full_output: Literal[True],
) -> tuple[npt.NDArray[np.complex64], dict[str, Any]]: ...
def reconstruct(
    field: npt.ArrayLike,
    depth: Length | Sequence[Length],
    pitch: Length,
    wavelength: Length,
    pupil: Length | None = None,
    eye: tuple[Length, Length] = (0.0, 0.0),
    *,
    propagation: Literal["auto", "vulkan", "cpu"] = "auto",
    device: int | str | None = None,
    dtype: npt.DTypeLike = None,
) -> npt.NDArray[np.float32] | npt.NDArray[np.float64]: ...
def tone_map(intensity: npt.ArrayLike, white: float | None = None, percentile: float = 99.5) -> npt.NDArray[np.uint8]: ...
def encode(
    field: npt.ArrayLike,
    slm: str | None = None,
    lut: str | PathLike[str] | None = None,
    correction: str | PathLike[str] | None = None,
    correction_2pi: float | None = None,
    blaze: float | tuple[float, float] | str | None = None,
    lens: Length | None = None,
    packing: str | None = None,
    *,
    pitch: Length | None = None,
    wavelength: Length | None = None,
) -> npt.NDArray[np.uint8]: ...
def devices() -> list[dict[str, Any]]: ...
def slm_profiles() -> list[dict[str, Any]]: ...
def shipped_scene(file: str) -> str: ...

class Stream:
    def __init__(
        self,
        scene: Scene,
        sinks: Sequence[str] = (),
        *,
        frames: int | None = None,
        fps: float | None = None,
        duration: Duration | None = None,
        target_fps: float | None = None,
        max_stride: int | None = None,
        hold: Duration | None = None,
        allow_primary: bool = False,
        size: tuple[int, int] | str | None = None,
        pitch: Length | None = None,
        wavelength: Length | None = None,
        theta_step: Angle | None = None,
        quality: Quality | None = None,
        stride: int | None = None,
        seed: int | None = None,
        phase_field: Literal["lattice", "zero"] | None = None,
        phase_cell: Length | None = None,
        source: Literal["hit", "cell", "auto"] | None = None,
        ka: float | None = None,
        kd: float | None = None,
        backend: Literal["auto", "vulkan", "fast-cpu"] | None = None,
        device: int | str | None = None,
        kernel: Literal["auto", "per-ray", "coherent"] | None = None,
        slm: str | None = None,
        lut: str | PathLike[str] | None = None,
        correction: str | PathLike[str] | None = None,
        correction_2pi: float | None = None,
        blaze: float | tuple[float, float] | str | None = None,
        lens: Length | None = None,
        packing: str | None = None,
        planes: Literal["repeat", "cycle"] | None = None,
    ) -> None: ...
    def __enter__(self) -> Stream: ...
    def __exit__(
        self,
        type: type[BaseException] | None,
        value: BaseException | None,
        traceback: TracebackType | None,
    ) -> bool: ...
    def __iter__(self) -> Iterator[tuple[dict[str, Any], npt.NDArray[np.uint8]]]: ...
    def __next__(self) -> tuple[dict[str, Any], npt.NDArray[np.uint8]]: ...
    def close(self) -> None: ...
    @property
    def summary(self) -> dict[str, Any]: ...
    @property
    def backend(self) -> str: ...
