"""Stable Mass-Spring Models in Python: generate a model from one sample segmentation, then segment new images.

The package calls the StableMassSpringModels C++ library (the same code as the ``smsm`` program) through a
compiled extension, ``smsm._core``; this layer converts images.

Images
    Every function that takes an image accepts

    - a nibabel image (``nibabel.Nifti1Image`` or any nibabel spatial image), with its affine;
    - a path (``str`` or ``os.PathLike``) to any file ITK reads (NIfTI, NRRD, MetaImage, ...) or to a folder
      holding a DICOM series (the one series it holds, or the one named by ``series_uid``);
    - a 3D NumPy array indexed ``[i, j, k]`` in ITK index order (the order of nibabel's arrays; an array from
      ITK's own Python, indexed ``[k, j, i]``, needs ``.T``), with the keyword arguments ``spacing`` (mm per
      voxel along i, j, k; required), ``origin`` (mm, default 0) and ``direction`` (3 x 3 direction cosines,
      columns the index axes, default identity), all in ITK's LPS physical space.

    Results are ``nibabel.Nifti1Image`` objects on the input's grid: with the input's own affine for a nibabel
    input, with the affine of the file's or array's grid otherwise.

Coordinates
    Models, landmarks and transforms are in millimetres in ITK's LPS world coordinates (x towards the
    patient's left, y posterior, z superior), as in model files and in the ``smsm`` program. nibabel affines map
    to RAS; the conversion between the two happens in one place, :func:`_lps_grid_from_ras_affine` and
    :func:`_ras_affine_from_lps_grid`.

Errors
    Wrong arguments raise ``ValueError`` (or ``TypeError`` for an argument of the wrong kind). Errors found by
    the library (a missing file, an empty segmentation, an unknown label, a corrupt model file, ...) raise
    ``RuntimeError`` with the message the ``smsm`` program prints after ``smsm: error:``. Ctrl-C stops
    ``generate`` and ``segment`` with ``KeyboardInterrupt``. Both release the GIL while they run.
"""

import dataclasses
import inspect
import math
import numbers
import os
import warnings
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import nibabel
import numpy as np

from . import _core
from . import _structures

__version__ = _core.__version__

__all__ = [
    "Model",
    "Phantom",
    "SegmentationResult",
    "SMSMWarning",
    "evaluate",
    "generate",
    "phantom",
    "read_image",
    "segment",
]


class SMSMWarning(UserWarning):
    """A warning of the library (for example: the adaptation hit its iteration cap)."""


def _issue_library_warnings(stacklevel: int = 3) -> None:
    """Raises ITK's warnings collected since the last call (one line each, as ``smsm`` prints them after
    ``smsm: warning:``) as :class:`SMSMWarning`, attributed to the caller of the public function."""
    for line in _core.take_warnings():
        warnings.warn(line, SMSMWarning, stacklevel=stacklevel)


# ----------------------------------------------------------------------------------------------------------
# RAS <-> LPS: the only place where nibabel's RAS affines and ITK's LPS grids meet.

# LPS and RAS differ in the sign of x and y; the matrix is its own inverse.
_RAS_FROM_LPS = np.diag([-1.0, -1.0, 1.0, 1.0])


def _lps_grid_from_ras_affine(affine: np.ndarray) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Spacing, origin and direction (ITK, LPS) of the grid that a nibabel affine (index to RAS mm) describes.

    Args:
        affine: 4 x 4 matrix mapping voxel indices (i, j, k, 1) to RAS millimetres.

    Returns:
        (spacing (3,), origin (3,), direction (3, 3)), the columns of direction being the unit index axes in LPS.

    Raises:
        ValueError: for a non-finite or degenerate affine, or one with shear (ITK grids are orthogonal).
    """
    affine = np.asarray(affine, dtype=np.float64)
    if affine.shape != (4, 4) or not np.all(np.isfinite(affine)):
        raise ValueError("the image's affine must be a finite 4 x 4 matrix")
    lps = _RAS_FROM_LPS @ affine
    linear = lps[:3, :3]
    spacing = np.linalg.norm(linear, axis=0)
    if np.any(spacing <= 0.0):
        raise ValueError("the image's affine gives a zero voxel size along an axis")
    direction = linear / spacing
    if not np.allclose(direction.T @ direction, np.eye(3), atol=1e-4):
        raise ValueError("the image's affine has shear; ITK grids need orthogonal axes (resample the image first)")
    return spacing, lps[:3, 3].copy(), direction


def _ras_affine_from_lps_grid(spacing, origin, direction) -> np.ndarray:
    """The nibabel affine (index to RAS mm) of an ITK grid given in LPS: the inverse of _lps_grid_from_ras_affine."""
    lps = np.eye(4)
    lps[:3, :3] = np.asarray(direction, dtype=np.float64) * np.asarray(spacing, dtype=np.float64)
    lps[:3, 3] = np.asarray(origin, dtype=np.float64)
    return _RAS_FROM_LPS @ lps


# ----------------------------------------------------------------------------------------------------------
# Images in: every form to the plain one of _core (float32 [i, j, k] in Fortran order + LPS grid).

PathLike = Union[str, "os.PathLike[str]"]
ImageLike = Union[nibabel.spatialimages.SpatialImage, PathLike, np.ndarray]


@dataclasses.dataclass
class _Grid:
    """An image in the form of smsm._core: float32 voxels [i, j, k] (Fortran order), the LPS grid, the RAS affine
    of results, and the nibabel header and file name of the input when it had them."""

    data: np.ndarray
    spacing: np.ndarray
    origin: np.ndarray
    direction: np.ndarray
    affine: np.ndarray
    header: Any = None
    file: Optional[str] = None


def _as_grid(image, what: str, spacing=None, origin=None, direction=None, series_uid=None,
             allow_irregular_slices=False) -> _Grid:
    """Converts an image argument (nibabel image, path or array) to a _Grid; `what` names it in messages."""
    geometry_given = spacing is not None or origin is not None or direction is not None
    if isinstance(image, nibabel.spatialimages.SpatialImage):
        if geometry_given:
            raise ValueError(f"{what}: spacing, origin and direction apply to NumPy arrays only; "
                             "a nibabel image has its affine")
        if len(image.shape) != 3:
            raise ValueError(f"{what}: the nibabel image has {len(image.shape)} dimensions; "
                             "Stable Mass-Spring Models work on 3D volumes")
        data = _checked_voxels(np.asanyarray(image.dataobj), what, image.get_filename())
        grid_spacing, grid_origin, grid_direction = _lps_grid_from_ras_affine(image.affine)
        return _Grid(data, grid_spacing, grid_origin, grid_direction, np.array(image.affine, dtype=np.float64),
                     image.header, image.get_filename())
    if isinstance(image, (str, os.PathLike)):
        if geometry_given:
            raise ValueError(f"{what}: spacing, origin and direction apply to NumPy arrays only; "
                             "a file has its own grid")
        path = os.fspath(image)
        data, grid_spacing, grid_origin, grid_direction = _core.read_image(path, series_uid or "",
                                                                           bool(allow_irregular_slices))
        affine = _ras_affine_from_lps_grid(grid_spacing, grid_origin, grid_direction)
        return _Grid(data, grid_spacing, grid_origin, grid_direction, affine, None, path)
    if isinstance(image, np.ndarray):
        if spacing is None:
            raise ValueError(f"{what}: a NumPy array needs spacing= (mm per voxel along i, j, k), and origin= "
                             "and direction= unless they are 0 and the identity (ITK's LPS convention)")
        if image.ndim != 3:
            raise ValueError(f"{what}: the array has {image.ndim} dimensions; "
                             "Stable Mass-Spring Models work on 3D volumes")
        data = _checked_voxels(image, what)
        grid_spacing = _vector(spacing, f"{what}: spacing", broadcast=True)
        if np.any(grid_spacing <= 0.0):
            raise ValueError(f"{what}: spacing must be positive along every axis")
        grid_origin = _vector(origin if origin is not None else (0.0, 0.0, 0.0), f"{what}: origin")
        grid_direction = np.asarray(direction if direction is not None else np.eye(3), dtype=np.float64)
        if grid_direction.shape != (3, 3) or not np.all(np.isfinite(grid_direction)):
            raise ValueError(f"{what}: direction must be a finite 3 x 3 matrix")
        if not np.allclose(grid_direction.T @ grid_direction, np.eye(3), atol=1e-4):
            raise ValueError(f"{what}: direction must be orthonormal (its columns are the unit index axes)")
        affine = _ras_affine_from_lps_grid(grid_spacing, grid_origin, grid_direction)
        return _Grid(data, grid_spacing, grid_origin, grid_direction, affine)
    raise TypeError(f"{what}: give a nibabel image, a file or folder name, or a 3D NumPy array "
                    f"(not {type(image).__name__})")


def _checked_voxels(array, what: str, file: Optional[str] = None) -> np.ndarray:
    """The voxels as float32 in Fortran order; ValueError for non-real, empty or non-finite ones (NaN, infinite,
    or beyond float32's range), with the message the library gives for such a file."""
    array = np.asarray(array)
    if array.dtype == np.bool_:
        array = array.astype(np.uint8)
    if not np.issubdtype(array.dtype, np.number) or np.issubdtype(array.dtype, np.complexfloating):
        raise ValueError(f"{what}: voxels must be real numbers, not {array.dtype}")
    if array.size == 0:
        raise ValueError(f"{what}: the image has no voxels")
    with np.errstate(over="ignore", invalid="ignore"):
        data = np.asfortranarray(array, dtype=np.float32)  # beyond float32's range becomes infinite
    bad = int(data.size - np.count_nonzero(np.isfinite(data)))
    if bad:
        where = f"Cannot read image '{file}'" if file else what
        raise ValueError(f"{where}: {bad} of its {data.size} voxels {'is' if bad == 1 else 'are'} not finite "
                         "(NaN, infinite, or beyond float32's range of 3.4e38); replace them with finite values "
                         "(for example 0) and save the image again")
    return data


def _vector(value, what: str, broadcast: bool = False) -> np.ndarray:
    """Three finite numbers (or one repeated, with broadcast) as a float64 array; ValueError otherwise."""
    vector = np.asarray(value, dtype=np.float64).reshape(-1)
    if broadcast and vector.size == 1:
        vector = np.repeat(vector, 3)
    if vector.size != 3 or not np.all(np.isfinite(vector)):
        raise ValueError(f"{what} must be {'one finite number or ' if broadcast else ''}three finite numbers")
    return vector


def _one_or_three(value) -> List[float]:
    """The numbers of a scalar or a sequence, as Python floats (the library checks that there are one or three)."""
    return [float(v) for v in np.atleast_1d(np.asarray(value, dtype=np.float64)).reshape(-1)]


def _nifti(data: np.ndarray, grid: _Grid) -> nibabel.Nifti1Image:
    """A NIfTI image of voxels on the grid of an input, with the input's affine."""
    image = nibabel.Nifti1Image(np.asarray(data), grid.affine)
    qform_code, sform_code = 1, 1  # scanner coordinates, as ITK writes them
    if isinstance(grid.header, nibabel.Nifti1Header):
        qform_code = int(grid.header["qform_code"])
        sform_code = int(grid.header["sform_code"])
        if qform_code == 0 and sform_code == 0:
            qform_code = sform_code = 1
    image.set_qform(grid.affine, code=qform_code)
    image.set_sform(grid.affine, code=sform_code)
    image.header.set_xyzt_units("mm")
    return image


# ----------------------------------------------------------------------------------------------------------
# Parameters: the names and ranges of the smsm program's options.

def _check_number(name, value, low=None, high=None, low_open=False, integer=False):
    """A finite number within [low, high] (or (low, high] with low_open), whole with integer; ValueError naming
    the parameter otherwise, in the words of the smsm program ("surface_faces: 1e+09 is out of range; give a whole
    number in [4, 1e+06]")."""
    give = ""
    if low is not None and high is not None:
        give = "; give %s %s%g, %g]" % ("a whole number in" if integer else "a number in", "(" if low_open else "[",
                                        low, high)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name}: {value!r} is not a number{give}")
    try:
        number = float(value)
    except OverflowError:
        raise ValueError(f"{name}: {value!r} is too large{give}") from None
    if not math.isfinite(number):
        raise ValueError(f"{name}: {number:g} is not a finite number{give}")
    if integer and number != math.floor(number):
        raise ValueError(f"{name}: {number:g} is not a whole number{give}")
    if (low is not None and (number <= low if low_open else number < low)) or (high is not None and number > high):
        raise ValueError(f"{name}: {number:g} is out of range{give}")
    return int(number) if integer else number


def _check_choice(name, value, choices):
    """One of the choices (any case), lower-cased; ValueError otherwise."""
    if not isinstance(value, str) or value.lower() not in choices:
        raise ValueError(f"{name}: {value!r} not in {{{', '.join(choices)}}}")
    return value.lower()


def _check_bool(name, value):
    """True or False; ValueError for anything else (a string 'no' is not False)."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name}: {value!r} is not True or False")
    return bool(value)


# The ranges of the numeric parameters come from the library, where the smsm program reads them too
# (itkSMSMOptionRanges.h): {(function, name): (minimum, maximum, minimum_open, whole)}.
_RANGES = {(r["function"], r["name"]): (r["minimum"], r["maximum"], r["minimum_open"], r["whole"])
           for r in _core.option_ranges()}


def _ranged(function, name):
    """The check of a numeric parameter of the given smsm function against its range of the library's table."""
    low, high, low_open, whole = _RANGES[(function, name)]
    return lambda n, v: _check_number(n, v, low, high, low_open=low_open, integer=whole)


def _check_ranged(function, name, value):
    return _ranged(function, name)(name, value)


def _setting_check(entry):
    """The check of one setting of the library's tables (smsm._core.generation_settings(), segmentation_settings()):
    a number in its range, one of its choices, or True/False."""
    if entry["kind"] == "choice":
        return lambda n, v: _check_choice(n, v, tuple(entry["choices"]))
    if entry["kind"] == "flag":
        return _check_bool
    low, high, low_open, whole = entry["minimum"], entry["maximum"], entry["minimum_open"], entry["whole"]
    number = lambda n, v: _check_number(n, v, low, high, low_open=low_open, integer=whole)
    if entry["kind"] == "list":
        return lambda n, v: _structures.check_list(n, v, number)
    return number


# The keywords of generate and segment, made from the library's settings tables (the smsm program's options are made
# from the same tables, Documentation/Parameters.md lists them).
_GENERATE_PARAMETERS = {e["name"]: _setting_check(e) for e in _core.generation_settings()}
_SEGMENT_PARAMETERS = {e["name"]: _setting_check(e) for e in _core.segmentation_settings()}
# A model of several structures: which labels make it (labels, all_labels, min_volume).
_GENERATE_PARAMETERS.update({e["name"]: _setting_check(e) for e in _core.structure_set_settings()})


def _checked_parameters(table, given: Dict[str, Any], command: str) -> Dict[str, Any]:
    """The given parameters that are not None, each checked by its entry of the table; ValueError for a name
    the table does not have."""
    checked = {}
    for name, value in given.items():
        if name not in table:
            raise ValueError(f"smsm.{command}: unknown parameter {name!r}; the parameters are: "
                             + ", ".join(sorted(table)))
        if value is not None:
            checked[name] = table[name](name, value)
    return checked


def _checked_threads(threads) -> int:
    """The thread count for smsm._core: 0 (all cores) for None."""
    if threads is None:
        return 0
    return _check_ranged("generate", "threads", threads)


def _checked_progress(progress):
    """The progress callable as one taking (fraction, stage), or None; TypeError for anything else. A callable
    that takes one argument only (the fraction) keeps working: it is called with the fraction alone."""
    if progress is None:
        return None
    if not callable(progress):
        raise TypeError("progress must be a callable taking the fraction done (a float from 0 to 1) and the "
                        "stage's name, or None")
    try:
        inspect.signature(progress).bind(0.0, "stage")
    except TypeError:
        return lambda fraction, stage: progress(fraction)
    except ValueError:
        pass  # no signature to inspect (a builtin such as print, which takes both)
    return progress


# ----------------------------------------------------------------------------------------------------------
# Models

class Model:
    """A Stable Mass-Spring Model: masses carrying sensors, springs with rest lengths and directions, and faces.

    Made by :func:`generate`, read by :meth:`Model.load`, returned deformed by :func:`segment`. The array
    properties are copies, in millimetres in ITK's LPS world coordinates, as in the model file; indices count
    from 0.

    Attributes:
        generation_details: for a model made by :func:`generate`, what the generator chose and measured: the
            effective ``sensor_spacing_mm`` and ``surface_edge_length_mm``, the ``object_thickness_mm``, the rest
            surface's ``fidelity_dice``, whether contour ``profiles`` were learned, the ``seconds`` per step, and
            the marked ``regions`` (a nibabel image: 1 object, 2 inner region); None otherwise.
    """

    __slots__ = {
        "_core": "The model of the compiled extension (smsm._core.Model).",
        "generation_details": "What the generator chose and measured (a dict), or None: see the class docstring.",
    }

    def __init__(self, core: "_core.Model", generation_details: Optional[Dict[str, Any]] = None):
        """Wraps a model of the compiled extension; use :meth:`load`, :func:`generate` or :func:`segment`."""
        if not isinstance(core, _core.Model):
            raise TypeError("Model() wraps a model of smsm._core; use smsm.Model.load(path) or smsm.generate(...)")
        self._core = core
        self.generation_details = generation_details

    @classmethod
    def load(cls, path: PathLike) -> "Model":
        """Reads a model file (.vtp, as written by :meth:`save` or ``smsm generate``).

        Args:
            path: the model file.

        Raises:
            RuntimeError: the file is missing, not a model file, corrupt, or of a newer format version.
        """
        return cls(_core.Model.load(os.fspath(path)))

    def save(self, path: PathLike) -> None:
        """Writes the model file (.vtp; opens in ParaView and 3D Slicer). The model is validated first, and the
        file appears only when complete.

        Args:
            path: the file to write; must end in .vtp.

        Raises:
            RuntimeError: the name does not end in .vtp, the folder is not writable, or the model is invalid.
        """
        self._core.save(os.fspath(path))

    def surface(self, path: Optional[PathLike] = None, coordinates: str = "lps") -> Tuple[np.ndarray, np.ndarray]:
        """The model's closed surface for other tools (``smsm export``): its triangles alone, no masses or springs.

        Args:
            path: also write the surface to this file: .stl (binary), .obj, .ply (binary) or .vtp, chosen by the
                extension (``smsm export MODEL -o path``). None: only return it.
            coordinates: 'lps' (the default: ITK's and the model file's, and what 3D Slicer assumes for a model
                file) or 'ras' (x and y negated: Slicer's scene, FreeSurfer, nibabel's affines).

        Returns:
            (points, triangles): the masses the faces use, shape (N, 3), float64, mm, in the chosen coordinates,
            and their triangles, shape (F, 3), int64 indices into points, counter-clockwise seen from outside.

        Raises:
            ValueError: coordinates other than 'lps' or 'ras'.
            RuntimeError: the model has no surface, the extension is not one of those above, or the file cannot
                be written (the message of ``smsm export``).
        """
        if not isinstance(coordinates, str) or coordinates.lower() not in ("lps", "ras"):
            raise ValueError(f"coordinates: give 'lps' or 'ras' (not {coordinates!r})")
        return self._core.surface(coordinates.lower(), "" if path is None else os.fspath(path))

    def copy(self) -> "Model":
        """A deep copy of the model."""
        return Model(self._core.copy(), self.generation_details)

    @property
    def file(self) -> Optional[str]:
        """The file the model was read from or last saved to, or None."""
        return self._core.file or None

    @property
    def masses(self) -> np.ndarray:
        """Mass positions, shape (N, 3), float64, mm in LPS world coordinates. Assigning an (N, 3) array moves the
        masses (the springs' rest lengths and directions stay)."""
        return self._core.masses

    @masses.setter
    def masses(self, positions) -> None:
        """Moves the masses to an (N, 3) array of positions (mm, LPS)."""
        self._core.masses = np.asarray(positions, dtype=np.float64)

    @property
    def mass_quality(self) -> Optional[np.ndarray]:
        """Per-mass quality in [0, 1] of a segmented model, shape (N,): the mean confidence of the contour sensors
        around each mass (low where the image did not show the boundary); None for a generated model."""
        return self._core.mass_quality

    @property
    def springs(self) -> np.ndarray:
        """The two mass indices of each spring, shape (M, 2), int64."""
        return self._core.springs

    @property
    def faces(self) -> np.ndarray:
        """The three mass indices of each surface triangle, shape (F, 3), int64, counter-clockwise seen from
        outside."""
        return self._core.faces

    @property
    def mass_groups(self) -> np.ndarray:
        """The sensor group of each mass (an index into :attr:`group_names`), shape (N,), int64."""
        return self._core.mass_groups

    @property
    def rest_lengths(self) -> np.ndarray:
        """The rest length of each spring, shape (M,), float64, mm."""
        return self._core.rest_lengths

    @property
    def rest_directions(self) -> np.ndarray:
        """The rest direction of each spring (unit vector from its first to its second mass), shape (M, 3)."""
        return self._core.rest_directions

    @property
    def stiffnesses(self) -> np.ndarray:
        """The relative stiffness of each spring, shape (M,), float64."""
        return self._core.stiffnesses

    @property
    def sensor_kinds(self) -> np.ndarray:
        """The sensor kind of each mass, shape (N,), uint8: 0 intensity sensor, 1 contour sensor."""
        return self._core.sensor_kinds

    @property
    def normals(self) -> np.ndarray:
        """The outward surface normal of each contour sensor, shape (N, 3) (zero for intensity sensors)."""
        return self._core.normals

    @property
    def target_intensities(self) -> np.ndarray:
        """The target intensity of each intensity sensor, shape (N,), float64."""
        return self._core.target_intensities

    @property
    def group_names(self) -> List[str]:
        """The names of the sensor groups, in group index order."""
        return self._core.group_names

    @property
    def torsion_frame(self) -> str:
        """The torsion reference frame stored in the model: 'world', 'model' or 'mass'."""
        return self._core.torsion_frame

    @property
    def generation_parameters(self) -> Dict[str, str]:
        """The parameters the model was generated with (stored in the model file), as text."""
        return self.info()["generation_parameters"]

    def info(self) -> Dict[str, Any]:
        """The model's statistics, with the keys and values of ``smsm info --json``: sensors, springs, faces,
        groups, mean_degree, inter_group_springs, torsion_frame, fidelity_dice (None when not measured),
        contour_profiles, surface (closed, manifold, consistently_oriented, components, euler_characteristic,
        enclosed_volume_mm3), per_group (name, kind, label, sensors, springs, links, faces, mean_degree, and
        closed and manifold for groups with faces), generation_parameters, and file (None when not from a file).
        """
        return self._core.info()

    @property
    def statistics(self) -> Dict[str, Any]:
        """The same as :meth:`info`."""
        return self.info()

    def __len__(self) -> int:
        """The number of masses."""
        return int(self._core.masses.shape[0])

    def __repr__(self) -> str:
        """A one-line summary: masses, springs, faces and groups."""
        info = self.info()
        return (f"<smsm.Model: {info['sensors']} masses, {info['springs']} springs, {info['faces']} faces, "
                f"groups {', '.join(self.group_names)}>")


# ----------------------------------------------------------------------------------------------------------
# Generation and segmentation

def generate(segmentation: ImageLike,
             image: Optional[ImageLike] = None,
             preset: Optional[str] = None,
             label: Optional[float] = None,
             sensor_spacing: Optional[float] = None,
             inner: Optional[str] = None,
             threads: Optional[int] = None,
             progress: Optional[Callable[..., Any]] = None,
             *,
             spacing=None,
             origin=None,
             direction=None,
             series_uid: Optional[str] = None,
             **params) -> Model:
    """Generates a Stable Mass-Spring Model from one sample segmentation (``smsm generate``).

    Args:
        segmentation: the sample segmentation: binary (non-zero is the object) or a label image with ``label``.
            A nibabel image, a file or DICOM folder, or an array (see the package documentation).
        image: the sample intensity image on the same grid (optional): the sensors learn their target
            intensities and contour profiles from it.
        preset: parameters of a named case, 'ventricle' (or 'lv') or 'cartilage'; explicit values override it.
        label: the object's value in a label image (default: the segmentation is binary).
        sensor_spacing: the abstraction level, the centroid neighbourhood radius in mm (> 0; default: from the
            object's thickness and the voxel size).
        inner: the inner region: 'none' (the default without a preset), 'fill' (holes) or 'hull' (convex hull).
        threads: the number of threads (None or 0: all cores). The model is the same for any number.
        progress: called with the fraction done (0 to 1) and the step running ('region marking', 'sensor
            thinning (object)', 'Delaunay springs (object)', 'surface mesh', 'assembly', 'sensor appearance',
            'placement image'); ``progress=print`` prints both. A callable of one argument gets the fraction
            alone. An exception it raises stops the generation and is raised again.
        spacing, origin, direction: the grid of array inputs (LPS), for the segmentation and the image alike.
        series_uid: the DICOM series to read from a folder with several.
        **params: the other options of ``smsm generate``, with underscores (ranges as on the command line,
            from the library's table: Documentation/Limits.md): ``inner_spacing`` (mm, > 0),
            ``intensity`` and ``inner_intensity`` (given target intensities), ``tolerance`` (>= 0; 0: from the
            image), ``prune_factor`` (1 to 100), ``min_component`` (mm^3, >= 0, default 10), ``surface_faces``
            (4 to 1e6, the face limit), ``surface_edge`` (mm, > 0), ``polarity`` (-1, 0 or 1), ``no_surface``,
            ``no_appearance`` and ``no_placement_image`` (bool), ``frame`` ('world', 'model' or 'mass'). The table
            of every setting, with its default and range: ``smsm._core.generation_settings()`` and
            Documentation/Parameters.md; ``labels`` (a list of at least two label values of a label
            image), or ``all_labels=True`` with ``min_volume`` (mm^3): one model of several structures, a sub-model
            per label with the contacts the sample shows (``smsm generate --labels``, their table:
            ``smsm._core.structure_set_settings()``); ``generation_details["structures"]`` then lists them.

    Returns:
        The model, with :attr:`Model.generation_details`.

    Raises:
        ValueError: a parameter out of range or an unknown one, or an image argument that is not a 3D image.
        RuntimeError: what the library finds wrong, with the message of ``smsm generate`` (an empty
            segmentation, a label that is not in it, images on different grids, a file it cannot read, ...).
        KeyboardInterrupt: Ctrl-C.
    """
    given = dict(params, preset=preset, label=label, sensor_spacing=sensor_spacing, inner=inner)
    _structures.check_not_both(given)
    checked = _checked_parameters(_GENERATE_PARAMETERS, given, "generate")
    _core.check_settings("generate", checked)
    threads = _checked_threads(threads)
    progress = _checked_progress(progress)
    seg = _as_grid(segmentation, "segmentation", spacing, origin, direction, series_uid)
    img = None
    if image is not None:
        img = _as_grid(image, "image", spacing, origin, direction, series_uid)
        if img.data.shape != seg.data.shape:
            raise ValueError(f"image: its grid {img.data.shape} differs from the segmentation's {seg.data.shape}")
        if not (np.allclose(img.spacing, seg.spacing, rtol=1e-5) and np.allclose(img.origin, seg.origin, atol=1e-4)
                and np.allclose(img.direction, seg.direction, atol=1e-5)):
            raise ValueError("image: its grid (spacing, origin or direction) differs from the segmentation's")
    if seg.file:
        checked["segmentation_file"] = seg.file
    if img is not None and img.file:
        checked["image_file"] = img.file
    try:
        core, details, regions = _core.generate(seg.data, seg.spacing, seg.origin, seg.direction,
                                                None if img is None else img.data, checked, threads, progress)
    finally:
        _issue_library_warnings()
    details["regions"] = None if regions is None else _nifti(regions, seg)
    return Model(core, details)


@dataclasses.dataclass(frozen=True)
class SegmentationResult:
    """What :func:`segment` returns.

    Attributes:
        segmentation: the binary segmentation (uint8, 1 inside the deformed model's surface) on the input
            image's grid, with its affine; for a model of several structures the label map (uint16, the
            sample's label values, one label per voxel).
        model: the deformed model (the input's springs and faces; only the mass positions differ).
        iterations: the number of adaptation steps run.
        converged: whether the result stopped changing (at the voxel scale) before the iteration cap.
        status: 'converged', 'not converged', or 'placed only' (no iterations).
        quality: how far the result can be trusted: ``score`` in [0, 1], ``review`` (True when the score is
            below ``review_threshold``, 0.5: look at this result), its parts ``confident_contour_share``,
            ``strain``, ``scale_change``, ``drift``, and ``reasons`` (what lowered the score). The deformed
            model carries a per-mass quality (``model.mass_quality``).
        seconds: the time of the adaptation.
        max_displacement_mm: the largest mass displacement of the last step.
        torsion_frame: the torsion frame used.
        warnings: the library's warnings (also issued as :class:`SMSMWarning`).
        placement: how the model was placed: 'auto', 'rest' or 'none' (see :func:`segment`).
        automatic_placement: with placement 'auto', what it found: ``transform`` (4 x 4, model points to
            image points, LPS mm; usable as ``initial_transform``), ``transform_class``, ``mutual_information``
            (Mattes mutual information, higher is better; ITK's metric with its sign turned, as ``smsm segment``
            prints it), ``rest_mutual_information`` (at the rest position), ``scale``, ``rotation_degrees``,
            ``centre_shift_mm``, ``overlap`` (the fraction of the model's mask inside the image),
            ``context_mutual_information`` (on the model's wide copy), ``trusted`` (False when the placement is
            not to be trusted), ``fallback`` ('rest' when no pose matched and the model started at rest, else
            None) and ``seconds``; None otherwise.
        structures: for a model of several structures, one dict per structure: ``label``, ``voxels``,
            ``iterations``, ``converged``, ``status``, ``ceded_voxels`` (inside its surface but given to a
            neighbour it lies less deep in), ``contact_voxels`` (given to it where it met a neighbour in the
            sample), ``seconds`` and its ``quality``; ``quality`` above is then the lowest structure's. None for
            a model of one structure.
    """

    segmentation: nibabel.Nifti1Image
    model: Model
    iterations: int
    converged: bool
    seconds: float
    max_displacement_mm: float
    torsion_frame: str
    warnings: List[str]
    placement: str = "none"
    automatic_placement: Optional[Dict[str, Any]] = None
    status: str = ""
    quality: Optional[Dict[str, Any]] = None
    structures: Optional[List[Dict[str, Any]]] = None


def segment(model: Union[Model, PathLike],
            image: ImageLike,
            initial_transform: Union[None, PathLike, np.ndarray] = None,
            landmarks: Optional[Tuple[Any, Any]] = None,
            iterations: Optional[int] = None,
            threads: Optional[int] = None,
            progress: Optional[Callable[..., Any]] = None,
            *,
            spacing=None,
            origin=None,
            direction=None,
            series_uid: Optional[str] = None,
            **params) -> SegmentationResult:
    """Segments an image by letting a model adapt to it (``smsm segment``).

    Args:
        model: a :class:`Model`, or the name of a model file.
        image: the image to segment: a nibabel image, a file or DICOM folder, or an array (see the package
            documentation).
        initial_transform: maps model points to image points (LPS mm): the name of an ITK transform file, or a
            4 x 4 affine matrix. Default: the model stays where it is.
        landmarks: a pair (model points, image points): two landmark files (x,y,z per line, mm) or two (n, 3)
            arrays (LPS mm); at least 4 pairs, not collinear. Applied after the initial transform.
        iterations: the iteration cap (0: place and voxelise only; default 1000).
        threads: the number of threads (None or 0: all cores). The result is the same for any number.
        progress: called with the fraction done (0 to 1) and the stage: 'placement' (the placement and the
            sensors' set-up, up to 0.1), 'adaptation' (the iterations, up to 0.9), 'voxelisation'. A callable of
            one argument gets the fraction alone. An exception it raises stops the segmentation and is raised
            again.
        spacing, origin, direction: the grid of an array image (LPS).
        series_uid: the DICOM series to read from a folder with several.
        **params: the other options of ``smsm segment``, with underscores: ``frame`` ('world', 'model', 'mass'),
            ``spring_weight``, ``torsion_weight``, ``intensity_weight``, ``contour_weight``, ``damping`` (all
            >= 0), ``time_step`` (1e-9 to 1e6), ``absolute_size`` (bool; the original SMSM's absolute rest lengths),
            ``max_scale_change`` (0 to 10), ``profile_correlation`` (-1 to 0.99), ``no_profiles`` (bool);
            ``placement`` ('auto': the model places itself from its placement image, the default when it has
            one and neither ``initial_transform`` nor ``landmarks`` is given; 'rest': where it lay in the
            sample; 'none': the given transform or landmarks, else rest), ``placement_affine`` (bool: refine
            an affine after the automatic similarity), ``size_invariant`` (bool, the default) and
            ``convergence_tolerance`` (mm, 0 to 1e6; default 0.005). The table of every setting, with its default
            and range: ``smsm._core.segmentation_settings()`` and Documentation/Parameters.md.

    Returns:
        A :class:`SegmentationResult`.

    Raises:
        ValueError: a parameter out of range or an unknown one, or an argument of the wrong shape.
        RuntimeError: what the library finds wrong, with the message of ``smsm segment`` (a file it cannot
            read, too few or collinear landmarks, ...).
        KeyboardInterrupt: Ctrl-C.
    """
    checked = _checked_parameters(_SEGMENT_PARAMETERS, dict(params, iterations=iterations), "segment")
    _core.check_settings("segment", checked, initial_transform is not None or landmarks is not None)
    threads = _checked_threads(threads)
    progress = _checked_progress(progress)
    if isinstance(model, (str, os.PathLike)):
        model = Model.load(model)
    if not isinstance(model, Model):
        raise TypeError(f"model: give an smsm.Model or a model file name (not {type(model).__name__})")
    grid = _as_grid(image, "image", spacing, origin, direction, series_uid)
    if initial_transform is not None:
        if isinstance(initial_transform, (str, os.PathLike)):
            initial_transform = os.fspath(initial_transform)
        else:
            initial_transform = np.asarray(initial_transform, dtype=np.float64)
            if initial_transform.shape != (4, 4):
                raise ValueError("initial_transform: give a transform file name or a 4 x 4 affine matrix")
    if landmarks is not None:
        if not isinstance(landmarks, (tuple, list)) or len(landmarks) != 2:
            raise ValueError("landmarks: give a pair (model points, image points), as two files or two (n, 3) "
                             "arrays")
        if all(isinstance(p, (str, os.PathLike)) for p in landmarks):
            landmarks = (os.fspath(landmarks[0]), os.fspath(landmarks[1]))
        else:
            landmarks = tuple(np.asarray(p, dtype=np.float64) for p in landmarks)
            for points, which in zip(landmarks, ("model", "image")):
                if points.ndim != 2 or points.shape[1] != 3:
                    raise ValueError(f"landmarks: the {which} points must be an array of shape (n, 3)")
    try:
        raw = _core.segment(model._core, grid.data, grid.spacing, grid.origin, grid.direction, initial_transform,
                            landmarks, checked, threads, progress)
    finally:
        _issue_library_warnings()
    if raw["note"]:
        warnings.warn(raw["note"], SMSMWarning, stacklevel=2)
    for line in raw["warnings"]:
        warnings.warn(line, SMSMWarning, stacklevel=2)
    return SegmentationResult(segmentation=_nifti(raw["segmentation"], grid),
                              model=Model(raw["model"]),
                              iterations=int(raw["iterations"]),
                              converged=bool(raw["converged"]),
                              seconds=float(raw["seconds"]),
                              max_displacement_mm=float(raw["max_displacement_mm"]),
                              torsion_frame=str(raw["torsion_frame"]),
                              warnings=list(raw["warnings"]),
                              placement=str(raw["placement"]),
                              automatic_placement=raw["automatic_placement"],
                              status=str(raw["status"]),
                              quality=dict(raw["quality"]),
                              structures=raw.get("structures"))


# ----------------------------------------------------------------------------------------------------------
# Images, phantoms and metrics

def read_image(path: PathLike, series_uid: Optional[str] = None,
               allow_irregular_slices: bool = False) -> nibabel.Nifti1Image:
    """Reads a 3D image as ITK does (any ITK-readable file, or a DICOM series folder) into a float32 NIfTI image.

    Args:
        path: the file or folder.
        series_uid: the DICOM series (its SeriesInstanceUID) to read from a folder; needed when it holds several.
        allow_irregular_slices: read a DICOM series whose slices are unevenly spaced (a missing slice) at their
            mean spacing instead of refusing it.

    Raises:
        RuntimeError: the message of the ``smsm`` program (no such file, unknown format, not 3D, ...).
    """
    grid = _as_grid(path, "image", series_uid=series_uid, allow_irregular_slices=allow_irregular_slices)
    return _nifti(grid.data, grid)


@dataclasses.dataclass(frozen=True)
class Phantom:
    """A synthetic phantom with exact ground truth (see :func:`phantom`).

    Attributes:
        image: the intensities (float32).
        segmentation: the object, 1, and the rest, 0 (uint8).
        regions: 0 background, 1 object, 2 inner region (the ventricle's blood pool), uint8.
        landmarks: six anatomical landmarks, (6, 3), mm in LPS world coordinates.
        landmark_names: their names.
        parameters: every parameter used, as text.
    """

    image: nibabel.Nifti1Image
    segmentation: nibabel.Nifti1Image
    regions: nibabel.Nifti1Image
    landmarks: np.ndarray
    landmark_names: List[str]
    parameters: Dict[str, str]


def phantom(kind: str = "ventricle",
            size: Union[int, Sequence[int]] = 128,
            spacing: Union[float, Sequence[float]] = 1.0,
            seed: int = 1,
            scale: float = 1.0,
            rotate: float = 0.0,
            rotate_axis: Sequence[float] = (1.0, 0.0, 0.0),
            translate: Sequence[float] = (0.0, 0.0, 0.0),
            deform: float = 0.0,
            defect: Optional[float] = None,
            noise: Optional[float] = None,
            blur: Optional[float] = None,
            gaps: Optional[int] = None,
            direction=None,
            another_patient: bool = False) -> Phantom:
    """Makes a synthetic phantom with exact ground truth (``smsm phantom``).

    Args:
        kind: 'ventricle' (or 'lv'): a left-ventricle-like shell with a SPECT-like image; or 'cartilage': a
            thyroid-cartilage-like shield with a CT-like image.
        size: the grid size in voxels, one number or three (1 to 1024).
        spacing: the voxel spacing in mm, one number or three.
        seed: the seed of the deformation, gap positions and noise.
        scale: the isotropic scale of the shape.
        rotate: the rotation of the shape in degrees about ``rotate_axis`` through the origin.
        rotate_axis: the rotation axis.
        translate: the translation in mm (LPS).
        deform: the amplitude in mm of a smooth random deformation (0: none).
        defect: ventricle only: the fraction of the wall in the perfusion defect, in [0, 1).
        noise: the relative noise level (default: ventricle 0.1, cartilage 0.2).
        blur: the blur FWHM in mm (default: ventricle 8, cartilage 1; 0: none).
        gaps: cartilage only: the number of unossified holes shown in the image only (at most 32).
        direction: the grid's direction cosines (3 x 3, orthonormal, LPS; default identity). The grid is
            centred on the world origin.
        another_patient: make, instead of this phantom, the "other patient" of the demo for it (``smsm demo``):
            the same grid, seed + 6, larger, turned, shifted and deformed, with a perfusion defect of a quarter
            of the wall (ventricle) or four gaps (cartilage).

    Raises:
        ValueError: a parameter of the wrong kind; RuntimeError: one the library refuses (its message).
    """
    kind = _check_choice("kind", kind, ("ventricle", "lv", "cartilage"))
    cartilage = kind == "cartilage"
    if cartilage and defect is not None:
        raise ValueError("defect: a perfusion defect applies to the ventricle phantom only")
    if not cartilage and gaps is not None:
        raise ValueError("gaps: gaps apply to the cartilage phantom only")
    params = {
        "kind": kind,
        "seed": _check_ranged("phantom", "seed", seed),
        "size": [float(_check_ranged("phantom", "size", v)) for v in _one_or_three(size)],
        "spacing": [_check_ranged("phantom", "spacing", v) for v in _one_or_three(spacing)],
        "scale": _check_ranged("phantom", "scale", scale),
        "rotate": _check_ranged("phantom", "rotate", rotate),
        "rotate_axis": [_check_ranged("phantom", "rotate_axis", v) for v in _vector(rotate_axis, "rotate_axis")],
        "translate": [_check_ranged("phantom", "translate", v) for v in _vector(translate, "translate")],
        "deform": _check_ranged("phantom", "deform", deform),
        "defect": None if defect is None else _check_ranged("phantom", "defect", defect),
        "noise": None if noise is None else _check_ranged("phantom", "noise", noise),
        "blur": None if blur is None else _check_ranged("phantom", "blur", blur),
        "gaps": None if gaps is None else _check_ranged("phantom", "gaps", gaps),
        "direction": None if direction is None else np.asarray(direction, dtype=np.float64),
    }
    raw = _core.phantom(params, _check_bool("another_patient", another_patient))
    grid = _Grid(raw["image"], raw["spacing"], raw["origin"], raw["direction"],
                 _ras_affine_from_lps_grid(raw["spacing"], raw["origin"], raw["direction"]))
    return Phantom(image=_nifti(raw["image"], grid),
                   segmentation=_nifti(raw["segmentation"], grid),
                   regions=_nifti(raw["regions"], grid),
                   landmarks=raw["landmarks"],
                   landmark_names=list(raw["landmark_names"]),
                   parameters=dict(raw["parameters"]))


def evaluate(reference: ImageLike, segmentation: ImageLike, label: Optional[int] = None, *, spacing=None,
             origin=None, direction=None) -> Dict[str, Any]:
    """Compares a segmentation with a reference on the same grid (``smsm evaluate``).

    Args:
        reference: the reference (ground truth) segmentation: a binary mask or a label map (an atlas).
        segmentation: the segmentation to judge, on the reference's grid.
        label: compare the reference's label ``label`` with the segmentation's (or with the whole segmentation
            when it is a binary mask, as :func:`segment` gives); None: every non-zero voxel is object.
        spacing, origin, direction: the grid of array inputs (LPS), for both.

    Returns:
        dice, jaccard, hausdorff_mm, hausdorff95_mm, mean_surface_distance_mm (between the object boundaries),
        reference_voxels, segmentation_voxels, intersection_voxels; ``label`` (the label compared, or None);
        ``per_label``: when both are label maps and no label is given, one dict of the same measures (and its
        ``label``) for every label of either, else []; ``warnings``: what the numbers do not say by themselves
        (a label map compared with a binary mask as a whole, an intensity image given as a segmentation), also
        raised as :class:`SMSMWarning`.

    Raises:
        ValueError: a label that is not an integer.
        RuntimeError: the two are not on one grid, or the label is not in the reference (the library's message,
            which lists its labels).
    """
    if label is not None:
        if isinstance(label, bool) or not isinstance(label, numbers.Real) or not math.isfinite(label) \
                or float(label) != int(label):
            raise ValueError(f"label: give an integer label (not {label!r})")
    ref = _as_grid(reference, "reference", spacing, origin, direction)
    seg = _as_grid(segmentation, "segmentation", spacing, origin, direction)
    result = _core.evaluate(ref.data, ref.spacing, ref.origin, ref.direction,
                            seg.data, seg.spacing, seg.origin, seg.direction,
                            math.nan if label is None else float(label))
    for line in result["warnings"]:
        warnings.warn(line, SMSMWarning, stacklevel=2)
    return result
