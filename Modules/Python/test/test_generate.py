"""smsm.generate: the model of `smsm generate` for the same parameters, from every kind of input."""
import numpy as np
import nibabel
import pytest

import smsm
from conftest import SIZE, SPACING, run_cli, voxels


def same_model(a, b):
    for name in ("masses", "springs", "faces", "mass_groups", "rest_lengths", "target_intensities", "normals"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.group_names == b.group_names


@pytest.mark.parametrize("cli_options, params", [
    (["--sensor-spacing", "6", "--surface-edge", "5", "--inner", "fill", "--no-appearance"],
     {"sensor_spacing": 6.0, "surface_edge": 5.0, "inner": "fill", "no_appearance": True}),
    (["--preset", "ventricle", "--frame", "world", "--polarity", "1", "--prune-factor", "2.5", "--tolerance", "3"],
     {"preset": "ventricle", "frame": "world", "polarity": 1, "prune_factor": 2.5, "tolerance": 3.0}),
    (["--no-surface", "--intensity", "40", "--min-component", "50"],
     {"no_surface": True, "intensity": 40.0, "min_component": 50.0}),
])
def test_parameters_give_the_model_of_the_cli(data, tmp_path, cli_options, params):
    segmentation = data / "sample" / "segmentation.nii.gz"
    image = data / "sample" / "image.nii.gz"
    run_cli("generate", segmentation, "--image", image, "-o", tmp_path / "cli.vtp", *cli_options)
    cli = smsm.Model.load(tmp_path / "cli.vtp")
    python = smsm.generate(nibabel.load(segmentation), nibabel.load(image), **params)
    same_model(python, cli)
    assert python.generation_parameters == cli.generation_parameters


def test_label_image(data, tmp_path):
    regions = data / "sample" / "regions.nii.gz"  # 1 wall, 2 blood pool
    run_cli("generate", regions, "--label", "2", "-o", tmp_path / "pool.vtp")
    python = smsm.generate(regions, label=2)
    same_model(python, smsm.Model.load(tmp_path / "pool.vtp"))
    assert python.generation_parameters["generator.segmentation_file"] == str(regions)
    # The blood pool is the ellipsoid of semi-axes (16, 16, 32) mm around the origin, cut at the base.
    extent = python.masses.max(axis=0) - python.masses.min(axis=0)
    assert np.all(extent[:2] > 20.0) and np.all(extent[:2] < 34.0)


def test_arrays_with_lps_grid_and_threads(data, model):
    segmentation = nibabel.load(data / "sample" / "segmentation.nii.gz")
    image = nibabel.load(data / "sample" / "image.nii.gz")
    origin = -(SIZE - 1) * SPACING / 2.0
    from_arrays = smsm.generate(voxels(segmentation) > 0, voxels(image), preset="ventricle", spacing=SPACING,
                                origin=(origin,) * 3)
    same_model(from_arrays, model)
    one_thread = smsm.generate(segmentation, image, preset="ventricle", threads=1)
    same_model(one_thread, model)


def test_phantom_equals_the_cli_phantom(data):
    sample = smsm.phantom("lv", size=SIZE, spacing=SPACING)
    cli = nibabel.load(data / "sample" / "image.nii.gz")
    assert np.array_equal(voxels(sample.image), voxels(cli))
    np.testing.assert_allclose(sample.image.affine, cli.affine, atol=1e-6)
    assert np.array_equal(voxels(sample.segmentation), voxels(nibabel.load(data / "sample" / "segmentation.nii.gz")))
    assert sample.landmarks.shape == (6, 3) and len(sample.landmark_names) == 6
    assert sample.parameters["kind"] == "ventricle"
