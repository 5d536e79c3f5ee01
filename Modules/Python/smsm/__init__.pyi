"""Type hints of the smsm package: Stable Mass-Spring Models (see the docstrings in smsm/__init__.py)."""
import os
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import nibabel
import numpy as np

from . import _core

__version__: str

PathLike = Union[str, os.PathLike[str]]
ImageLike = Union[nibabel.spatialimages.SpatialImage, PathLike, np.ndarray]
ArrayLike3 = Union[float, Sequence[float], np.ndarray]
# Called with (fraction done, stage name); a callable of one argument gets the fraction alone.
Progress = Optional[Callable[..., Any]]

class SMSMWarning(UserWarning):
    """A warning of the library (for example: the adaptation hit its iteration cap)."""

class Model:
    """A Stable Mass-Spring Model: masses with sensors, springs with rest lengths and directions, faces."""
    generation_details: Optional[Dict[str, Any]]
    def __init__(self, core: _core.Model, generation_details: Optional[Dict[str, Any]] = ...) -> None: ...
    @classmethod
    def load(cls, path: PathLike) -> Model:
        """Reads a model file (.vtp)."""
    def save(self, path: PathLike) -> None:
        """Writes the model file (.vtp)."""
    def surface(self, path: Optional[PathLike] = ..., coordinates: str = ...) -> Tuple[np.ndarray, np.ndarray]:
        """The closed surface (points (N, 3) mm, triangles (F, 3)) in 'lps' or 'ras'; also written to path."""
    def copy(self) -> Model:
        """A deep copy."""
    @property
    def file(self) -> Optional[str]:
        """The file the model was read from or last saved to."""
    @property
    def masses(self) -> np.ndarray:
        """(N, 3) float64 mass positions, mm, LPS world coordinates."""
    @masses.setter
    def masses(self, positions: np.ndarray) -> None: ...
    @property
    def mass_quality(self) -> Optional[np.ndarray]:
        """(N,) float64 per-mass quality in [0, 1] of a segmented model; None for a generated one."""
    @property
    def springs(self) -> np.ndarray:
        """(M, 2) int64 mass indices."""
    @property
    def faces(self) -> np.ndarray:
        """(F, 3) int64 mass indices."""
    @property
    def mass_groups(self) -> np.ndarray:
        """(N,) int64 group index of each mass."""
    @property
    def rest_lengths(self) -> np.ndarray:
        """(M,) float64 spring rest lengths, mm."""
    @property
    def rest_directions(self) -> np.ndarray:
        """(M, 3) float64 spring rest directions."""
    @property
    def stiffnesses(self) -> np.ndarray:
        """(M,) float64 relative spring stiffnesses."""
    @property
    def sensor_kinds(self) -> np.ndarray:
        """(N,) uint8: 0 intensity sensor, 1 contour sensor."""
    @property
    def normals(self) -> np.ndarray:
        """(N, 3) float64 contour sensor normals."""
    @property
    def target_intensities(self) -> np.ndarray:
        """(N,) float64 intensity sensor targets."""
    @property
    def group_names(self) -> List[str]:
        """Names of the sensor groups."""
    @property
    def torsion_frame(self) -> str:
        """'world', 'model' or 'mass'."""
    @property
    def generation_parameters(self) -> Dict[str, str]:
        """The parameters the model was generated with."""
    def info(self) -> Dict[str, Any]:
        """The statistics of `smsm info --json`."""
    @property
    def statistics(self) -> Dict[str, Any]:
        """The same as info()."""
    def __len__(self) -> int: ...

class SegmentationResult:
    """What segment() returns."""
    segmentation: nibabel.Nifti1Image
    model: Model
    iterations: int
    converged: bool
    seconds: float
    max_displacement_mm: float
    torsion_frame: str
    warnings: List[str]
    placement: str
    automatic_placement: Optional[Dict[str, Any]]
    status: str
    quality: Optional[Dict[str, Any]]
    structures: Optional[List[Dict[str, Any]]]

class Phantom:
    """A synthetic phantom with exact ground truth."""
    image: nibabel.Nifti1Image
    segmentation: nibabel.Nifti1Image
    regions: nibabel.Nifti1Image
    landmarks: np.ndarray
    landmark_names: List[str]
    parameters: Dict[str, str]

def generate(segmentation: ImageLike,
             image: Optional[ImageLike] = ...,
             preset: Optional[str] = ...,
             label: Optional[float] = ...,
             sensor_spacing: Optional[float] = ...,
             inner: Optional[str] = ...,
             threads: Optional[int] = ...,
             progress: Progress = ...,
             *,
             spacing: Optional[ArrayLike3] = ...,
             origin: Optional[ArrayLike3] = ...,
             direction: Optional[np.ndarray] = ...,
             series_uid: Optional[str] = ...,
             inner_spacing: Optional[float] = ...,
             intensity: Optional[float] = ...,
             inner_intensity: Optional[float] = ...,
             tolerance: Optional[float] = ...,
             prune_factor: Optional[float] = ...,
             min_component: Optional[float] = ...,
             surface_faces: Optional[int] = ...,
             surface_edge: Optional[float] = ...,
             polarity: Optional[int] = ...,
             no_surface: Optional[bool] = ...,
             no_appearance: Optional[bool] = ...,
             no_placement_image: Optional[bool] = ...,
             frame: Optional[str] = ...,
             labels: Optional[Sequence[int]] = ..., all_labels: Optional[bool] = ...,
             min_volume: Optional[float] = ...) -> Model:
    """Generates a model from one sample segmentation (smsm generate)."""

def segment(model: Union[Model, PathLike],
            image: ImageLike,
            initial_transform: Union[None, PathLike, np.ndarray] = ...,
            landmarks: Optional[Tuple[Any, Any]] = ...,
            iterations: Optional[int] = ...,
            threads: Optional[int] = ...,
            progress: Progress = ...,
            *,
            spacing: Optional[ArrayLike3] = ...,
            origin: Optional[ArrayLike3] = ...,
            direction: Optional[np.ndarray] = ...,
            series_uid: Optional[str] = ...,
            frame: Optional[str] = ...,
            spring_weight: Optional[float] = ...,
            torsion_weight: Optional[float] = ...,
            intensity_weight: Optional[float] = ...,
            contour_weight: Optional[float] = ...,
            damping: Optional[float] = ...,
            time_step: Optional[float] = ...,
            size_invariant: Optional[bool] = ...,
            absolute_size: Optional[bool] = ...,
            max_scale_change: Optional[float] = ...,
            profile_correlation: Optional[float] = ...,
            no_profiles: Optional[bool] = ...,
            convergence_tolerance: Optional[float] = ...,
            placement: Optional[str] = ...,
            placement_affine: Optional[bool] = ...) -> SegmentationResult:
    """Segments an image by letting a model adapt to it (smsm segment)."""

def read_image(path: PathLike, series_uid: Optional[str] = ...,
               allow_irregular_slices: bool = ...) -> nibabel.Nifti1Image:
    """Reads a 3D image file or DICOM folder as ITK does."""

def phantom(kind: str = ...,
            size: Union[int, Sequence[int]] = ...,
            spacing: ArrayLike3 = ...,
            seed: int = ...,
            scale: float = ...,
            rotate: float = ...,
            rotate_axis: Sequence[float] = ...,
            translate: Sequence[float] = ...,
            deform: float = ...,
            defect: Optional[float] = ...,
            noise: Optional[float] = ...,
            blur: Optional[float] = ...,
            gaps: Optional[int] = ...,
            direction: Optional[np.ndarray] = ...,
            another_patient: bool = ...) -> Phantom:
    """Makes a synthetic phantom with exact ground truth (smsm phantom)."""

def evaluate(reference: ImageLike, segmentation: ImageLike, label: Optional[int] = ..., *,
             spacing: Optional[ArrayLike3] = ..., origin: Optional[ArrayLike3] = ...,
             direction: Optional[np.ndarray] = ...) -> Dict[str, Any]:
    """Dice, Jaccard and surface distances against a reference (smsm evaluate), of one label or per label."""
