#!/usr/bin/env python3
"""Prepares the skull CT case of the benchmark from Debian's invesalius-examples (issue 28).

Reads the InVesalius project Cranium.inv3 (a gzip tar: main.plist with the volume's shape, type and geometry,
matrix.dat with the voxels as raw int16) and writes into OUT:
  ct.nii.gz            the CT volume (int16 HU) on its own grid (spacing and origin from the plist)
  bone.nii.gz          the sample: bone at >= 300 HU, its largest 6-connected component (uint8)
  target-ct.nii.gz     the same CT on a grid moved by a rigid motion (10 degrees about an oblique axis through
                       the volume's centre, then 15 mm): a new image in another frame
  target-bone.nii.gz   the sample on the moved grid: the truth for the target
  case.json            the geometry read, the motion and the voxel counts

The moved copy keeps the voxels and moves the header (as the real-MRI benchmark's moved protocol does), so the
truth is exact and no part of the skull leaves the field of view.

Usage: python3 Utilities/skull-ct-prepare.py OUT [--inv3 PATH] [--threshold 300]
Exits with 77 (skipped) when the package's file is not installed (sudo apt-get install invesalius-examples).
Needs python3 with numpy and nibabel (Debian: python3-numpy python3-nibabel); no scipy.
"""

import argparse
import collections
import io
import json
import math
import os
import plistlib
import sys
import tarfile

DEFAULT_INV3 = "/usr/share/doc/invesalius-examples/examples/Cranium.inv3"
ROTATION_DEGREES = 10.0
ROTATION_AXIS = (1.0, 2.0, 3.0)
TRANSLATION_MM = 15.0
TRANSLATION_DIRECTION = (2.0, -1.0, 2.0)


def fail(message, code=1):
    print("skull-ct-prepare: " + message, file=sys.stderr)
    sys.exit(code)


def read_inv3(path):
    """The volume as a NumPy array indexed [k, j, i] (slice, row, column) and main.plist's dictionary."""
    import numpy as np

    try:
        archive = tarfile.open(path, "r:gz")
    except (OSError, tarfile.TarError) as e:
        fail(f"cannot read '{path}' as an InVesalius project (a gzip tar): {e}")
    with archive:
        members = {os.path.basename(m.name): m for m in archive.getmembers() if m.isfile()}
        if "main.plist" not in members:
            fail(f"'{path}' holds no main.plist; it is not an InVesalius project")
        main = plistlib.load(io.BytesIO(archive.extractfile(members["main.plist"]).read()))
        matrix = main.get("matrix", {})
        shape = tuple(int(s) for s in matrix.get("shape", ()))
        dtype = np.dtype(matrix.get("dtype", "")).newbyteorder("<")
        name = matrix.get("filename", "")
        if len(shape) != 3 or name not in members:
            fail(f"'{path}': main.plist gives no 3D matrix with its data file (shape {shape}, file '{name}')")
        data = archive.extractfile(members[name]).read()
    if len(data) != math.prod(shape) * dtype.itemsize:
        fail(f"'{path}': {name} holds {len(data)} bytes, but the shape {shape} of {dtype} needs "
             f"{math.prod(shape) * dtype.itemsize}")
    return np.frombuffer(data, dtype=dtype).reshape(shape), main


def largest_component(mask):
    """The largest 6-connected component of a boolean array (a breadth-first flood fill over its voxels)."""
    import numpy as np

    shape = mask.shape
    flat = mask.ravel()
    labels = np.zeros(flat.size, dtype=np.int32)
    strides = (shape[1] * shape[2], shape[2], 1)
    best_label, best_size, current = 0, 0, 0
    for seed in np.flatnonzero(flat):
        if labels[seed]:
            continue
        current += 1
        labels[seed] = current
        queue = collections.deque([int(seed)])
        size = 0
        while queue:
            v = queue.popleft()
            size += 1
            k, rest = divmod(v, strides[0])
            j, i = divmod(rest, strides[1])
            for coordinate, extent, stride in ((k, shape[0], strides[0]), (j, shape[1], strides[1]),
                                               (i, shape[2], strides[2])):
                if coordinate > 0 and flat[v - stride] and not labels[v - stride]:
                    labels[v - stride] = current
                    queue.append(v - stride)
                if coordinate + 1 < extent and flat[v + stride] and not labels[v + stride]:
                    labels[v + stride] = current
                    queue.append(v + stride)
        if size > best_size:
            best_label, best_size = current, size
    return (labels == best_label).reshape(shape), current


def rotation_matrix(axis, degrees):
    import numpy as np

    u = np.asarray(axis, dtype=float)
    u /= np.linalg.norm(u)
    a = math.radians(degrees)
    k = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
    return np.eye(3) + math.sin(a) * k + (1.0 - math.cos(a)) * (k @ k)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("out", help="output folder (created)")
    parser.add_argument("--inv3", default=DEFAULT_INV3, help="the InVesalius project (default: %(default)s)")
    parser.add_argument("--threshold", type=float, default=300.0, help="bone threshold in HU (default 300)")
    args = parser.parse_args()
    if not os.path.isfile(args.inv3):
        print(f"skull-ct-prepare: skipped: '{args.inv3}' is not there (install Debian's invesalius-examples: "
              "sudo apt-get install invesalius-examples)", file=sys.stderr)
        sys.exit(77)
    try:
        import nibabel
        import numpy as np
    except ImportError as e:
        fail(f"needs numpy and nibabel (sudo apt-get install python3-numpy python3-nibabel): {e}")

    volume, plist = read_inv3(args.inv3)
    spacing = [float(s) for s in plist.get("spacing", ())]
    if len(spacing) != 3 or not all(math.isfinite(s) and s > 0.0 for s in spacing):
        fail(f"'{args.inv3}': main.plist gives no valid spacing ({plist.get('spacing')})")
    # InVesalius 3 projects store no origin in this format version; one given is honoured.
    origin = [float(s) for s in plist.get("origin", (0.0, 0.0, 0.0))]
    if len(origin) != 3 or not all(math.isfinite(s) for s in origin):
        fail(f"'{args.inv3}': main.plist gives no valid origin ({plist.get('origin')})")

    # The matrix is [slice, row, column]; NIfTI's first index is the column.
    ct = np.ascontiguousarray(np.transpose(volume, (2, 1, 0)))
    bone, components = largest_component(ct >= args.threshold)
    if not bone.any():
        fail(f"no voxel of '{args.inv3}' reaches {args.threshold} HU")

    affine = np.eye(4)
    affine[:3, :3] = np.diag(spacing)
    affine[:3, 3] = origin
    centre = affine[:3, :3] @ ((np.array(ct.shape) - 1.0) / 2.0) + affine[:3, 3]
    rotation = rotation_matrix(ROTATION_AXIS, ROTATION_DEGREES)
    direction = np.asarray(TRANSLATION_DIRECTION, dtype=float)
    translation = TRANSLATION_MM * direction / np.linalg.norm(direction)
    motion = np.eye(4)
    motion[:3, :3] = rotation
    motion[:3, 3] = centre - rotation @ centre + translation
    moved = motion @ affine

    os.makedirs(args.out, exist_ok=True)

    def save(array, matrix, name):
        image = nibabel.Nifti1Image(array, matrix)
        image.header.set_qform(matrix, code=1)
        image.header.set_sform(matrix, code=1)
        nibabel.save(image, os.path.join(args.out, name))

    save(ct, affine, "ct.nii.gz")
    save(bone.astype(np.uint8), affine, "bone.nii.gz")
    save(ct, moved, "target-ct.nii.gz")
    save(bone.astype(np.uint8), moved, "target-bone.nii.gz")
    voxel_volume = spacing[0] * spacing[1] * spacing[2]
    case = {
        "source": args.inv3,
        "size": list(ct.shape),
        "spacing_mm": spacing,
        "origin_mm": origin,
        "threshold_hu": args.threshold,
        "components": components,
        "bone_voxels": int(bone.sum()),
        "bone_volume_mm3": float(bone.sum()) * voxel_volume,
        "motion": {"rotation_degrees": ROTATION_DEGREES, "rotation_axis": list(ROTATION_AXIS),
                   "translation_mm": translation.tolist(), "about": centre.tolist(),
                   "matrix_ras": motion.tolist()},
    }
    with open(os.path.join(args.out, "case.json"), "w") as f:
        json.dump(case, f, indent=1)
    print(f"skull CT {ct.shape[0]}x{ct.shape[1]}x{ct.shape[2]}, spacing {spacing[0]:.4g} x {spacing[1]:.4g} x "
          f"{spacing[2]:.4g} mm: bone {int(bone.sum())} voxels ({case['bone_volume_mm3'] / 1000:.0f} cm3, the largest "
          f"of {components} components) -> {args.out}")


if __name__ == "__main__":
    main()
