#!/usr/bin/env python3
"""Segments a label map of several touching structures in one call, with nibabel images in and out.

A sample label map of three touching structures (an ellipsoid of 34 x 20 x 14 mm cut in three, labels 11, 12 and 13, each with its
own intensity) and a "patient" in which the same structures are moved and 6% larger are made with exact ground
truth and saved as NIfTI files. One model of the three structures is generated from the sample
(`smsm.generate(..., labels=[11, 12, 13])`), one call segments the patient into one label map with the sample's
values, and the Dice of every label against the ground truth is printed, with each structure's quality score.

Usage (from the repository, after building):
    PYTHONPATH=build/python python3 Examples/segment_label_map.py [-o OUTPUT_DIR]
The same with the program: smsm generate labels.nii.gz --image image.nii.gz --labels 11,12,13 -o set.vtp;
smsm segment set.vtp patient.nii.gz -o patient-labels.nii.gz; smsm evaluate patient-truth.nii.gz patient-labels.nii.gz
"""
import argparse
import os

import nibabel
import numpy as np

import smsm

INTENSITY = {0: 20.0, 11: 100.0, 12: 160.0, 13: 220.0}


def structures(shift, scale, seed):
    """The label map and the image (1 mm voxels, 56 x 40 x 40, LPS identity) of the three structures."""
    shape = (56, 40, 40)
    i, j, k = np.meshgrid(*[np.arange(n, dtype=float) for n in shape], indexing="ij")
    x, y, z = ((c - m - s) / scale for c, m, s in zip((i, j, k), (27.5, 19.5, 19.5), shift))
    inside = x * x / 289.0 + y * y / 100.0 + z * z / 49.0 <= 1.0
    labels = np.where(inside, np.where(x < -5.0, 11, np.where(x < 5.0, 12, 13)), 0).astype(np.uint16)
    image = np.vectorize(INTENSITY.get)(labels).astype(np.float32)
    image += np.random.default_rng(seed).normal(0.0, 4.0, shape).astype(np.float32)
    affine = np.diag([-1.0, -1.0, 1.0, 1.0])
    return nibabel.Nifti1Image(labels, affine), nibabel.Nifti1Image(image, affine)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default="smsm-label-map-demo", help="output folder (default: %(default)s)")
    args = parser.parse_args()
    os.makedirs(args.output, exist_ok=True)
    path = lambda name: os.path.join(args.output, name)

    sample_labels, sample_image = structures((0.0, 0.0, 0.0), 1.0, seed=1)
    truth, patient = structures((2.5, -1.5, 1.0), 1.06, seed=2)
    for image, name in ((sample_labels, "labels.nii.gz"), (sample_image, "image.nii.gz"),
                        (truth, "patient-truth.nii.gz"), (patient, "patient.nii.gz")):
        nibabel.save(image, path(name))

    model = smsm.generate(sample_labels, sample_image, labels=[11, 12, 13])
    model.save(path("set.vtp"))
    result = smsm.segment(model, patient)  # one label map, one label per voxel
    nibabel.save(result.segmentation, path("patient-labels.nii.gz"))
    result.model.save(path("deformed-set.vtp"))

    evaluation = smsm.evaluate(truth, result.segmentation)
    quality = {s["label"]: s["quality"]["score"] for s in result.structures}
    for measured in evaluation["per_label"]:
        label = int(measured["label"])
        print("label %d: Dice %.4f, quality %.2f" % (label, measured["dice"], quality[label]))
    labels = np.asarray(result.segmentation.dataobj)
    print("labels in the result: %s" % sorted(int(v) for v in np.unique(labels) if v))


if __name__ == "__main__":
    main()
