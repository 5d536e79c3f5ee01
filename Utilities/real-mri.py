#!/usr/bin/env python3
"""The real-MRI benchmark (issue 16): the mirror protocol on Debian's mricron-data INIA19 macaque template.

For each label L (a structure of the left hemisphere; L + 1000 is the same structure on the right):
  - image and labels are flipped by index along the first axis (i -> n - 1 - i, same affine);
  - `smsm generate FLIPPED_LABELS --label L --image FLIPPED_IMAGE -o M.vtp --json` builds the model;
  - `smsm segment M.vtp IMAGE -o seg.nii.gz --json` adapts it to the unflipped image (defaults), and the same
    with `--iterations 0` gives the placed model;
  - the truth is label L + 1000 of the unflipped labels; the prior is the flipped label L against it.
The peer: elastix registers the flipped image (moving) to the image (fixed), affine then B-spline, Mattes mutual
information, once for all structures; transformix warps the flipped labels (nearest neighbour) and each label's
warped mask is scored against the truth.

Writes OUT/real-mri.md, OUT/real-mri.csv and OUT/real-mri/label-L.png (slice overlays: ours, elastix, truth).

Usage:
  real-mri.py [--smsm PATH] [--labels "1 3 ..."] [--work DIR] [--out DIR] [--no-elastix] [--no-png]
  real-mri.py --test [--smsm PATH] [--labels "3 147"] [--work DIR]
--test runs the given structures without elastix and without writing the report, and checks the thresholds below:
exit 0 when they hold, 1 when not, 77 (CTest SKIP_RETURN_CODE) when mricron-data, numpy or nibabel is missing.
Without --test: exit 2 when mricron-data is missing, or when elastix is missing (ours still runs; elastix is
reported "not installed").
Needs python3 with numpy and nibabel (Debian: python3-numpy python3-nibabel); no scipy, no matplotlib.
"""

# Thresholds of --test (the ctest test).
TEST_MIN_PLACED_DICE = 0.75  # each structure's placed model (--iterations 0) against the truth
TEST_MAX_ADAPTED_LOSS = 0.0  # the adapted Dice must be >= placed Dice - this
TEST_MIN_ADAPTED_DICE = 0.88  # and at least this
TEST_DEFAULT_LABELS = "3 147"
TEST_MAX_MOVED_LOSS = 0.02  # the moved protocol's adapted Dice must be >= the unmoved one - this (issue 19)

# The moved protocol (issue 19): the target image moved by a known rigid motion about its centre, the model
# places itself (smsm segment --placement auto).
MOTION_DEGREES = 15.0
MOTION_AXIS = (0.2, 0.3, 1.0)
MOTION_TRANSLATION_MM = 20.0
MOTION_DIRECTION = (0.6, -0.6, 0.53)

DEFAULT_LABELS = "1 3 4 37 45 147 153 196"
TEMPLATES = "/usr/share/mricron/templates"
IMAGE_NAME = "inia19-t1-brain.nii.gz"
LABELS_NAME = "inia19-NeuroMaps.nii.gz"
SKIP = 77

import argparse
import csv
import datetime
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import time
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

try:
    import numpy as np
    import nibabel as nib
except ImportError as error:
    # A python3 of its own (pyenv, venv) may lack Debian's packages: try the system interpreter once.
    if os.path.exists("/usr/bin/python3") and os.path.realpath(sys.executable) != os.path.realpath("/usr/bin/python3") \
            and not os.environ.get("SMSM_REAL_MRI_REEXEC"):
        os.environ["SMSM_REAL_MRI_REEXEC"] = "1"
        os.execv("/usr/bin/python3", ["/usr/bin/python3"] + sys.argv)
    print("real-mri: %s: install numpy and nibabel (Debian: apt-get install python3-numpy python3-nibabel)" % error,
          file=sys.stderr)
    sys.exit(SKIP if "--test" in sys.argv else 2)


def log(*args):
    print(*args, flush=True)


def default_smsm():
    for candidate in (os.path.join(ROOT, "build", "bin", "smsm"), os.path.join(ROOT, "build", "Modules", "smsm")):
        if os.access(candidate, os.X_OK):
            return candidate
    build = os.path.join(ROOT, "build")
    for dirpath, _, files in os.walk(build):
        if "smsm" in files and os.access(os.path.join(dirpath, "smsm"), os.X_OK):
            return os.path.join(dirpath, "smsm")
    return shutil.which("smsm") or os.path.join(ROOT, "build", "bin", "smsm")


def run(cmd, log_file):
    """Runs cmd, returns (stdout, wall seconds); raises with the log's tail on failure."""
    start = time.perf_counter()
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seconds = time.perf_counter() - start
    with open(log_file, "a") as f:
        f.write("$ " + " ".join(cmd) + "\n" + proc.stdout + proc.stderr + "\n")
    if proc.returncode != 0:
        raise RuntimeError("%s failed (exit %d):\n%s" % (" ".join(cmd), proc.returncode,
                                                        (proc.stdout + proc.stderr)[-2000:]))
    return proc.stdout, seconds


def parse_json(text):
    """The JSON object of a command's output (the last {...} block)."""
    start = text.find("{")
    return json.loads(text[start:]) if start >= 0 else {}


def find_fidelity(obj):
    """The first numeric value of a key that contains "fidelity" (searched depth first), or None."""
    if isinstance(obj, dict):
        for key, value in obj.items():
            if "fidelity" in key.lower():
                if isinstance(value, (int, float)) and not isinstance(value, bool):
                    return float(value)
                if isinstance(value, dict):
                    for sub in ("dice", "value"):
                        if isinstance(value.get(sub), (int, float)):
                            return float(value[sub])
        for value in obj.values():
            found = find_fidelity(value)
            if found is not None:
                return found
    elif isinstance(obj, list):
        for value in obj:
            found = find_fidelity(value)
            if found is not None:
                return found
    return None


def load(path):
    img = nib.load(path)
    return np.asanyarray(img.dataobj), img.affine


def dice(a, b):
    total = int(a.sum()) + int(b.sum())
    return 2.0 * int(np.logical_and(a, b).sum()) / total if total else float("nan")


def surface_points(mask, spacing):
    """Physical positions (mm, grid axes) of the mask's voxels that have a 6-neighbour outside it."""
    p = np.pad(mask, 1)
    inner = (p[1:-1, 1:-1, 1:-1] & p[:-2, 1:-1, 1:-1] & p[2:, 1:-1, 1:-1] & p[1:-1, :-2, 1:-1] & p[1:-1, 2:, 1:-1]
             & p[1:-1, 1:-1, :-2] & p[1:-1, 1:-1, 2:])
    return np.argwhere(mask & ~inner) * spacing


def nearest_distances(a, b, chunk=512):
    """For each point of a, the distance to the nearest point of b (brute force in chunks: no scipy)."""
    out = np.empty(len(a))
    for i in range(0, len(a), chunk):
        block = a[i:i + chunk]
        best = np.full(len(block), np.inf)
        for j in range(0, len(b), 8192):
            d2 = ((block[:, None, :] - b[None, j:j + 8192, :]) ** 2).sum(axis=-1)
            np.minimum(best, d2.min(axis=1), out=best)
        out[i:i + chunk] = np.sqrt(best)
    return out


def hausdorff95(a, b, spacing):
    """95% Hausdorff distance (mm): the 95th percentile of the surface distances of both directions pooled
    (the definition of smsm evaluate); inf when a mask is empty."""
    sa, sb = surface_points(a, spacing), surface_points(b, spacing)
    if len(sa) == 0 or len(sb) == 0:
        return float("inf")
    return float(np.percentile(np.concatenate([nearest_distances(sa, sb), nearest_distances(sb, sa)]), 95))


def save_mask(mask, affine, path):
    nib.save(nib.Nifti1Image(mask.astype(np.uint8), affine), path)


def evaluate(smsm, truth_path, seg_path, log_file):
    """smsm evaluate: Dice and 95% Hausdorff (mm); null distances (an empty mask) become inf."""
    out, _ = run([smsm, "evaluate", truth_path, seg_path, "--json"], log_file)
    j = parse_json(out)
    value = j.get("hausdorff95_mm")
    return (float(j["dice"]) if j.get("dice") is not None else float("nan"),
            float(value) if value is not None else float("inf"))


def read_mask_on(path, shape, affine):
    data, aff = load(path)
    data = np.asarray(data).reshape(data.shape[:3])
    if data.shape != shape or not np.allclose(aff, affine, atol=1e-4):
        raise RuntimeError("%s is not on the image grid (shape %s, affine %s)" % (path, data.shape, aff.tolist()))
    return data


def rotation_matrix(axis, degrees):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    a = math.radians(degrees)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(a) * k + (1 - math.cos(a)) * k @ k


def rigid_motion(shape, affine):
    """The moved protocol's motion (world mm, RAS, 4x4): rotation about the image's centre, then the translation."""
    centre = affine[:3, :3] @ ((np.asarray(shape[:3]) - 1) / 2.0) + affine[:3, 3]
    r = rotation_matrix(MOTION_AXIS, MOTION_DEGREES)
    t = MOTION_TRANSLATION_MM * np.asarray(MOTION_DIRECTION, float) / np.linalg.norm(MOTION_DIRECTION)
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = centre - r @ centre + t
    return m


# ---------------------------------------------------------------------------------------------------- elastix

ELASTIX_COMMON = """(FixedInternalImagePixelType "float")
(MovingInternalImagePixelType "float")
(FixedImageDimension 3)
(MovingImageDimension 3)
(UseDirectionCosines "true")
(Registration "MultiResolutionRegistration")
(Interpolator "BSplineInterpolator")
(BSplineInterpolationOrder 1)
(ResampleInterpolator "FinalBSplineInterpolator")
(FinalBSplineInterpolationOrder 3)
(Resampler "DefaultResampler")
(FixedImagePyramid "FixedSmoothingImagePyramid")
(MovingImagePyramid "MovingSmoothingImagePyramid")
(NumberOfResolutions 4)
(Optimizer "AdaptiveStochasticGradientDescent")
(Metric "AdvancedMattesMutualInformation")
(NumberOfHistogramBins 32)
(ImageSampler "RandomCoordinate")
(NumberOfSpatialSamples 4096)
(NewSamplesEveryIteration "true")
(CheckNumberOfSamples "true")
(HowToCombineTransforms "Compose")
(DefaultPixelValue 0)
(WriteResultImage "false")
(ResultImagePixelType "float")
(ResultImageFormat "nii.gz")
(ErodeMask "false")
(RandomSeed 121212)
"""

ELASTIX_AFFINE = ELASTIX_COMMON + """(Transform "AffineTransform")
(AutomaticTransformInitialization "true")
(AutomaticTransformInitializationMethod "GeometricalCenter")
(AutomaticScalesEstimation "true")
(MaximumNumberOfIterations 250)
"""

ELASTIX_BSPLINE = ELASTIX_COMMON + """(Transform "BSplineTransform")
(FinalGridSpacingInPhysicalUnits 8.0)
(GridSpacingSchedule 8.0 4.0 2.0 1.0)
(MaximumNumberOfIterations 400)
"""


def run_elastix(work, image_path, flipped_image, flipped_labels, log_file, threads):
    """One registration (flipped -> image), then the flipped labels warped; returns (warped labels path, seconds)."""
    out = os.path.join(work, "elastix")
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    affine_txt = os.path.join(out, "affine.txt")
    bspline_txt = os.path.join(out, "bspline.txt")
    with open(affine_txt, "w") as f:
        f.write(ELASTIX_AFFINE)
    with open(bspline_txt, "w") as f:
        f.write(ELASTIX_BSPLINE)
    cmd = ["elastix", "-f", image_path, "-m", flipped_image, "-out", out, "-p", affine_txt, "-p", bspline_txt]
    if threads:
        cmd += ["-threads", str(threads)]
    _, seconds = run(cmd, log_file)
    # Labels: nearest neighbour, the labels' pixel type.
    tp = os.path.join(out, "TransformParameters.1.txt")
    with open(tp) as f:
        lines = f.read().splitlines()
    replaced = []
    for line in lines:
        if line.startswith("(FinalBSplineInterpolationOrder"):
            line = "(FinalBSplineInterpolationOrder 0)"
        elif line.startswith("(ResultImagePixelType"):
            line = '(ResultImagePixelType "short")'
        elif line.startswith("(ResultImageFormat"):
            line = '(ResultImageFormat "nii.gz")'
        replaced.append(line)
    tp_labels = os.path.join(out, "TransformParameters.labels.txt")
    with open(tp_labels, "w") as f:
        f.write("\n".join(replaced) + "\n")
    warp_dir = os.path.join(out, "labels")
    os.makedirs(warp_dir)
    cmd = ["transformix", "-in", flipped_labels, "-out", warp_dir, "-tp", tp_labels]
    if threads:
        cmd += ["-threads", str(threads)]
    run(cmd, log_file)
    for name in ("result.nii.gz", "result.nii"):
        if os.path.exists(os.path.join(warp_dir, name)):
            return os.path.join(warp_dir, name), seconds
    raise RuntimeError("transformix wrote no result in " + warp_dir)


def run_elastix_affine(work, fixed_path, moving_path, log_file, threads):
    """elastix's affine stage alone (moving -> fixed); returns its wall-clock seconds."""
    out = os.path.join(work, "elastix-affine")
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    affine_txt = os.path.join(out, "affine.txt")
    with open(affine_txt, "w") as f:
        f.write(ELASTIX_AFFINE)
    cmd = ["elastix", "-f", fixed_path, "-m", moving_path, "-out", out, "-p", affine_txt]
    if threads:
        cmd += ["-threads", str(threads)]
    _, seconds = run(cmd, log_file)
    return seconds


# ---------------------------------------------------------------------------------------------------- PNG

# A 5x7 bitmap font for the legend (only the characters used).
FONT = {
    " ": ["00000"] * 7,
    "a": ["00000", "00000", "01110", "00001", "01111", "10001", "01111"],
    "b": ["10000", "10000", "11110", "10001", "10001", "10001", "11110"],
    "c": ["00000", "00000", "01110", "10000", "10000", "10001", "01110"],
    "d": ["00001", "00001", "01111", "10001", "10001", "10001", "01111"],
    "e": ["00000", "00000", "01110", "10001", "11111", "10000", "01110"],
    "h": ["10000", "10000", "10110", "11001", "10001", "10001", "10001"],
    "i": ["00100", "00000", "01100", "00100", "00100", "00100", "01110"],
    "k": ["10000", "10000", "10010", "10100", "11000", "10100", "10010"],
    "l": ["01100", "00100", "00100", "00100", "00100", "00100", "01110"],
    "o": ["00000", "00000", "01110", "10001", "10001", "10001", "01110"],
    "f": ["00110", "01001", "01000", "11100", "01000", "01000", "01000"],
    "m": ["00000", "00000", "11010", "10101", "10101", "10001", "10001"],
    "n": ["00000", "00000", "10110", "11001", "10001", "10001", "10001"],
    "p": ["00000", "00000", "11110", "10001", "11110", "10000", "10000"],
    "v": ["00000", "00000", "10001", "10001", "10001", "01010", "00100"],
    "r": ["00000", "00000", "10110", "11001", "10000", "10000", "10000"],
    "s": ["00000", "00000", "01111", "10000", "01110", "00001", "11110"],
    "t": ["01000", "01000", "11100", "01000", "01000", "01001", "00110"],
    "u": ["00000", "00000", "10001", "10001", "10001", "10011", "01101"],
    "x": ["00000", "00000", "10001", "01010", "00100", "01010", "10001"],
    "z": ["00000", "00000", "11111", "00010", "00100", "01000", "11111"],
    "=": ["00000", "00000", "11111", "00000", "11111", "00000", "00000"],
    ".": ["00000", "00000", "00000", "00000", "00000", "01100", "01100"],
    "0": ["01110", "10001", "10011", "10101", "11001", "10001", "01110"],
    "1": ["00100", "01100", "00100", "00100", "00100", "00100", "01110"],
    "2": ["01110", "10001", "00001", "00010", "00100", "01000", "11111"],
    "3": ["11111", "00010", "00100", "00010", "00001", "10001", "01110"],
    "4": ["00010", "00110", "01010", "10010", "11111", "00010", "00010"],
    "5": ["11111", "10000", "11110", "00001", "00001", "10001", "01110"],
    "6": ["00110", "01000", "10000", "11110", "10001", "10001", "01110"],
    "7": ["11111", "00001", "00010", "00100", "01000", "01000", "01000"],
    "8": ["01110", "10001", "10001", "01110", "10001", "10001", "01110"],
    "9": ["01110", "10001", "10001", "01111", "00001", "00010", "01100"],
}

# Palette: 0-247 grey, then the overlay colours.
GREYS = 248
TRUTH, OURS, ELASTIX, WHITE, BLACK = 248, 249, 250, 251, 252
COLOURS = {TRUTH: (255, 230, 0), OURS: (255, 40, 40), ELASTIX: (0, 200, 255), WHITE: (255, 255, 255),
           BLACK: (0, 0, 0)}


def draw_text(canvas, x, y, text, colour, scale=1):
    for ch in text:
        glyph = FONT.get(ch, FONT[" "])
        for r, row in enumerate(glyph):
            for c, bit in enumerate(row):
                if bit == "1":
                    canvas[y + r * scale:y + (r + 1) * scale, x + c * scale:x + (c + 1) * scale] = colour
        x += 6 * scale


def write_png(path, pixels):
    """A palette PNG (colour type 3) of an uint8 array of palette indices."""
    height, width = pixels.shape
    palette = bytearray()
    for i in range(256):
        if i < GREYS:
            g = int(round(i * 255 / (GREYS - 1)))
            palette += bytes((g, g, g))
        else:
            palette += bytes(COLOURS.get(i, (0, 0, 0)))
    raw = bytearray()
    previous = None
    for row in pixels:
        row_bytes = row.tobytes()
        if previous is not None and row_bytes == previous:
            raw += b"\x02" + bytes(width)  # Up filter: the same row again
        else:
            sub = np.empty_like(row)
            sub[0] = row[0]
            sub[1:] = row[1:] - row[:-1]  # Sub filter (uint8 wraps, as PNG wants)
            raw += b"\x01" + sub.tobytes()
        previous = row_bytes

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 3, 0, 0, 0)))
        f.write(chunk(b"PLTE", bytes(palette)))
        f.write(chunk(b"IDAT", zlib.compress(bytes(raw), 9)))
        f.write(chunk(b"IEND", b""))


def contour(mask):
    """The pixels of a 2D mask that have a 4-neighbour outside it."""
    padded = np.pad(mask, 1)
    inner = padded[1:-1, 1:-1] & padded[:-2, 1:-1] & padded[2:, 1:-1] & padded[1:-1, :-2] & padded[1:-1, 2:]
    return mask & ~inner


def overlay_png(path, label, image, truth, ours, theirs, target_pixels=300, max_crop=96):
    """Axial slice through the truth's centroid, cropped around the truth, upscaled, three contours, a legend."""
    k = int(round(np.argwhere(truth)[:, 2].mean()))
    # Displayed: rows = second index (anterior up), columns = first index.
    def view(volume):
        return np.asarray(volume[:, :, k]).T[::-1]
    t2, o2 = view(truth).astype(bool), view(ours).astype(bool)
    e2 = view(theirs).astype(bool) if theirs is not None else np.zeros_like(t2)
    img2 = view(image).astype(np.float64)
    rows, cols = np.nonzero(t2)
    margin = 10
    r0, r1 = rows.min() - margin, rows.max() + margin + 1
    c0, c1 = cols.min() - margin, cols.max() + margin + 1
    # Square-ish and bounded crop, inside the slice.
    size = min(max(r1 - r0, c1 - c0), max_crop)
    rc, cc = (r0 + r1) // 2, (c0 + c1) // 2
    r0, c0 = max(0, rc - size // 2), max(0, cc - size // 2)
    r1, c1 = min(t2.shape[0], r0 + size), min(t2.shape[1], c0 + size)
    crop = (slice(r0, r1), slice(c0, c1))
    scale = max(1, target_pixels // size)
    lo, hi = np.percentile(img2[img2 > 0], [1, 99.5]) if np.any(img2 > 0) else (0.0, 1.0)
    grey = np.clip((img2[crop] - lo) / max(hi - lo, 1e-6), 0, 1) * (GREYS - 1)
    canvas = np.kron(grey.round().astype(np.uint8), np.ones((scale, scale), np.uint8))

    def up(mask):
        return np.kron(mask[crop].astype(np.uint8), np.ones((scale, scale), np.uint8)).astype(bool)
    for mask, colour in ((t2, TRUTH), (e2, ELASTIX), (o2, OURS)):
        edge = contour(up(mask))
        # Two pixels wide: the edge and its neighbour inside.
        edge2 = edge | np.roll(edge, 1, 0) & up(mask) | np.roll(edge, 1, 1) & up(mask)
        canvas[edge2] = colour
    # Legend below the picture.
    legend = np.full((40, canvas.shape[1]), BLACK, np.uint8)
    x = 4
    for text, colour in (("ours", OURS), ("elastix", ELASTIX), ("truth", TRUTH)):
        legend[6:16, x:x + 10] = colour
        draw_text(legend, x + 14, 7, text, WHITE)
        x += 14 + 6 * len(text) + 12
    draw_text(legend, 4, 24, "label %d  z=%d" % (label, k), WHITE)
    write_png(path, np.vstack([canvas, legend]))


# ---------------------------------------------------------------------------------------------------- main

def fmt(value, digits=3):
    if value is None:
        return "-"
    if isinstance(value, float) and math.isnan(value):
        return "nan"
    if isinstance(value, float) and math.isinf(value):
        return "inf"
    return "%.*f" % (digits, value)


def load_average():
    try:
        with open("/proc/loadavg") as f:
            return " ".join(f.read().split()[:3])
    except OSError:
        return "?"


LOAD_BEFORE = load_average()


def machine():
    cpu = "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return os.cpu_count(), cpu


def git_commit(directory):
    """The short commit of a checkout, with a note when its Modules/ (the measured code) has local changes."""
    try:
        out = subprocess.run(["git", "-C", directory, "rev-parse", "--short", "HEAD"], stdout=subprocess.PIPE,
                             stderr=subprocess.DEVNULL, text=True)
        commit = out.stdout.strip() or "unknown"
        dirty = subprocess.run(["git", "-C", directory, "status", "--porcelain", "--untracked-files=no", "--",
                                "Modules/*.h", "Modules/*.hxx", "Modules/*.cxx"],
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True).stdout.strip()
        return commit + (" with local changes in Modules/" if dirty else "")
    except OSError:
        return "unknown"


def smsm_source(smsm):
    """The source folder the smsm program was built from (CMAKE_HOME_DIRECTORY of its build tree), or None."""
    d = os.path.dirname(os.path.realpath(smsm))
    while d != os.path.dirname(d):
        cache = os.path.join(d, "CMakeCache.txt")
        if os.path.exists(cache):
            with open(cache, errors="replace") as f:
                for line in f:
                    if line.startswith("CMAKE_HOME_DIRECTORY:"):
                        return line.split("=", 1)[1].strip()
            return None
        d = os.path.dirname(d)
    return None


def smsm_version(smsm):
    try:
        out = subprocess.run([smsm, "--version"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        return out.stdout.strip().splitlines()[0] if out.stdout.strip() else "?"
    except OSError:
        return "?"


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--smsm", default=None, help="smsm program (default: the build directory's)")
    parser.add_argument("--labels", default=None, help='labels L (default "%s"; --test: "%s")'
                        % (DEFAULT_LABELS, TEST_DEFAULT_LABELS))
    parser.add_argument("--templates", default=TEMPLATES, help="folder of the INIA19 files (default %(default)s)")
    parser.add_argument("--work", default=None, help="work folder (default: build/real-mri, --test: ./real-mri-test)")
    parser.add_argument("--out", default=os.path.join(ROOT, "Documentation", "benchmarks"),
                        help="report folder (default %(default)s)")
    parser.add_argument("--no-elastix", action="store_true", help="do not run the elastix peer")
    parser.add_argument("--no-png", action="store_true", help="do not write the slice overlays")
    parser.add_argument("--no-moved", action="store_true",
                        help="do not run the moved protocol (target moved by a known rigid motion, automatic "
                             "placement)")
    parser.add_argument("--threads", type=int, default=0, help="elastix/transformix threads (default: theirs)")
    parser.add_argument("--test", action="store_true", help="the ctest mode: check thresholds, no elastix, no report")
    args = parser.parse_args()

    labels = [int(x) for x in (args.labels or (TEST_DEFAULT_LABELS if args.test else DEFAULT_LABELS))
              .replace(",", " ").split()]
    smsm = os.path.abspath(args.smsm) if args.smsm else default_smsm()
    image_path = os.path.join(args.templates, IMAGE_NAME)
    labels_path = os.path.join(args.templates, LABELS_NAME)
    if not (os.path.exists(image_path) and os.path.exists(labels_path)):
        print("real-mri: %s and %s not found: install Debian's mricron-data (apt-get install mricron-data)"
              % (image_path, labels_path), file=sys.stderr)
        return SKIP if args.test else 2
    if not os.access(smsm, os.X_OK):
        print("real-mri: no smsm program at %s (build it, or give --smsm PATH)" % smsm, file=sys.stderr)
        return 1
    use_elastix = not args.test and not args.no_elastix
    elastix_state = "not run" if not use_elastix else "ok"
    if use_elastix and not (shutil.which("elastix") and shutil.which("transformix")):
        print("real-mri: elastix/transformix not found: install Debian's elastix (apt-get install elastix); "
              "running ours only", file=sys.stderr)
        use_elastix = False
        elastix_state = "not installed"

    work = os.path.abspath(args.work or (os.path.join(os.getcwd(), "real-mri-test") if args.test
                                         else os.path.join(ROOT, "build", "real-mri")))
    os.makedirs(work, exist_ok=True)
    log_file = os.path.join(work, "commands.log")
    open(log_file, "w").close()
    log("real-mri: smsm %s (%s), labels %s, work folder %s" % (smsm, smsm_version(smsm),
                                                               " ".join(map(str, labels)), work))

    # 1. The flipped image and labels (by index along the first axis, same affine).
    image_img = nib.load(image_path)
    labels_img = nib.load(labels_path)
    image = np.asanyarray(image_img.dataobj)
    atlas = np.asanyarray(labels_img.dataobj)
    affine = image_img.affine
    spacing = np.sqrt((affine[:3, :3] ** 2).sum(axis=0))
    voxel_mm3 = float(np.prod(spacing))
    flipped_image = os.path.join(work, "flipped-image.nii.gz")
    flipped_labels = os.path.join(work, "flipped-labels.nii.gz")
    nib.save(nib.Nifti1Image(np.ascontiguousarray(image[::-1]), affine, image_img.header), flipped_image)
    nib.save(nib.Nifti1Image(np.ascontiguousarray(atlas[::-1]), labels_img.affine, labels_img.header), flipped_labels)
    flipped_atlas = atlas[::-1]
    moved = not args.no_moved
    if moved:
        motion = rigid_motion(image.shape, affine)
        # The image moved in the world: the same voxels on a moved grid (affine motion @ A), so no interpolation
        # blurs it (trilinear resampling alone costs label 3 0.04 Dice, even placed by the true motion) and the truth
        # is the same voxels.
        moved_affine = motion @ affine
        moved_image_path = os.path.join(work, "moved-image.nii.gz")
        nib.save(nib.Nifti1Image(image, moved_affine, image_img.header), moved_image_path)
        log("moved protocol: the image moved by %.0f degrees about %s and %.0f mm" %
            (MOTION_DEGREES, MOTION_AXIS, MOTION_TRANSLATION_MM))

    # 2. The elastix peer: one registration for all structures.
    warped_atlas = None
    elastix_seconds = None
    if use_elastix:
        log("elastix: registering the flipped image to the image (affine, then B-spline) ...")
        try:
            warped_path, elastix_seconds = run_elastix(work, image_path, flipped_image, flipped_labels, log_file,
                                                       args.threads)
            warped_atlas = np.rint(read_mask_on(warped_path, atlas.shape, affine)).astype(np.int32)
            log("elastix: %.1f s" % elastix_seconds)
        except RuntimeError as error:
            print("real-mri: elastix failed: %s" % error, file=sys.stderr)
            elastix_state = "failed"

    elastix_affine_seconds = None
    if use_elastix and moved:
        try:
            elastix_affine_seconds = run_elastix_affine(work, moved_image_path, flipped_image, log_file, args.threads)
            log("elastix affine stage on the moved pair: %.1f s" % elastix_affine_seconds)
        except RuntimeError as error:
            print("real-mri: elastix (affine, moved pair) failed: %s" % error, file=sys.stderr)

    # 3. Ours, per structure.
    rows = []
    for label in labels:
        d = os.path.join(work, "label-%d" % label)
        os.makedirs(d, exist_ok=True)
        truth = atlas == label + 1000
        prior = flipped_atlas == label
        row = {"label": label, "volume_mm3": float(truth.sum()) * voxel_mm3}
        if not truth.any() or not prior.any():
            print("real-mri: label %d or %d is empty: skipped" % (label, label + 1000), file=sys.stderr)
            continue
        truth_path = os.path.join(d, "truth.nii.gz")
        save_mask(truth, affine, truth_path)
        prior_path = os.path.join(d, "prior.nii.gz")
        save_mask(prior, affine, prior_path)
        row["prior_dice"] = dice(prior, truth)
        model = os.path.join(d, "model.vtp")
        try:
            out, row["generation_s"] = run([smsm, "generate", flipped_labels, "--label", str(label), "--image",
                                            flipped_image, "-o", model, "--json"], log_file)
            row["fidelity"] = find_fidelity(parse_json(out))
            placed_path = os.path.join(d, "placed.nii.gz")
            run([smsm, "segment", model, image_path, "-o", placed_path, "--iterations", "0", "--placement", "rest",
                 "--json"], log_file)
            seg_path = os.path.join(d, "segmentation.nii.gz")
            out, row["segmentation_s"] = run([smsm, "segment", model, image_path, "-o", seg_path, "--placement",
                                              "rest", "--json"], log_file)
            if moved:
                moved_seg = os.path.join(d, "moved-segmentation.nii.gz")
                moved_out, row["moved_segmentation_s"] = run(
                    [smsm, "segment", model, moved_image_path, "-o", moved_seg, "--placement", "auto",
                     "--output-transform", os.path.join(d, "moved-placement.tfm"), "--json"], log_file)
                moved_json = parse_json(moved_out).get("automatic_placement", {})
                row["placement_s"] = moved_json.get("seconds")
                row["placement_mi"] = moved_json.get("mutual_information")
                row["moved_dice"] = dice(read_mask_on(moved_seg, truth.shape, moved_affine) != 0, truth)
        except RuntimeError as error:
            print("real-mri: label %d: %s" % (label, error), file=sys.stderr)
            row["error"] = str(error).splitlines()[0]
            rows.append(row)
            continue
        seg_json = parse_json(out)
        row["iterations"] = seg_json.get("iterations")
        row["converged"] = seg_json.get("converged")
        placed = read_mask_on(placed_path, truth.shape, affine) != 0
        adapted = read_mask_on(seg_path, truth.shape, affine) != 0
        row["placed_dice"] = dice(placed, truth)
        row["adapted_dice"] = dice(adapted, truth)
        row["adapted_volume_mm3"] = float(adapted.sum()) * voxel_mm3
        row["adapted_hd95"] = hausdorff95(adapted, truth, spacing)
        # Cross-check against smsm evaluate (same definitions).
        dice_check, hd95_check = evaluate(smsm, truth_path, seg_path, log_file)
        if not (math.isnan(dice_check) or abs(dice_check - row["adapted_dice"]) <= 1e-3) or \
                not (hd95_check == row["adapted_hd95"] or abs(hd95_check - row["adapted_hd95"]) <= 0.01):
            print("real-mri: label %d: smsm evaluate (Dice %.4f, HD95 %.3f) differs from numpy (%.4f, %.3f)"
                  % (label, dice_check, hd95_check, row["adapted_dice"], row["adapted_hd95"]), file=sys.stderr)
        theirs = None
        if warped_atlas is not None:
            theirs = warped_atlas == label
            row["elastix_dice"] = dice(theirs, truth)
            save_mask(theirs, affine, os.path.join(d, "elastix.nii.gz"))
            row["elastix_hd95"] = hausdorff95(theirs, truth, spacing)
        log("label %4d: prior %.3f placed %.3f adapted %.3f (HD95 %s mm, %s it., %s, fidelity %s), "
            "generation %.2f s, segmentation %.2f s%s"
            % (label, row["prior_dice"], row["placed_dice"], row["adapted_dice"], fmt(row["adapted_hd95"], 2),
               row["iterations"], "converged" if row["converged"] else "not converged", fmt(row["fidelity"]),
               row["generation_s"], row["segmentation_s"],
               ", elastix %.3f" % row["elastix_dice"] if "elastix_dice" in row else ""))
        if "moved_dice" in row:
            log("label %4d: moved protocol: adapted %.3f after automatic placement (%.2f s, mutual information %s)"
                % (label, row["moved_dice"], row["placement_s"] or float("nan"), fmt(row["placement_mi"])))
        if not args.test and not args.no_png:
            png_dir = os.path.join(args.out, "real-mri")
            os.makedirs(png_dir, exist_ok=True)
            overlay_png(os.path.join(png_dir, "label-%d.png" % label), label, image, truth, adapted, theirs)
        rows.append(row)

    if args.test:
        return check(rows, labels)
    write_report(args.out, rows, elastix_state, elastix_seconds, smsm, elastix_affine_seconds)
    return 2 if elastix_state == "not installed" else (1 if any("error" in r for r in rows) else 0)


def check(rows, labels):
    failures = []
    done = {r["label"] for r in rows}
    for label in labels:
        if label not in done:
            failures.append("label %d: not run" % label)
    for r in rows:
        if "error" in r:
            failures.append("label %d: %s" % (r["label"], r["error"]))
            continue
        placed, adapted = r["placed_dice"], r["adapted_dice"]
        if not (math.isfinite(placed) and math.isfinite(adapted)):
            failures.append("label %d: Dice not finite (placed %s, adapted %s)" % (r["label"], placed, adapted))
            continue
        if placed < TEST_MIN_PLACED_DICE:
            failures.append("label %d: placed Dice %.3f < %.3f" % (r["label"], placed, TEST_MIN_PLACED_DICE))
        if adapted < TEST_MIN_ADAPTED_DICE:
            failures.append("label %d: adapted Dice %.3f < %.3f" % (r["label"], adapted, TEST_MIN_ADAPTED_DICE))
        if "moved_dice" in r and r["moved_dice"] < adapted - TEST_MAX_MOVED_LOSS:
            failures.append("label %d: moved protocol Dice %.3f < unmoved %.3f - %.2f"
                            % (r["label"], r["moved_dice"], adapted, TEST_MAX_MOVED_LOSS))
        if adapted < placed - TEST_MAX_ADAPTED_LOSS:
            failures.append("label %d: adapted Dice %.3f < placed Dice %.3f - %.3f"
                            % (r["label"], adapted, placed, TEST_MAX_ADAPTED_LOSS))
    for f in failures:
        print("real-mri test: FAILED: " + f, file=sys.stderr)
    if not failures:
        log("real-mri test: passed (placed Dice >= %.2f, adapted >= placed - %.2f) on labels %s"
            % (TEST_MIN_PLACED_DICE, TEST_MAX_ADAPTED_LOSS, " ".join(map(str, labels))))
    return 1 if failures else 0


def mean(values):
    values = [v for v in values if v is not None and isinstance(v, (int, float)) and math.isfinite(v)]
    return sum(values) / len(values) if values else None


def write_report(out_dir, rows, elastix_state, elastix_seconds, smsm, elastix_affine_seconds=None):
    os.makedirs(out_dir, exist_ok=True)
    fields = ["label", "volume_mm3", "prior_dice", "placed_dice", "adapted_dice", "adapted_hd95", "iterations",
              "converged", "generation_s", "segmentation_s", "fidelity", "elastix_dice", "elastix_hd95",
              "adapted_volume_mm3", "moved_dice", "placement_s", "placement_mi", "moved_segmentation_s"]
    with open(os.path.join(out_dir, "real-mri.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(fields)
        for r in rows:
            values = []
            for k in fields:
                v = r.get(k)
                if isinstance(v, bool):
                    v = "true" if v else "false"
                elif isinstance(v, float):
                    v = "%.4f" % v if math.isfinite(v) else ("inf" if math.isinf(v) else "nan")
                values.append("" if v is None else v)
            w.writerow(values)
    cores, cpu = machine()
    now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    elastix_col = lambda r: fmt(r.get("elastix_dice")) if "elastix_dice" in r else elastix_state
    lines = [
        "# Real MRI: the INIA19 macaque template, mirror protocol",
        "",
        "Written by `bash Utilities/benchmark.sh --real` (`Utilities/real-mri.py`). Debian's `mricron-data`: "
        "`inia19-t1-brain.nii.gz` and `inia19-NeuroMaps.nii.gz` (168 x 206 x 128, 0.5 mm). Image and labels are "
        "flipped by index along the first axis (same affine); the model is built from the flipped label L with the "
        "flipped image as sample image (`smsm generate FLIPPED_LABELS --label L --image FLIPPED_IMAGE`, defaults) "
        "and segments the unflipped image from its rest position (`smsm segment M.vtp IMAGE --placement rest`, defaults otherwise); the truth is "
        "label L + 1000. Prior: the flipped label L against the truth. Placed: `--iterations 0`. "
        "elastix: the flipped image registered to the image (affine then B-spline, Mattes mutual information, "
        "4 levels, adaptive stochastic gradient descent, 250 + 400 iterations per level, final grid 8 mm), "
        "once for all structures; transformix warps the flipped labels (nearest neighbour).",
        "",
        "Dice, volumes (of the truth) and HD95 (95% Hausdorff, mm: the 95th percentile of the surface-voxel distances "
        "of both directions pooled) are computed in numpy; ours are cross-checked against `smsm evaluate`. Times are "
        "wall-clock times of the `smsm` processes (reading and writing included).",
        "",
        "| label | volume (mm^3) | prior Dice | placed Dice | adapted Dice | adapted HD95 (mm) | iterations | "
        "fidelity | generation (s) | segmentation (s) | elastix Dice | elastix HD95 (mm) |",
        "|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        if "error" in r:
            lines.append("| %d | %.0f | %s | failed: %s | | | | | | | %s | %s |"
                         % (r["label"], r["volume_mm3"], fmt(r.get("prior_dice")), r["error"], elastix_col(r),
                            fmt(r.get("elastix_hd95"), 2)))
            continue
        it = "%s (%s)" % (r["iterations"], "converged" if r["converged"] else "not converged")
        lines.append("| %d | %.0f | %s | %s | %s | %s | %s | %s | %.2f | %.2f | %s | %s |"
                     % (r["label"], r["volume_mm3"], fmt(r["prior_dice"]), fmt(r["placed_dice"]),
                        fmt(r["adapted_dice"]), fmt(r["adapted_hd95"], 2), it, fmt(r.get("fidelity")),
                        r["generation_s"], r["segmentation_s"], elastix_col(r), fmt(r.get("elastix_hd95"), 2)))
    ok = [r for r in rows if "error" not in r]
    lines.append("| **mean** | | **%s** | **%s** | **%s** | %s | | %s | %s | %s | **%s** | %s |"
                 % (fmt(mean([r["prior_dice"] for r in ok])), fmt(mean([r["placed_dice"] for r in ok])),
                    fmt(mean([r["adapted_dice"] for r in ok])), fmt(mean([r["adapted_hd95"] for r in ok]), 2),
                    fmt(mean([r.get("fidelity") for r in ok])), fmt(mean([r["generation_s"] for r in ok]), 2),
                    fmt(mean([r["segmentation_s"] for r in ok]), 2),
                    fmt(mean([r.get("elastix_dice") for r in ok])) if any("elastix_dice" in r for r in ok)
                    else elastix_state, fmt(mean([r.get("elastix_hd95") for r in ok]), 2)))
    lines += [""]
    converged = sum(1 for r in ok if r["converged"])
    better = sum(1 for r in ok if r["adapted_dice"] > max(r["prior_dice"], r["placed_dice"]))
    lines.append("- Converged within the iteration cap: %d of %d structures." % (converged, len(ok)))
    lines.append("- Adapted Dice above both the prior and the placed Dice: %d of %d structures." % (better, len(ok)))
    if elastix_seconds is not None:
        lines.append("- elastix registration (both stages, one for all structures): %.1f s wall-clock."
                     % elastix_seconds)
    else:
        lines.append("- elastix: %s%s." % (elastix_state, " (Debian: `apt-get install elastix`)"
                                           if elastix_state == "not installed" else ""))
    moved_rows = [r for r in ok if "moved_dice" in r]
    if moved_rows:
        lines += ["", "## Moved protocol (issue 19): automatic placement",
                  "",
                  "The target image moved by a known rigid motion: %.0f degrees about %s through the image's "
                  "centre, then %.0f mm (the same voxels on a moved grid, affine = motion x affine, so that no "
                  "interpolation blurs the image and the truth is the same voxels); the same models segment it with "
                  "`smsm segment M.vtp MOVED_IMAGE --placement auto` (they place themselves from their placement "
                  "image, then adapt). Placement time: the `automatic_placement.seconds` of the JSON summary "
                  "(downsampling of the image included); elastix: its affine stage alone (the parameters above) "
                  "registering the flipped image to the moved image, the same pair." %
                  (MOTION_DEGREES, MOTION_AXIS, MOTION_TRANSLATION_MM),
                  "",
                  "| label | unmoved adapted Dice | moved adapted Dice | difference | placement (s) | "
                  "mutual information | segmentation (s) |",
                  "|---:|---:|---:|---:|---:|---:|---:|"]
        for r in moved_rows:
            lines.append("| %d | %s | %s | %+.3f | %s | %s | %s |"
                         % (r["label"], fmt(r["adapted_dice"]), fmt(r["moved_dice"]),
                            r["moved_dice"] - r["adapted_dice"], fmt(r.get("placement_s"), 2),
                            fmt(r.get("placement_mi")), fmt(r.get("moved_segmentation_s"), 2)))
        lines.append("| **mean** | **%s** | **%s** | | **%s** | | |"
                     % (fmt(mean([r["adapted_dice"] for r in moved_rows])),
                        fmt(mean([r["moved_dice"] for r in moved_rows])),
                        fmt(mean([r.get("placement_s") for r in moved_rows]), 2)))
        lines.append("")
        lines.append("- elastix affine stage on the same pair: %s." %
                     ("%.1f s wall-clock" % elastix_affine_seconds if elastix_affine_seconds is not None
                      else elastix_state))
        lines.append("")
    lines.append("- Adapted volume / truth volume: %s."
                 % ", ".join("%d: %.2f" % (r["label"], r["adapted_volume_mm3"] / r["volume_mm3"]) for r in ok))
    source = smsm_source(smsm)
    lines.append("- Measured: `%s` (%s), built from %s; harness `Utilities/real-mri.py` at commit %s."
                 % (smsm, smsm_version(smsm), "%s at commit %s" % (source, git_commit(source)) if source
                    else "an unknown source tree", git_commit(ROOT)))
    lines.append("- Machine: %s, %d cores (nproc); load average (1/5/15 min) before the run %s, after %s. "
                 "Run %s." % (cpu, cores, LOAD_BEFORE, load_average(), now))
    lines += ["", "Slice overlays (axial slice through the truth's centroid; red: ours adapted, cyan: elastix, "
              "yellow: truth):", ""]
    for r in ok:
        lines.append("![label %d](real-mri/label-%d.png)" % (r["label"], r["label"]))
    with open(os.path.join(out_dir, "real-mri.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    log("real-mri: wrote %s, %s and %s" % (os.path.join(out_dir, "real-mri.md"), os.path.join(out_dir, "real-mri.csv"),
                                           os.path.join(out_dir, "real-mri")))


if __name__ == "__main__":
    sys.exit(main())
