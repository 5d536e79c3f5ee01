"""Several structures at once: smsm.generate(labels=[...]) and a label map out of smsm.segment."""
import nibabel
import numpy as np
import pytest

import smsm
from conftest import cli_error, run_cli, voxels


def phantom(shift=(0.0, 0.0, 0.0), scale=1.0, noise=4.0, seed=1):
    """Three touching structures (labels 11, 12, 13: an ellipsoid cut in three), as in the C++ tests'
    itkSMSMStructureSetPhantom.h; 1 mm voxels, returns (labels, image) as nibabel images."""
    shape = (56, 40, 40)
    i, j, k = np.meshgrid(*[np.arange(n, dtype=float) for n in shape], indexing="ij")
    x = (i - 27.5 - shift[0]) / scale
    y = (j - 19.5 - shift[1]) / scale
    z = (k - 19.5 - shift[2]) / scale
    inside = x * x / 289.0 + y * y / 100.0 + z * z / 49.0 <= 1.0
    labels = np.where(inside, np.where(x < -5.0, 11, np.where(x < 5.0, 12, 13)), 0).astype(np.float32)
    intensity = {0: 20.0, 11: 100.0, 12: 160.0, 13: 220.0}
    image = np.vectorize(intensity.get)(labels).astype(np.float32)
    image += np.random.default_rng(seed).normal(0.0, noise, shape).astype(np.float32)
    affine = np.diag([-1.0, -1.0, 1.0, 1.0])  # LPS identity, as ITK writes it
    return nibabel.Nifti1Image(labels, affine), nibabel.Nifti1Image(image, affine)


def per_label_dice(result, truth, label):
    a = voxels(result) == label
    b = voxels(truth) == label
    return 2.0 * np.logical_and(a, b).sum() / (a.sum() + b.sum())


@pytest.fixture(scope="module")
def structure_set():
    labels, image = phantom()
    return smsm.generate(labels, image, labels=[11, 12, 13])


def test_generate_labels_gives_one_model_with_the_structures(structure_set, tmp_path):
    details = structure_set.generation_details
    assert [s["label"] for s in details["structures"]] == [11, 12, 13]
    assert all(s["contacts"] > 0 for s in details["structures"])
    # The file of the package is the program's: `smsm info` lists the structures.
    structure_set.save(tmp_path / "set.vtp")
    info = run_cli("info", tmp_path / "set.vtp", quiet=False).stdout
    assert "structures: 3" in info and "structure 13:" in info


def test_segment_gives_a_label_map_with_the_sample_values(structure_set, tmp_path):
    truth, image = phantom(shift=(2.0, -1.0, 1.5), scale=1.04, seed=2)
    result = smsm.segment(structure_set, image)
    seg = voxels(result.segmentation)
    assert seg.dtype == np.uint16 and seg.shape == image.shape
    assert set(np.unique(seg)) == {0, 11, 12, 13}
    np.testing.assert_array_equal(result.segmentation.affine, image.affine)
    assert [s["label"] for s in result.structures] == [11, 12, 13]
    for s in result.structures:
        assert s["voxels"] == int((seg == s["label"]).sum())
        assert 0.0 <= s["quality"]["score"] <= 1.0
        assert per_label_dice(result.segmentation, truth, s["label"]) > 0.88, s
    assert result.quality["score"] == min(s["quality"]["score"] for s in result.structures)
    # smsm.evaluate compares the two label maps label by label.
    evaluation = smsm.evaluate(truth, result.segmentation)
    per_label = {int(e["label"]): e for e in evaluation["per_label"]}
    assert set(per_label) == {11, 12, 13}
    for label in (11, 12, 13):
        assert per_label[label]["dice"] == pytest.approx(per_label_dice(result.segmentation, truth, label), abs=1e-6)
    # The same voxels as the program.
    image_file = tmp_path / "image.nii.gz"
    nibabel.save(image, image_file)
    structure_set.save(tmp_path / "set.vtp")
    run_cli("segment", tmp_path / "set.vtp", image_file, "-o", tmp_path / "cli.nii.gz")
    assert np.array_equal(voxels(nibabel.load(tmp_path / "cli.nii.gz")), seg)


def test_bad_labels_raise_value_and_runtime_errors(tmp_path):
    labels, image = phantom(noise=0.0)
    with pytest.raises(ValueError, match="at least two labels"):
        smsm.generate(labels, labels=[11])
    with pytest.raises(ValueError, match="not both"):
        smsm.generate(labels, label=11, labels=[11, 12])
    with pytest.raises(ValueError, match="not a whole number"):
        smsm.generate(labels, labels=[11, 2.5])
    with pytest.raises(ValueError, match="out of range"):
        smsm.generate(labels, labels=[11, 0])
    with pytest.raises(ValueError, match="exclude each other"):
        smsm.generate(labels, labels=[11, 12], all_labels=True)
    with pytest.raises(ValueError, match="applies with all_labels"):
        smsm.generate(labels, min_volume=5)
    with pytest.raises(ValueError, match="given twice"):
        smsm.generate(labels, labels=[11, 11])
    with pytest.raises(ValueError, match="list of numbers"):
        smsm.generate(labels, labels="11,12")
    # What the library refuses: the program's message.
    with pytest.raises(RuntimeError, match="label 99") as raised:
        smsm.generate(labels, labels=[11, 99])
    nibabel.save(labels, tmp_path / "labels.nii.gz")
    line = cli_error("generate", tmp_path / "labels.nii.gz", "--labels", "11,99", "-o", tmp_path / "set.vtp")
    assert str(raised.value) == line
    with pytest.raises(RuntimeError, match="not a label"):
        smsm.generate(phantom()[1], labels=[11, 12])
