"""Examples/segment_with_nibabel.py segments the demo patient (on a coarser grid, to stay fast)."""
import os
import re
import subprocess
import sys

import nibabel
import numpy as np

from conftest import SIZE, SPACING, dice

SOURCE_DIR = os.environ.get("SMSM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..", ".."))


def test_example_segments_the_demo_patient(tmp_path):
    script = os.path.join(SOURCE_DIR, "Examples", "segment_with_nibabel.py")
    result = subprocess.run([sys.executable, script, "-o", str(tmp_path), "--size", str(SIZE), "--spacing",
                             str(SPACING)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    printed = float(re.search(r"Dice (\d\.\d+)", result.stdout).group(1))
    segmentation = nibabel.load(tmp_path / "segmentation.nii.gz")
    truth = nibabel.load(tmp_path / "patient-truth.nii.gz")
    np.testing.assert_array_equal(segmentation.affine, truth.affine)
    measured = dice(np.asarray(segmentation.dataobj), np.asarray(truth.dataobj))
    assert abs(measured - printed) < 0.0006
    assert measured > 0.9
    assert (tmp_path / "model.vtp").exists() and (tmp_path / "deformed-model.vtp").exists()


def test_label_map_example_segments_three_structures_in_one_call(tmp_path):
    script = os.path.join(SOURCE_DIR, "Examples", "segment_label_map.py")
    result = subprocess.run([sys.executable, script, "-o", str(tmp_path)], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    printed = {int(m.group(1)): float(m.group(2)) for m in re.finditer(r"label (\d+): Dice (\d\.\d+)", result.stdout)}
    assert set(printed) == {11, 12, 13}
    labels = np.asarray(nibabel.load(tmp_path / "patient-labels.nii.gz").dataobj)
    truth = np.asarray(nibabel.load(tmp_path / "patient-truth.nii.gz").dataobj)
    assert set(np.unique(labels).tolist()) == {0, 11, 12, 13}
    for label, value in printed.items():
        assert abs(dice(labels == label, truth == label) - value) < 0.0006
        assert value > 0.88, (label, value)
