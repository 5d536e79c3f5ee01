"""Shared data of the Python tests: small ventricle phantoms (a sample and another patient), written as NIfTI
files by the smsm program (ITK's writer), and the model generated from the sample."""
import json
import os
import subprocess

import nibabel
import numpy as np
import pytest

import smsm

# Small enough to keep every file of tests within seconds: 64^3 voxels of 2.25 mm (the demo's 96^3 of 1.5 mm
# covers the same 144 mm).
SIZE = 64
SPACING = 2.25


def smsm_executable():
    """The smsm program of this build (set by CTest), or the one on PATH."""
    return os.environ.get("SMSM_EXECUTABLE", "smsm")


def run_cli(*args, check=True, quiet=True):
    """Runs `smsm [-q] ARGS`; returns the completed process."""
    options = ["-q"] if quiet else []
    result = subprocess.run([smsm_executable(), *options, *map(str, args)], capture_output=True, text=True)
    if check and result.returncode != 0:
        raise AssertionError(f"smsm {' '.join(map(str, args))} failed: {result.stderr}")
    return result


def cli_error(*args):
    """The one-line message `smsm ARGS` prints for a runtime error (exit code 1), without 'smsm: error: '."""
    result = run_cli(*args, check=False)
    assert result.returncode == 1, result.stderr
    line = result.stderr.strip()
    assert line.startswith("smsm: error: "), line
    return line[len("smsm: error: "):]


def voxels(image):
    return np.asarray(image.dataobj)


def dice(a, b):
    a = np.asarray(a) != 0
    b = np.asarray(b) != 0
    return 2.0 * np.logical_and(a, b).sum() / (a.sum() + b.sum())


@pytest.fixture(scope="session")
def data(tmp_path_factory):
    """Phantoms written by `smsm phantom` (sample/ and patient/) and the CLI's model of the sample."""
    root = tmp_path_factory.mktemp("smsm-data")
    run_cli("phantom", "lv", "-o", root / "sample", "--size", SIZE, "--spacing", SPACING)
    run_cli("phantom", "lv", "-o", root / "patient", "--size", SIZE, "--spacing", SPACING, "--seed", 7, "--scale",
            1.1, "--rotate", 10, "--rotate-axis", "1,1,0", "--translate", "4,0,0", "--deform", 2, "--defect", 0.25)
    run_cli("generate", root / "sample" / "segmentation.nii.gz", "--image", root / "sample" / "image.nii.gz",
            "--preset", "ventricle", "-o", root / "model.vtp")
    return root


@pytest.fixture(scope="session")
def model(data):
    """The model of the sample, generated through Python from the nibabel images."""
    return smsm.generate(nibabel.load(data / "sample" / "segmentation.nii.gz"),
                         nibabel.load(data / "sample" / "image.nii.gz"), preset="ventricle")


@pytest.fixture(scope="session")
def patient(data):
    return nibabel.load(data / "patient" / "image.nii.gz")


@pytest.fixture(scope="session")
def truth(data):
    return nibabel.load(data / "patient" / "segmentation.nii.gz")


def cli_info(path):
    return json.loads(run_cli("info", "--json", path, quiet=False).stdout)
