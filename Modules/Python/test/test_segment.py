"""smsm.segment: the same voxels as `smsm segment`, images in every form, RAS/LPS, placement, progress."""
import json

import numpy as np
import nibabel
import pytest

import smsm
from conftest import SIZE, SPACING, dice, run_cli, voxels


def cli_segment(data, image, tmp_path, *extra):
    out = tmp_path / "cli.nii.gz"
    run_cli("segment", data / "model.vtp", image, "-o", out, *extra)
    return voxels(nibabel.load(out))


def test_nibabel_image_gives_the_voxels_of_the_cli(data, patient, truth, tmp_path):
    cli = cli_segment(data, data / "patient" / "image.nii.gz", tmp_path)
    result = smsm.segment(smsm.Model.load(data / "model.vtp"), patient)
    seg = voxels(result.segmentation)
    assert seg.dtype == np.uint8 and seg.shape == patient.shape
    assert np.array_equal(seg, cli)
    np.testing.assert_array_equal(result.segmentation.affine, patient.affine)
    assert result.converged and 50 < result.iterations < 1000
    assert dice(seg, voxels(truth)) > 0.9
    assert result.model.springs.shape == result.model.springs.shape
    assert not np.array_equal(result.model.masses, smsm.Model.load(data / "model.vtp").masses)


def test_file_written_by_nibabel_gives_the_voxels_of_the_cli(data, patient, tmp_path):
    # An oblique grid (rotated 12 degrees about the RAS z axis through the volume's centre), written by nibabel.
    angle = np.radians(12.0)
    rotation = np.eye(4)
    rotation[:2, :2] = [[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]]
    oblique = nibabel.Nifti1Image(voxels(patient).astype(np.float32), rotation @ patient.affine)
    path = tmp_path / "oblique.nii.gz"
    nibabel.save(oblique, path)
    cli = cli_segment(data, path, tmp_path)
    python = smsm.segment(data / "model.vtp", nibabel.load(path))
    assert np.array_equal(voxels(python.segmentation), cli)
    assert voxels(python.segmentation).sum() > 1000


def test_path_and_array_inputs_give_the_same_voxels(data, model, patient):
    from_nibabel = voxels(smsm.segment(model, patient).segmentation)
    from_path = smsm.segment(model, data / "patient" / "image.nii.gz")
    assert np.array_equal(voxels(from_path.segmentation), from_nibabel)
    np.testing.assert_allclose(from_path.segmentation.affine, patient.affine, atol=1e-6)
    # The phantom's grid in ITK's LPS terms: centred on the origin, identity direction.
    origin = -(SIZE - 1) * SPACING / 2.0
    from_array = smsm.segment(model, voxels(patient), spacing=SPACING, origin=(origin, origin, origin),
                              direction=np.eye(3))
    assert np.array_equal(voxels(from_array.segmentation), from_nibabel)
    np.testing.assert_allclose(from_array.segmentation.affine, patient.affine, atol=1e-6)


def flip(image, axes):
    """The same physical image with the given array axes stored reversed, and its affine adjusted."""
    data = voxels(image)
    affine = image.affine.copy()
    for axis in axes:
        data = np.flip(data, axis)
        reverse = np.eye(4)
        reverse[axis, axis] = -1.0
        reverse[axis, 3] = image.shape[axis] - 1
        affine = affine @ reverse
    return nibabel.Nifti1Image(np.ascontiguousarray(data), affine)


@pytest.mark.parametrize("axes", [(0,), (2,), (0, 1)])
def test_reversed_axes_give_the_same_physical_result(model, patient, truth, axes):
    reference = smsm.segment(model, patient, placement="rest")
    flipped = flip(patient, axes)
    result = smsm.segment(model, flipped, placement="rest")
    np.testing.assert_array_equal(result.segmentation.affine, flipped.affine)
    back = np.flip(voxels(result.segmentation), axes)
    assert dice(back, voxels(reference.segmentation)) > 0.995
    assert dice(back, voxels(truth)) == pytest.approx(dice(voxels(reference.segmentation), voxels(truth)), abs=0.01)
    assert np.abs(result.model.masses - reference.model.masses).max() < 0.05  # mm
    # Control: the reversed voxels with the original affine are another physical image (the organ mirrored about
    # the grid's centre), and the deformed model lands elsewhere.
    wrong = smsm.segment(model, nibabel.Nifti1Image(voxels(flipped), patient.affine), placement="rest")
    assert np.linalg.norm(wrong.model.masses - reference.model.masses, axis=1).mean() > 2.0  # mm


def test_closest_canonical_orientation_gives_the_same_physical_result(model, patient):
    canonical = nibabel.as_closest_canonical(patient)  # ITK's LPS grid seen from RAS: i and j reversed
    assert nibabel.aff2axcodes(canonical.affine) == ("R", "A", "S")
    assert nibabel.aff2axcodes(patient.affine) == ("L", "P", "S")
    reference = voxels(smsm.segment(model, patient, placement="rest").segmentation)
    result = voxels(smsm.segment(model, canonical, placement="rest").segmentation)
    assert dice(np.flip(result, (0, 1)), reference) > 0.99


def test_transform_file_and_matrix_match_the_cli(data, model, patient, tmp_path):
    transform = tmp_path / "shift.tfm"
    transform.write_text("#Insight Transform File V1.0\n#Transform 0\nTransform: TranslationTransform_double_3_3\n"
                         "Parameters: 2 -1.5 1\nFixedParameters:\n")
    cli = cli_segment(data, data / "patient" / "image.nii.gz", tmp_path, "--initial-transform", transform,
                      "--iterations", 0)
    from_file = smsm.segment(model, patient, initial_transform=transform, iterations=0)
    matrix = np.eye(4)
    matrix[:3, 3] = [2.0, -1.5, 1.0]
    from_matrix = smsm.segment(model, patient, initial_transform=matrix, iterations=0)
    assert from_file.iterations == 0
    assert np.array_equal(voxels(from_file.segmentation), cli)
    assert np.array_equal(voxels(from_matrix.segmentation), cli)
    np.testing.assert_allclose(from_matrix.model.masses, model.masses + [2.0, -1.5, 1.0], atol=1e-9)


def test_landmarks_as_files_and_arrays_match_the_cli(data, model, patient, tmp_path):
    sample = smsm.phantom(size=SIZE, spacing=SPACING)
    other = smsm.phantom(size=SIZE, spacing=SPACING, seed=7, scale=1.1, rotate=10, rotate_axis=(1, 1, 0),
                         translate=(4, 0, 0), deform=2, defect=0.25)
    # The Python phantom is the CLI's, voxel for voxel.
    assert np.array_equal(voxels(other.image), voxels(patient))
    files = []
    for name, points in (("model", sample.landmarks), ("image", other.landmarks)):
        files.append(tmp_path / f"{name}.csv")
        files[-1].write_text("x,y,z\n" + "".join(f"{x!r},{y!r},{z!r}\n" for x, y, z in points))
    cli = cli_segment(data, data / "patient" / "image.nii.gz", tmp_path, "--landmarks", *files)
    from_files = smsm.segment(model, patient, landmarks=tuple(files))
    from_arrays = smsm.segment(model, patient, landmarks=(sample.landmarks, other.landmarks))
    assert np.array_equal(voxels(from_files.segmentation), cli)
    assert np.array_equal(voxels(from_arrays.segmentation), cli)


def test_parameters_reach_the_filter(model, patient):
    placed = smsm.segment(model, patient, iterations=0, placement="rest")
    assert placed.iterations == 0
    np.testing.assert_array_equal(placed.model.masses, model.masses)
    capped = smsm.segment(model, patient, iterations=20, frame="world", absolute_size=True, placement="rest")
    assert capped.iterations == 20 and not capped.converged and capped.torsion_frame == "world"
    assert any("iteration" in w for w in capped.warnings)


def test_progress_is_called_with_fractions(model, patient):
    fractions = []
    smsm.segment(model, patient, progress=fractions.append)
    assert len(fractions) > 20
    assert all(0.0 <= f <= 1.0 for f in fractions)
    assert fractions == sorted(fractions) and fractions[-1] == 1.0


def test_progress_of_generate(data):
    fractions = []
    smsm.generate(data / "sample" / "segmentation.nii.gz", progress=lambda f: fractions.append(f))
    assert len(fractions) > 3 and fractions[-1] == 1.0
    assert all(0.0 <= f <= 1.0 for f in fractions)


def test_progress_gives_the_fraction_and_the_stage(data, model, patient, capsys):
    calls = []
    smsm.segment(model, patient, progress=lambda fraction, stage: calls.append((fraction, stage)))
    stages = [stage for _, stage in calls]
    # The stages in their order, each where its fractions are.
    assert stages[0] == "placement" and "adaptation" in stages and stages[-1] == "voxelisation"
    assert [s for i, s in enumerate(stages) if i == 0 or stages[i - 1] != s] == ["placement", "adaptation",
                                                                                  "voxelisation"]
    assert all((f < 0.1) == (s == "placement") for f, s in calls)
    steps = []
    smsm.generate(data / "sample" / "segmentation.nii.gz", data / "sample" / "image.nii.gz",
                  progress=lambda fraction, step: steps.append(step))
    for step in ("region marking", "sensor thinning (object)", "surface mesh", "assembly"):
        assert step in steps, steps
    # progress=print prints the fraction and the stage, not bare numbers.
    smsm.segment(model, patient, iterations=5, progress=print)
    lines = capsys.readouterr().out.splitlines()
    assert lines and all(len(line.split(" ", 1)) == 2 for line in lines), lines[:5]
    assert lines[-1] == "1.0 voxelisation", lines[-1]


def test_itk_warnings_become_python_warnings_not_raw_text(data, capfd):
    # Without a sample image the generator warns through ITK (itkWarningMacro): a Python warning of one line,
    # and nothing of ITK's own text (source path, line, address) on the terminal.
    capfd.readouterr()
    with pytest.warns(smsm.SMSMWarning, match="^No sample intensity image") as caught:
        smsm.generate(data / "sample" / "segmentation.nii.gz")
    texts = [str(w.message) for w in caught if "intensity image" in str(w.message)]
    assert len(texts) == 1 and "\n" not in texts[0] and "0x" not in texts[0] and ".hxx" not in texts[0], texts
    err = capfd.readouterr().err
    assert "WARNING: In" not in err and ".hxx" not in err, err
    # The command line says the same in one line of its own.
    cli = run_cli("generate", data / "sample" / "segmentation.nii.gz", "-o", data / "no-image-model.vtp",
                  quiet=False)
    assert "WARNING: In" not in cli.stderr and ".hxx" not in cli.stderr, cli.stderr
    assert "smsm: warning: " + texts[0] in cli.stderr.splitlines(), cli.stderr


def test_exception_in_progress_stops_and_is_raised(model, patient):
    calls = []

    def progress(fraction):
        calls.append(fraction)
        if fraction > 0.12:  # during the adaptation (iteration 25 of 1000), whatever its length
            raise ZeroDivisionError("stop here")

    with pytest.raises(ZeroDivisionError, match="stop here"):
        smsm.segment(model, patient, progress=progress, placement="rest")
    assert calls[-1] < 0.2
    with pytest.raises(TypeError):
        smsm.segment(model, patient, progress=3)


def test_the_model_places_itself_by_default(model, patient, truth):
    # The model carries a placement image, so it places itself, as `smsm segment` does; the transform it found,
    # given back as the initial transform, starts the adaptation at the same place.
    assert model.info()["placement_image"]["bytes"] > 0
    placed = smsm.segment(model, patient)
    assert placed.placement == "auto"
    found = placed.automatic_placement
    assert found["transform"].shape == (4, 4) and np.array_equal(found["transform"][3], [0, 0, 0, 1])
    assert found["overlap"] > 0.9 and found["mutual_information"] > found["rest_mutual_information"]
    assert dice(voxels(placed.segmentation), voxels(truth)) > 0.9
    again = smsm.segment(model, patient, initial_transform=found["transform"], iterations=0)
    start = smsm.segment(model, patient, iterations=0)
    np.testing.assert_allclose(again.model.masses, start.model.masses, atol=1e-6)
    rest = smsm.segment(model, patient, placement="rest", iterations=0)
    assert rest.placement == "rest" and rest.automatic_placement is None
    np.testing.assert_array_equal(rest.model.masses, model.masses)
    with pytest.raises(ValueError, match="placement"):
        smsm.segment(model, patient, placement="auto", initial_transform=np.eye(4))
    with pytest.raises(ValueError, match="placement_affine"):
        smsm.segment(model, patient, placement="rest", placement_affine=True)


def test_quality_and_status_are_reported_as_by_the_cli(data, model, patient, tmp_path):
    import json
    result = smsm.segment(model, patient)
    quality = result.quality
    assert result.status == "converged"
    assert 0.0 <= quality["score"] <= 1.0 and quality["review"] == (quality["score"] < quality["review_threshold"])
    assert not quality["review"], quality
    for key in ("confident_contour_share", "strain", "scale_change", "drift", "anatomy_match", "model_fidelity", "reasons"):
        assert key in quality
    per_mass = result.model.mass_quality
    assert per_mass.shape == (len(result.model.masses),) and per_mass.min() >= 0.0 and per_mass.max() <= 1.0
    assert smsm.Model.load(data / "model.vtp").mass_quality is None
    # The deformed model keeps its per-mass quality through a file.
    path = tmp_path / "deformed.vtp"
    result.model.save(path)
    np.testing.assert_allclose(smsm.Model.load(path).mass_quality, per_mass, atol=1e-6)
    cli = json.loads(run_cli("segment", data / "model.vtp", data / "patient" / "image.nii.gz", "-o",
                             tmp_path / "cli.nii.gz", "--json", quiet=False).stdout)
    assert cli["status"] == result.status
    assert abs(cli["quality"]["score"] - quality["score"]) < 1e-6
    # Warnings are a list of lines, as in Python; outputs not asked for are null.
    assert cli["warnings"] == result.warnings
    assert cli["output_model"] is None and cli["output_transform"] is None
    # The placement's mutual information has the sign and name the text and Python use (higher is better).
    found = cli["automatic_placement"]
    assert "metric" not in found and found["mutual_information"] > 0.0
    # (The command line's model is its own file's, so the values agree to the placement's tolerance only.)
    assert abs(found["mutual_information"] - result.automatic_placement["mutual_information"]) < 1e-2
    placed = smsm.segment(model, patient, iterations=0)
    assert placed.status == "placed only" and not placed.converged


def test_evaluate_a_label_of_a_label_map_as_the_cli_does(data):
    regions = data / "sample" / "regions.nii.gz"  # 1 wall, 2 blood pool
    wall = data / "sample" / "segmentation.nii.gz"  # binary: the wall
    with pytest.warns(smsm.SMSMWarning, match="reference has 2 labels \\(1, 2\\) but the segmentation is a binary"):
        whole = smsm.evaluate(regions, wall)
    assert whole["dice"] < 1.0 and whole["label"] is None and len(whole["warnings"]) == 1
    one = smsm.evaluate(regions, wall, label=1)
    assert one["dice"] == 1.0 and one["label"] == 1.0 and one["warnings"] == [] and one["per_label"] == []
    cli = json.loads(run_cli("--json", "evaluate", regions, wall, "--label", 1).stdout)
    for key in ("dice", "hausdorff95_mm", "reference_voxels", "label", "per_label", "warnings"):
        assert cli[key] == one[key], key
    maps = smsm.evaluate(regions, nibabel.load(regions))
    assert [entry["label"] for entry in maps["per_label"]] == [1.0, 2.0]
    assert all(entry["dice"] == 1.0 for entry in maps["per_label"])
    with pytest.raises(RuntimeError, match="Label 5 is not in the reference, which has 2 labels \\(1, 2\\)"):
        smsm.evaluate(regions, wall, label=5)
    with pytest.raises(ValueError, match="label"):
        smsm.evaluate(regions, wall, label=1.5)
