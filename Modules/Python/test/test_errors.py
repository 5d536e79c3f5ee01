"""Bad input: ValueError for wrong arguments, RuntimeError with the CLI's message for what the library refuses;
never a crash."""
import gzip

import numpy as np
import nibabel
import pytest

import smsm
from conftest import cli_error, voxels


def same_error(cli_args, call):
    """The RuntimeError of call() carries exactly the message `smsm CLI_ARGS` prints."""
    message = cli_error(*cli_args)
    with pytest.raises(RuntimeError) as error:
        call()
    assert str(error.value) == message
    return message


def test_missing_image_file(data, model, tmp_path):
    missing = tmp_path / "missing.nii.gz"
    message = same_error(["segment", data / "model.vtp", missing, "-o", tmp_path / "out.nii.gz"],
                         lambda: smsm.segment(model, missing))
    assert "no such file" in message
    same_error(["generate", missing, "-o", tmp_path / "m.vtp"], lambda: smsm.generate(missing))


def test_missing_and_corrupt_model_files(tmp_path):
    missing = tmp_path / "none.vtp"
    same_error(["info", missing], lambda: smsm.Model.load(missing))
    corrupt = tmp_path / "corrupt.vtp"
    corrupt.write_bytes(b"<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\">\x00\x01 truncated")
    message = same_error(["info", corrupt], lambda: smsm.Model.load(corrupt))
    assert "corrupt.vtp" in message


def test_empty_segmentation(data, tmp_path):
    sample = nibabel.load(data / "sample" / "segmentation.nii.gz")
    empty = nibabel.Nifti1Image(np.zeros(sample.shape, np.uint8), sample.affine)
    path = tmp_path / "empty.nii.gz"
    nibabel.save(empty, path)
    message = same_error(["generate", path, "-o", tmp_path / "m.vtp"], lambda: smsm.generate(empty))
    with pytest.raises(RuntimeError) as error:
        smsm.generate(np.zeros(sample.shape), spacing=2.0)
    assert str(error.value) == message


def test_unknown_label(data, tmp_path):
    path = data / "sample" / "segmentation.nii.gz"
    message = same_error(["generate", path, "--label", "5", "-o", tmp_path / "m.vtp"],
                         lambda: smsm.generate(nibabel.load(path), label=5))
    assert "label 5" in message


def test_image_that_is_not_3d(data, model, tmp_path):
    flat = nibabel.Nifti1Image(np.ones((16, 16), np.float32), np.eye(4))
    path = tmp_path / "flat.nii.gz"
    nibabel.save(flat, path)
    same_error(["segment", data / "model.vtp", path, "-o", tmp_path / "out.nii.gz"],
               lambda: smsm.segment(model, path))
    with pytest.raises(ValueError, match="3D"):
        smsm.segment(model, flat)


def test_too_few_landmarks(data, model, patient, tmp_path):
    points = tmp_path / "three.csv"
    points.write_text("0,0,0\n10,0,0\n0,10,0\n")
    same_error(["segment", data / "model.vtp", data / "patient" / "image.nii.gz", "-o", tmp_path / "o.nii.gz",
                "--landmarks", points, points], lambda: smsm.segment(model, patient, landmarks=(points, points)))
    arrays = np.array([[0.0, 0, 0], [10, 0, 0], [0, 10, 0]])
    with pytest.raises(RuntimeError, match="landmark"):
        smsm.segment(model, patient, landmarks=(arrays, arrays))
    with pytest.raises(ValueError, match="pairs"):
        smsm.segment(model, patient, landmarks=(arrays, arrays[:2]))


def test_bad_transform_file(data, model, patient, tmp_path):
    transform = tmp_path / "bad.tfm"
    transform.write_text("#Insight Transform File V1.0\nTransform: AffineTransform_double_3_3\nParameters: 1 2\n")
    same_error(["segment", data / "model.vtp", data / "patient" / "image.nii.gz", "-o", tmp_path / "o.nii.gz",
                "--initial-transform", transform], lambda: smsm.segment(model, patient, initial_transform=transform))
    with pytest.raises(ValueError, match="4 x 4"):
        smsm.segment(model, patient, initial_transform=np.eye(3))
    with pytest.raises(ValueError, match="last row"):
        smsm.segment(model, patient, initial_transform=np.ones((4, 4)))


def test_model_file_name_must_end_in_vtp(model, tmp_path):
    with pytest.raises(RuntimeError, match="vtp"):
        model.save(tmp_path / "model.txt")


@pytest.mark.parametrize("params, match", [
    ({"sensor_spacing": -1.0}, "sensor_spacing"),
    ({"preset": "liver"}, "preset"),
    ({"inner": "foo"}, "inner"),
    ({"prune_factor": 0.5}, "prune_factor"),
    ({"polarity": 2}, "polarity"),
    ({"surface_faces": 10.5}, "surface_faces"),
    ({"no_surface": "yes"}, "no_surface"),
    ({"sensor_spacng": 4.0}, "unknown parameter 'sensor_spacng'"),
    ({"threads": -1}, "threads"),
])
def test_generate_parameters_out_of_range(data, params, match):
    with pytest.raises(ValueError, match=match):
        smsm.generate(data / "sample" / "segmentation.nii.gz", **params)


@pytest.mark.parametrize("params, match", [
    ({"iterations": -1}, "iterations"),
    ({"time_step": 0.0}, "time_step"),
    ({"profile_correlation": 1.0}, "profile_correlation"),
    ({"frame": "body"}, "frame"),
    ({"damping": float("nan")}, "damping"),
    ({"spacing": 1.0}, "NumPy arrays only"),
    ({"contour_wieght": 1.0}, "unknown parameter"),
])
def test_segment_parameters_out_of_range(model, patient, params, match):
    with pytest.raises(ValueError, match=match):
        smsm.segment(model, patient, **params)


@pytest.mark.parametrize("array, kwargs, error", [
    (np.zeros((4, 4, 4, 2)), {"spacing": 1.0}, ValueError),
    (np.zeros((4, 4)), {"spacing": 1.0}, ValueError),
    (np.zeros((0, 4, 4)), {"spacing": 1.0}, ValueError),
    (np.zeros((4, 4, 4), complex), {"spacing": 1.0}, ValueError),
    (np.full((4, 4, 4), np.nan), {"spacing": 1.0}, ValueError),
    (np.array([["a"]]), {"spacing": 1.0}, ValueError),
    (np.zeros((4, 4, 4)), {}, ValueError),
    (np.zeros((4, 4, 4)), {"spacing": (1.0, 0.0, 1.0)}, ValueError),
    (np.zeros((4, 4, 4)), {"spacing": (1.0, 1.0)}, ValueError),
    (np.zeros((4, 4, 4)), {"spacing": 1.0, "direction": np.zeros((3, 3))}, ValueError),
    (np.zeros((4, 4, 4)), {"spacing": 1.0, "direction": np.eye(2)}, ValueError),
    (np.zeros((4, 4, 4)), {"spacing": 1.0, "origin": (0.0, np.inf, 0.0)}, ValueError),
    ([[[1.0]]], {"spacing": 1.0}, TypeError),
])
def test_bad_arrays_raise_and_never_crash(model, array, kwargs, error):
    with pytest.raises(error):
        smsm.segment(model, array, **kwargs)
    with pytest.raises(error):
        smsm.generate(array, **kwargs)


def test_bad_nibabel_images(model, patient):
    sheared = patient.affine.copy()
    sheared[0, 1] = 1.0
    with pytest.raises(ValueError, match="shear"):
        smsm.segment(model, nibabel.Nifti1Image(voxels(patient), sheared))
    with pytest.raises(ValueError, match="3D"):
        smsm.segment(model, nibabel.Nifti1Image(np.zeros((4, 4, 4, 2), np.float32), np.eye(4)))


def test_grids_of_segmentation_and_image_must_agree(data):
    segmentation = nibabel.load(data / "sample" / "segmentation.nii.gz")
    image = nibabel.load(data / "sample" / "image.nii.gz")
    shifted = image.affine.copy()
    shifted[:3, 3] += 5.0
    moved = nibabel.Nifti1Image(voxels(image), shifted)
    with pytest.raises(ValueError, match="grid"):
        smsm.generate(segmentation, moved)
    with pytest.raises(ValueError, match="grid"):
        smsm.generate(voxels(segmentation), voxels(image)[:10], spacing=1.0)


def test_phantom_parameters(model):
    with pytest.raises(ValueError, match="ventricle phantom only"):
        smsm.phantom("cartilage", size=16, defect=0.2)
    with pytest.raises(ValueError, match="cartilage phantom only"):
        smsm.phantom("lv", size=16, gaps=2)
    with pytest.raises(ValueError, match="size"):
        smsm.phantom(size=2000)
    # Refused up front with the command line's range (the library's table), not by the phantom maker.
    with pytest.raises(ValueError, match=r"scale: -1 is out of range; give a number in \(0, 100\]"):
        smsm.phantom(size=16, scale=-1.0)
    with pytest.raises(ValueError, match="kind"):
        smsm.phantom("liver")


def nonfinite_variants(tmp_path):
    """NIfTI files with NaN, infinite or beyond-float32 voxels, in float32, float64 and scaled int16, each with the
    number of such voxels."""
    affine = np.diag([2.0, 2.0, 2.0, 1.0])
    base = np.zeros((12, 12, 12), np.float32)
    base[3:9, 3:9, 3:9] = 1.0
    variants = []
    for name, dtype, value, count in [("nan32", np.float32, np.nan, 3), ("inf32", np.float32, np.inf, 1),
                                      ("big64", np.float64, 1e39, 2), ("nan64", np.float64, np.nan, 4)]:
        # nibabel writes NaN as 0: the values are patched into the voxel bytes of the file it wrote.
        plain = tmp_path / f"{name}.nii"
        nibabel.save(nibabel.Nifti1Image(base.astype(dtype), affine), plain)
        raw = bytearray(plain.read_bytes())
        voxels_of_file = np.frombuffer(raw, dtype=dtype, offset=352)
        patched = voxels_of_file.copy()
        patched[[5, 700, 1000, 1500][:count]] = value
        raw[352:] = patched.tobytes()
        plain.write_bytes(bytes(raw))
        packed = tmp_path / f"{name}.nii.gz"
        packed.write_bytes(gzip.compress(bytes(raw)))
        variants += [(plain, count), (packed, count)]
    scaled = nibabel.Nifti1Image(np.where(base > 0, 4, 1).astype(np.int16), affine)
    scaled.header.set_slope_inter(1e38, 0.0)  # 4e38 is beyond float32's range
    path = tmp_path / "scaled16.nii"
    nibabel.save(scaled, path)
    variants.append((path, 216))
    return variants


def test_nonfinite_voxels_are_refused_with_their_count(data, model, tmp_path):
    """A file path, a nibabel image and a NumPy array with NaN, infinite or beyond-float32 voxels are refused with
    the count, with the message of the command line, never read as 0 or handed to the placement."""
    for path, count in nonfinite_variants(tmp_path):
        phrase = f" {count} of its 1728 voxels {'is' if count == 1 else 'are'} not finite"
        message = same_error(["segment", data / "model.vtp", path, "-o", tmp_path / "out.nii.gz"],
                             lambda: smsm.segment(model, path))
        assert phrase in message, message
        same_error(["generate", path, "-o", tmp_path / "m.vtp"], lambda: smsm.generate(path))
        same_error(["evaluate", path, path], lambda: smsm.evaluate(path, path))
        with pytest.raises(RuntimeError, match=phrase):
            smsm.read_image(path)
        loaded = nibabel.load(path)
        with pytest.raises(ValueError) as error:
            smsm.segment(model, loaded)
        assert str(error.value) == message
        with pytest.raises(ValueError) as error:
            smsm.generate(data / "sample" / "segmentation.nii.gz", image=loaded)
        assert str(error.value) == message
        with pytest.raises(ValueError, match=phrase):
            smsm.segment(model, np.asarray(loaded.dataobj), spacing=2.0)
        with pytest.raises(ValueError, match=phrase):
            smsm.evaluate(np.asarray(loaded.dataobj), np.asarray(loaded.dataobj), spacing=2.0)
    assert not list(tmp_path.glob(".smsm-*")) and not (tmp_path / "out.nii.gz").exists()
