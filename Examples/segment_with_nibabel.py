#!/usr/bin/env python3
"""Segments the demo patient from Python, with nibabel images in and out.

The same job as `smsm demo`: a sample ventricle phantom and a different "patient" (larger, turned, shifted,
deformed, with a perfusion defect of a quarter of the wall) are made with exact ground truth and saved as NIfTI
files with nibabel; a model is generated from the sample, it segments the patient, and the Dice of the result
against the ground truth is printed.

Usage (from the repository, after building):
    PYTHONPATH=build/python python3 Examples/segment_with_nibabel.py [-o OUTPUT_DIR] [--size N] [--spacing MM]
"""
import argparse
import os
import sys
import time

import nibabel
import numpy as np

import smsm


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default="smsm-python-demo", help="output folder (default: %(default)s)")
    parser.add_argument("--size", type=int, default=96, help="phantom grid size in voxels (default: %(default)s)")
    parser.add_argument("--spacing", type=float, default=1.5, help="voxel spacing in mm (default: %(default)s)")
    args = parser.parse_args()
    os.makedirs(args.output, exist_ok=True)
    path = lambda name: os.path.join(args.output, name)

    # 1. The sample and the patient, written as NIfTI files by nibabel.
    start = time.monotonic()
    sample = smsm.phantom("ventricle", size=args.size, spacing=args.spacing)
    patient = smsm.phantom("ventricle", size=args.size, spacing=args.spacing, another_patient=True)
    nibabel.save(sample.image, path("sample-image.nii.gz"))
    nibabel.save(sample.segmentation, path("sample-segmentation.nii.gz"))
    nibabel.save(patient.image, path("patient-image.nii.gz"))
    nibabel.save(patient.segmentation, path("patient-truth.nii.gz"))
    print(f"phantoms: {args.size}^3 voxels of {args.spacing} mm ({time.monotonic() - start:.2f} s)")

    # 2. Read back as any nibabel user would, then generate the model from the sample.
    sample_segmentation = nibabel.load(path("sample-segmentation.nii.gz"))
    sample_image = nibabel.load(path("sample-image.nii.gz"))
    start = time.monotonic()
    model = smsm.generate(sample_segmentation, sample_image, preset="ventricle")
    info = model.info()
    groups = ", ".join(f"{g['name']} {g['sensors']}" for g in info["per_group"])
    print(f"model: {info['sensors']} sensors ({groups}), {info['springs']} springs, {info['faces']} faces, "
          f"fidelity {info['fidelity_dice']:.3f} ({time.monotonic() - start:.2f} s)")
    model.save(path("model.vtp"))

    # 3. Segment the patient, with a progress line on standard error.
    patient_image = nibabel.load(path("patient-image.nii.gz"))
    shown = []

    def progress(fraction):
        tenth = int(fraction * 10)
        if not shown or tenth > shown[-1]:
            shown.append(tenth)
            print(f"\rsegmenting {10 * tenth:3d}%", end="", file=sys.stderr, flush=True)

    start = time.monotonic()
    result = smsm.segment(model, patient_image, progress=progress)
    print("", file=sys.stderr)
    print(f"segmentation: {result.iterations} iterations, {'converged' if result.converged else 'not converged'} "
          f"({time.monotonic() - start:.2f} s)")
    nibabel.save(result.segmentation, path("segmentation.nii.gz"))
    result.model.save(path("deformed-model.vtp"))

    # 4. The result against the ground truth: Dice by NumPy, and the library's surface distances.
    truth = nibabel.load(path("patient-truth.nii.gz"))
    segmented = np.asarray(result.segmentation.dataobj) != 0
    reference = np.asarray(truth.dataobj) != 0
    dice = 2.0 * np.logical_and(segmented, reference).sum() / (segmented.sum() + reference.sum())
    metrics = smsm.evaluate(truth, result.segmentation)
    print(f"Dice {dice:.3f}, 95% Hausdorff {metrics['hausdorff95_mm']:.2f} mm (against the ground truth)")
    print(f"files in {args.output}/: segmentation.nii.gz, model.vtp, deformed-model.vtp, phantoms")


if __name__ == "__main__":
    main()
