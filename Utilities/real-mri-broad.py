#!/usr/bin/env python3
"""The broad real-MRI benchmark (issue 24): every paired INIA19 label, the defaults, five conditions.

Every label L of the NeuroMaps atlas whose left (L) and right (L + 1000) structures both have at least
--min-volume mm^3 (65 labels at 100 mm^3) goes through the mirror protocol of real-mri.py: the model is built from
the flipped label L with the flipped image as sample image, and segments the unflipped image, whose label
L + 1000 is the truth. With the defaults throughout (`smsm generate FLIPPED --label L --image FLIPPED_IMAGE`,
`smsm segment MODEL TARGET`: automatic placement), under five conditions of the target:
  native   the 0.5 mm image as it is;
  1mm      sample and target averaged over 2 x 2 x 2 voxels (1 mm; labels by majority), so small structures are
           few voxels across; the models are built from the 1 mm sample;
  fov      the target embedded in a field of view 30 mm larger on every side, with tissue of our own design
           around the brain (cerebrospinal fluid, skull, scalp, fat, noise), as a whole-head scan has;
  moved20  the target's header moved by 15 degrees and 20 mm (voxels untouched);
  moved35  the header moved by 25 degrees and 35 mm.
For each result: the prior (flipped label against the truth), the placed model (`--iterations 0`), the adapted
model, the quality score and its review flag; on native, 1mm and fov also `--placement rest` (the model where it
lay in the sample; the moved conditions are compared with native's rest). elastix registers the flipped image to
each target (affine then B-spline, the parameters of real-mri.py), in the same run.

Failure cases for the quality score (--failures): a wrong start (`--placement none` with the model moved 30 mm),
and a target without the structure (the truth's region filled with the intensity around it).

Writes OUT/real-mri-broad.md, OUT/real-mri-broad.csv and OUT/real-mri-broad.png (a box plot per condition).
Usage:
  real-mri-broad.py [--smsm PATH] [--labels "3 109 ..."] [--conditions "native 1mm ..."] [--jobs N]
                    [--no-elastix] [--failures] [--work DIR] [--out DIR]
  real-mri-broad.py --test [--labels "3 109 153"]   the ctest: native condition, a few labels, thresholds below
Exit 0, 1 when --test thresholds fail, 77 (skip) when mricron-data, numpy or nibabel is missing.
"""

import argparse
import concurrent.futures
import csv
import importlib.util
import json
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SKIP = 77
CONDITIONS = ["native", "1mm", "fov", "moved20", "moved35"]
MOTIONS = {"moved20": (15.0, 20.0), "moved35": (25.0, 35.0)}
TEST_LABELS = "3 109 153"
TEST_MIN_ADAPTED = 0.75  # every test label's adapted Dice with the defaults (or the result is flagged)
TEST_MAX_LOSS = 0.02  # adapted >= placed - this

spec = importlib.util.spec_from_file_location("real_mri", os.path.join(HERE, "real-mri.py"))
real_mri = importlib.util.module_from_spec(spec)
try:
    spec.loader.exec_module(real_mri)
except SystemExit as exit_:
    sys.exit(exit_.code)
np = real_mri.np
nib = real_mri.nib
log = real_mri.log
fmt = real_mri.fmt
mean = real_mri.mean


def paired_labels(atlas, voxel_mm3, minimum):
    values, counts = np.unique(atlas, return_counts=True)
    count = dict(zip(values.tolist(), counts.tolist()))
    return sorted(v for v in count if 0 < v < 1000 and min(count[v], count.get(v + 1000, 0)) * voxel_mm3 >= minimum)


def downsample(image, labels, affine):
    """2 x 2 x 2 block average of the image, majority of the labels, and the 1 mm affine (voxel centres)."""
    shape = [s // 2 for s in image.shape[:3]]
    crop = tuple(slice(0, 2 * s) for s in shape)
    blocks = image[crop].astype(np.float32).reshape(shape[0], 2, shape[1], 2, shape[2], 2)
    coarse = blocks.mean(axis=(1, 3, 5))
    lab = labels[crop].reshape(shape[0], 2, shape[1], 2, shape[2], 2).transpose(0, 2, 4, 1, 3, 5).reshape(*shape, 8)
    votes = np.zeros(lab.shape, np.int8)
    for k in range(8):
        votes[..., k] = (lab == lab[..., k:k + 1]).sum(axis=-1)
    majority = np.take_along_axis(lab, votes.argmax(axis=-1)[..., None], axis=-1)[..., 0]
    scale = np.diag([2.0, 2.0, 2.0, 1.0])
    new_affine = affine @ scale
    new_affine[:3, 3] = (affine @ np.array([0.5, 0.5, 0.5, 1.0]))[:3]
    return coarse, majority, new_affine


def large_field_of_view(image, labels, affine, pad_mm=30.0, seed=5):
    """The image in a field of view pad_mm larger on every side, the brain at the same world position, with
    layers of tissue around it at ellipsoidal distances from the brain's box: fluid (dark), skull (darker), scalp
    (bright as white matter), fat (brighter), and noise outside the head."""
    spacing = np.sqrt((affine[:3, :3] ** 2).sum(axis=0))
    pad = [int(round(pad_mm / s)) for s in spacing]
    shape = [image.shape[d] + 2 * pad[d] for d in range(3)]
    out = np.zeros(shape, np.float32)
    lab = np.zeros(shape, labels.dtype)
    inner = tuple(slice(pad[d], pad[d] + image.shape[d]) for d in range(3))
    out[inner] = image
    lab[inner] = labels
    brain = out > 0
    idx = np.argwhere(brain)
    centre = (idx.min(axis=0) + idx.max(axis=0)) / 2.0
    half = (idx.max(axis=0) - idx.min(axis=0)) / 2.0 * spacing
    grids = np.meshgrid(*[(np.arange(shape[d]) - centre[d]) * spacing[d] for d in range(3)], indexing="ij")
    # Distance outside the brain's box-inscribed ellipsoid, in mm (approximately).
    r = np.sqrt(sum((g / h) ** 2 for g, h in zip(grids, half)))
    depth = (r - 1.0) * float(np.mean(half))
    bright = float(np.percentile(image[image > 0], 95))
    rng = np.random.default_rng(seed)
    layers = [(2.0, 0.15), (6.0, 0.05), (11.0, 0.85), (14.0, 1.1)]  # (outer depth mm, intensity / bright)
    tissue = np.full(shape, 0.02, np.float32)
    lower = -1e9
    for outer, level in layers:
        tissue[(depth > lower) & (depth <= outer)] = level
        lower = outer
    tissue = tissue * bright * (1.0 + 0.05 * rng.standard_normal(shape).astype(np.float32))
    out = np.where(brain, out, np.abs(tissue)).astype(np.float32)
    new_affine = affine.copy()
    new_affine[:3, 3] = (affine @ np.array([-pad[0], -pad[1], -pad[2], 1.0]))[:3]
    return out, lab, new_affine


def moved(shape, affine, degrees, millimetres):
    real_mri.MOTION_DEGREES = degrees
    real_mri.MOTION_TRANSLATION_MM = millimetres
    return real_mri.rigid_motion(shape, affine) @ affine


def save(array, affine, path, header=None):
    nib.save(nib.Nifti1Image(np.ascontiguousarray(array), affine, header), path)


def prepare(work, templates, conditions, failures):
    """Writes the samples and targets; returns a dict of data sets: samples (flipped image and labels) and
    targets (image, truth atlas and affine) per condition."""
    image_img = nib.load(os.path.join(templates, real_mri.IMAGE_NAME))
    labels_img = nib.load(os.path.join(templates, real_mri.LABELS_NAME))
    image = np.asanyarray(image_img.dataobj).astype(np.float32)
    atlas = np.asanyarray(labels_img.dataobj).astype(np.int16)
    affine = image_img.affine
    sets = {"samples": {}, "targets": {}, "atlas": atlas, "affine": affine}

    def sample(name, img, lab, aff):
        p_img, p_lab = os.path.join(work, "sample-%s-image.nii.gz" % name), os.path.join(work, "sample-%s-labels.nii.gz" % name)
        save(img[::-1], aff, p_img)
        save(lab[::-1], aff, p_lab)
        sets["samples"][name] = {"image": p_img, "labels": p_lab, "atlas": lab[::-1], "affine": aff}

    def target(name, img, lab, aff, sample_name):
        path = os.path.join(work, "target-%s.nii.gz" % name)
        save(img, aff, path)
        sets["targets"][name] = {"image": path, "atlas": lab, "affine": aff, "sample": sample_name, "array": img}

    sample("native", image, atlas, affine)
    if "native" in conditions or failures:
        target("native", image, atlas, affine, "native")
    if "1mm" in conditions:
        c_img, c_lab, c_aff = downsample(image, atlas, affine)
        sample("1mm", c_img, c_lab, c_aff)
        target("1mm", c_img, c_lab, c_aff, "1mm")
    if "fov" in conditions:
        f_img, f_lab, f_aff = large_field_of_view(image, atlas, affine)
        target("fov", f_img, f_lab, f_aff, "native")
    for name, (degrees, mm) in MOTIONS.items():
        if name in conditions:
            target(name, image, atlas, moved(image.shape, affine, degrees, mm), "native")
    return sets


def dice_of(path, truth, affine):
    data = real_mri.read_mask_on(path, truth.shape, affine)
    return real_mri.dice(data != 0, truth)


def segment(smsm, model, target, out, log_file, extra=()):
    cmd = [smsm, "segment", model, target, "-o", out, "--json"] + list(extra)
    text, seconds = real_mri.run(cmd, log_file)
    return real_mri.parse_json(text), seconds


def quality_fields(j):
    q = j.get("quality") or {}
    placement = j.get("automatic_placement") or {}
    return {"quality": q.get("score"), "review": q.get("review"), "placement_mi": placement.get("mutual_information"),
            "placement_trusted": placement.get("trusted"), "converged": j.get("converged"),
            "iterations": j.get("iterations"), "contour_active": q.get("confident_contour_share")}


def run_label(smsm, work, sets, label, conditions, failures):
    """Every run of one label; returns a list of rows (one per condition and failure case)."""
    rows = []
    d = os.path.join(work, "label-%d" % label)
    os.makedirs(d, exist_ok=True)
    log_file = os.path.join(d, "commands.log")
    open(log_file, "w").close()
    models = {}
    rest = {}
    needed = sorted({sets["targets"][c]["sample"] for c in conditions} | ({"native"} if failures else set()))
    for name in needed:
        s = sets["samples"][name]
        model = os.path.join(d, "model-%s.vtp" % name)
        try:
            _, seconds = real_mri.run([smsm, "generate", s["labels"], "--label", str(label), "--image", s["image"],
                                       "-o", model, "--json"], log_file)
            models[name] = (model, seconds)
        except RuntimeError as error:
            rows.append({"label": label, "condition": name, "error": "generate: " + str(error).splitlines()[0]})
    for condition in conditions:
        t = sets["targets"][condition]
        if t["sample"] not in models:
            continue
        model, generation_s = models[t["sample"]]
        truth = t["atlas"] == label + 1000
        prior = sets["samples"][t["sample"]]["atlas"] == label
        voxel = float(abs(np.linalg.det(t["affine"][:3, :3])))
        row = {"label": label, "condition": condition, "volume_mm3": float(truth.sum()) * voxel,
               "generation_s": generation_s}
        if prior.shape == truth.shape:
            row["prior_dice"] = real_mri.dice(prior, truth)
        try:
            placed = os.path.join(d, "%s-placed.nii.gz" % condition)
            j0, _ = segment(smsm, model, t["image"], placed, log_file, ["--iterations", "0"])
            row["placed_dice"] = dice_of(placed, truth, t["affine"])
            adapted = os.path.join(d, "%s-adapted.nii.gz" % condition)
            j, row["segmentation_s"] = segment(smsm, model, t["image"], adapted, log_file)
            row["adapted_dice"] = dice_of(adapted, truth, t["affine"])
            row.update(quality_fields(j))
            row["json"] = j
            if condition in ("native", "1mm", "fov"):
                rested = os.path.join(d, "%s-rest.nii.gz" % condition)
                segment(smsm, model, t["image"], rested, log_file, ["--placement", "rest"])
                rest[condition] = dice_of(rested, truth, t["affine"])
                row["rest_dice"] = rest[condition]
        except RuntimeError as error:
            row["error"] = str(error).splitlines()[-1][:300]
        rows.append(row)
    for row in rows:
        if "rest_dice" not in row and row.get("condition", "").startswith("moved") and "native" in rest:
            row["rest_dice"] = rest["native"]
    if failures and "native" in models:
        model = models["native"][0]
        t = sets["targets"]["native"]
        truth = t["atlas"] == label + 1000
        # A wrong start: the model moved 30 mm (a fixed direction per label), no automatic placement.
        rng = np.random.default_rng(label)
        v = rng.standard_normal(3)
        v *= 30.0 / np.linalg.norm(v)
        tfm = os.path.join(d, "wrong-start.tfm")
        with open(tfm, "w") as f:
            f.write("#Insight Transform File V1.0\n#Transform 0\nTransform: TranslationTransform_double_3_3\n"
                    "Parameters: %r %r %r\nFixedParameters: \n" % tuple(float(x) for x in v))
        cases = [("wrong start", t["image"], ["--placement", "none", "--initial-transform", tfm])]
        # A target without the structure: the image cut 5 mm beyond the structure's box, keeping the largest part
        # (a scan whose field of view misses the structure).
        idx = np.argwhere(truth)
        lo, hi = idx.min(axis=0) - 10, idx.max(axis=0) + 10
        slabs = []
        for axis in range(3):
            slabs.append((max(0, lo[axis]), axis, 0, max(0, lo[axis])))
            slabs.append((truth.shape[axis] - min(truth.shape[axis], hi[axis] + 1), axis, min(truth.shape[axis], hi[axis] + 1), truth.shape[axis]))
        _, axis, first, last = max(slabs)
        cut = [slice(None)] * 3
        cut[axis] = slice(first, last)
        offset = np.zeros(4)
        offset[axis], offset[3] = first, 1.0
        cut_affine = t["affine"].copy()
        cut_affine[:3, 3] = (t["affine"] @ offset)[:3]
        erased_path = os.path.join(d, "target-without.nii.gz")
        save(np.ascontiguousarray(t["array"][tuple(cut)]), cut_affine, erased_path)
        cut_truth = truth[tuple(cut)]
        cases.append(("without structure", erased_path, []))
        for name, target_path, extra in cases:
            row = {"label": label, "condition": name, "volume_mm3": float(truth.sum()) * 0.125}
            try:
                out = os.path.join(d, name.replace(" ", "-") + ".nii.gz")
                j, row["segmentation_s"] = segment(smsm, model, target_path, out, log_file, extra)
                if name == "without structure":
                    row["adapted_dice"] = dice_of(out, cut_truth, cut_affine)
                else:
                    row["adapted_dice"] = dice_of(out, truth, t["affine"])
                row.update(quality_fields(j))
                row["json"] = j
            except RuntimeError as error:
                row["error"] = str(error).splitlines()[-1][:300]
            rows.append(row)
    return rows


def elastix_dice(work, sets, conditions, labels, threads, reuse=False):
    """Per condition, elastix's warped flipped labels scored against the truth: {(condition, label): Dice}."""
    out = {}
    for condition in conditions:
        t = sets["targets"][condition]
        s = sets["samples"][t["sample"]]
        d = os.path.join(work, "elastix-" + condition)
        os.makedirs(d, exist_ok=True)
        log_file = os.path.join(d, "commands.log")
        cached = os.path.join(d, "elastix", "labels", "result.nii.gz")
        try:
            if reuse and os.path.exists(cached) and os.path.exists(os.path.join(d, "seconds.txt")):
                warped_path = cached
                with open(os.path.join(d, "seconds.txt")) as f:
                    seconds = float(f.read())
            else:
                warped_path, seconds = real_mri.run_elastix(d, t["image"], s["image"], s["labels"], log_file, threads)
                with open(os.path.join(d, "seconds.txt"), "w") as f:
                    f.write("%.1f" % seconds)
        except RuntimeError as error:
            log("elastix %s failed: %s" % (condition, str(error).splitlines()[0]))
            continue
        warped = np.rint(real_mri.read_mask_on(warped_path, t["atlas"].shape, t["affine"])).astype(np.int32)
        for label in labels:
            out[(condition, label)] = real_mri.dice(warped == label, t["atlas"] == label + 1000)
        out[(condition, "seconds")] = seconds
        log("elastix %s: %.0f s" % (condition, seconds))
    return out


def roc_area(negatives, positives):
    """Probability that a positive's score exceeds a negative's (ties count half)."""
    if not negatives or not positives:
        return None
    wins = sum((p > n) + 0.5 * (p == n) for p in positives for n in negatives)
    return wins / (len(positives) * len(negatives))


def box_plot(path, groups):
    """A box plot (min, quartiles, median, max, and every point) of Dice per group, as a PNG."""
    width, height, left, top, bottom = 120 * len(groups) + 80, 420, 60, 20, 60
    canvas = np.full((height, width), real_mri.BLACK, np.uint8)
    plot_h = height - top - bottom

    def y_of(v):
        return int(round(top + (1.0 - v) * plot_h))
    for tick in range(0, 11, 2):
        y = y_of(tick / 10.0)
        canvas[y, left - 4:width - 10] = real_mri.GREYS // 3
        real_mri.draw_text(canvas, 8, y - 3, "%.1f" % (tick / 10.0), real_mri.WHITE)
    for g, (name, values) in enumerate(groups):
        x0 = left + 20 + 120 * g
        values = sorted(v for v in values if v is not None and math.isfinite(v))
        if values:
            q = np.percentile(values, [0, 25, 50, 75, 100])
            canvas[y_of(q[4]):y_of(q[0]) + 1, x0 + 40] = real_mri.WHITE
            canvas[y_of(q[3]):y_of(q[1]) + 1, x0 + 20:x0 + 61] = real_mri.OURS
            canvas[y_of(q[2]) - 1:y_of(q[2]) + 2, x0 + 20:x0 + 61] = real_mri.WHITE
            for k, v in enumerate(values):
                canvas[y_of(v) - 1:y_of(v) + 2, x0 + 70 + (k % 5) * 4:x0 + 72 + (k % 5) * 4] = real_mri.TRUTH
        real_mri.draw_text(canvas, x0, height - bottom + 12, name, real_mri.WHITE)
        real_mri.draw_text(canvas, x0, height - bottom + 26, "n %d" % len(values), real_mri.WHITE)
    real_mri.draw_text(canvas, left, height - 18, "adapted dice per condition", real_mri.WHITE)
    real_mri.write_png(path, canvas)


def summarise(rows, elastix, conditions):
    lines = []
    header = ("| condition | labels | prior | placed | adapted | rest | elastix | adapted - elastix | "
              "auto within 0.01 of rest | adapted >= placed - 0.005 | below prior | below placed | under 0.5 | "
              "under 0.5 not flagged | flagged | worst 5 (label: Dice) | median time (s) |")
    lines += [header, "|---|" + "---:|" * (header.count("|") - 2)]
    for condition in conditions:
        ok = [r for r in rows if r["condition"] == condition and "adapted_dice" in r]
        failed = [r for r in rows if r["condition"] == condition and "error" in r]
        if not ok and not failed:
            continue
        ela = [elastix.get((condition, r["label"])) for r in ok]
        within = [r for r in ok if r.get("rest_dice") is not None]
        worst = sorted(ok, key=lambda r: r["adapted_dice"])[:5]
        times = sorted((r.get("generation_s") or 0) + (r.get("segmentation_s") or 0) for r in ok)
        mean_adapted, mean_ela = mean([r["adapted_dice"] for r in ok]), mean(ela)
        lines.append("| %s | %d%s | %s | %s | %s | %s | %s | %s | %d of %d | %d of %d | %d | %d | %d | %d | %d | %s | %s |" % (
            condition, len(ok), " (%d failed)" % len(failed) if failed else "",
            fmt(mean([r.get("prior_dice") for r in ok])), fmt(mean([r.get("placed_dice") for r in ok])),
            fmt(mean_adapted), fmt(mean([r.get("rest_dice") for r in ok])), fmt(mean_ela),
            "%+.3f" % (mean_adapted - mean_ela) if mean_adapted is not None and mean_ela is not None else "-",
            sum(1 for r in within if r["adapted_dice"] >= r["rest_dice"] - 0.01), len(within),
            sum(1 for r in ok if r.get("placed_dice") is not None and r["adapted_dice"] >= r["placed_dice"] - 0.005),
            sum(1 for r in ok if r.get("placed_dice") is not None),
            sum(1 for r in ok if r.get("prior_dice") is not None and r["adapted_dice"] < r["prior_dice"]),
            sum(1 for r in ok if r.get("placed_dice") is not None and r["adapted_dice"] < r["placed_dice"]),
            sum(1 for r in ok if r["adapted_dice"] < 0.5),
            sum(1 for r in ok if r["adapted_dice"] < 0.5 and not r.get("review")),
            sum(1 for r in ok if r.get("review")),
            ", ".join("%d: %.2f" % (r["label"], r["adapted_dice"]) for r in worst),
            fmt(times[len(times) // 2], 2) if times else "-"))
    return lines


def write_report(out, rows, elastix, conditions, labels, args):
    os.makedirs(out, exist_ok=True)
    fields = ["label", "condition", "volume_mm3", "prior_dice", "placed_dice", "adapted_dice", "rest_dice",
              "elastix_dice", "quality", "review", "placement_mi", "placement_trusted", "contour_active",
              "converged", "iterations", "generation_s", "segmentation_s", "error"]
    with open(os.path.join(out, "real-mri-broad.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(fields)
        for r in rows:
            r["elastix_dice"] = elastix.get((r["condition"], r["label"]))
            w.writerow(["" if r.get(k) is None else ("%.4f" % r[k] if isinstance(r[k], float) else r[k])
                        for k in fields])
    with open(os.path.join(out, "real-mri-broad.json"), "w") as f:
        json.dump([{k: v for k, v in r.items()} for r in rows], f, default=str)
    done = [c for c in conditions if any(r["condition"] == c for r in rows)]
    box_plot(os.path.join(out, "real-mri-broad.png"),
             [(c, [r.get("adapted_dice") for r in rows if r["condition"] == c]) for c in done] +
             [("elastix " + c, [elastix.get((c, l)) for l in labels]) for c in done[:1]])
    lines = ["# Broad real-MRI benchmark: every paired INIA19 label, the defaults, five conditions", "",
             "Written by `Utilities/real-mri-broad.py` (`bash Utilities/benchmark.sh --real`). %d labels (left and "
             "right structure each at least %g mm^3), the mirror protocol, `smsm generate` and `smsm segment` with "
             "the defaults (automatic placement). Conditions: native 0.5 mm; 1 mm (sample and target averaged over "
             "2 x 2 x 2 voxels); fov (the target in a field of view 30 mm larger on every side, with fluid, skull, "
             "scalp and fat around the brain); moved20 and moved35 (the target's header moved by 15 degrees and 20 "
             "mm, and by 25 degrees and 35 mm). Rest: `--placement rest` (moved conditions: native's). elastix: "
             "affine then B-spline, per condition. Flagged: the quality score below its review threshold."
             % (len(labels), args.min_volume), "",
             "Machine: %d cores, %s; load before %s." % (real_mri.machine()[0], real_mri.machine()[1],
                                                       real_mri.LOAD_BEFORE), ""]
    lines += summarise(rows, elastix, conditions + ["wrong start", "without structure"])
    for key in conditions:
        if (key, "seconds") in elastix:
            lines.append("")
            lines.append("- elastix on %s: %.0f s." % (key, elastix[(key, "seconds")]))
    small = [r for r in rows if r["condition"] in ("native", "1mm") and "adapted_dice" in r and r["volume_mm3"] < 300]
    refused = [r for r in rows if "error" in r]
    if small:
        lines += ["", "## Labels of 100-300 mm^3", "", "| condition | labels | prior | placed | adapted | rest |",
                  "|---|---:|---:|---:|---:|---:|"]
        for c in ("native", "1mm"):
            s = [r for r in small if r["condition"] == c]
            if s:
                lines.append("| %s | %d | %s | %s | %s | %s |" % (
                    c, len(s), fmt(mean([r.get("prior_dice") for r in s])), fmt(mean([r["placed_dice"] for r in s])),
                    fmt(mean([r["adapted_dice"] for r in s])), fmt(mean([r.get("rest_dice") for r in s]))))
    if refused:
        lines += ["", "Refused with an error (no segmentation written): %d runs: %s." % (
            len(refused), ", ".join("%d %s" % (r["label"], r["condition"]) for r in refused))]
    scored = [r for r in rows if r.get("quality") is not None and "adapted_dice" in r]
    bad = [r["quality"] for r in scored if r["adapted_dice"] < 0.5]
    good = [r["quality"] for r in scored if r["adapted_dice"] > 0.8]
    area = roc_area(bad, good)
    lines += ["", "## Quality score", "",
              "Results with Dice under 0.5: %d; above 0.8: %d. ROC area of the quality score separating them: %s. "
              "Flagged for review: %d of %d results; results under 0.5 that are not flagged: %d."
              % (len(bad), len(good), fmt(area), sum(1 for r in scored if r.get("review")), len(scored),
                 sum(1 for r in scored if r["adapted_dice"] < 0.5 and not r.get("review")))]
    lines += ["", "![Adapted Dice per condition](real-mri-broad.png)", ""]
    lines += ["## Every result", "", "| label | mm^3 | condition | prior | placed | adapted | rest | elastix | quality | "
              "flag | placement MI | error |", "|---:|---:|---|---:|---:|---:|---:|---:|---:|---|---:|---|"]
    for r in sorted(rows, key=lambda r: (r["label"], r["condition"])):
        lines.append("| %d | %.0f | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            r["label"], r.get("volume_mm3") or 0, r["condition"], fmt(r.get("prior_dice")), fmt(r.get("placed_dice")),
            fmt(r.get("adapted_dice")), fmt(r.get("rest_dice")), fmt(elastix.get((r["condition"], r["label"]))),
            fmt(r.get("quality"), 2), "review" if r.get("review") else "", fmt(r.get("placement_mi")),
            r.get("error", "")))
    with open(os.path.join(out, "real-mri-broad.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    log("wrote %s" % os.path.join(out, "real-mri-broad.md"))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--smsm", default=None)
    parser.add_argument("--labels", default=None, help="labels (default: every paired label of --min-volume)")
    parser.add_argument("--min-volume", type=float, default=100.0, help="mm^3 (default %(default)s)")
    parser.add_argument("--conditions", default=" ".join(CONDITIONS))
    parser.add_argument("--templates", default=real_mri.TEMPLATES)
    parser.add_argument("--work", default=None)
    parser.add_argument("--out", default=os.path.join(os.path.dirname(HERE), "Documentation", "benchmarks"))
    parser.add_argument("--jobs", type=int, default=max(1, (os.cpu_count() or 2) // 2))
    parser.add_argument("--threads", type=int, default=0, help="elastix threads")
    parser.add_argument("--no-elastix", action="store_true")
    parser.add_argument("--failures", action="store_true", help="also the failure cases of the quality score")
    parser.add_argument("--test", action="store_true")
    parser.add_argument("--resume", action="store_true", help="keep the labels already in WORK/rows.jsonl")
    parser.add_argument("--report-only", action="store_true", help="write the report from WORK/rows.jsonl")
    args = parser.parse_args()
    smsm = os.path.abspath(args.smsm) if args.smsm else real_mri.default_smsm()
    if not os.path.exists(os.path.join(args.templates, real_mri.LABELS_NAME)):
        print("real-mri-broad: mricron-data is not installed (apt-get install mricron-data)", file=sys.stderr)
        return SKIP if args.test else 2
    conditions = ["native"] if args.test else args.conditions.split()
    work = os.path.abspath(args.work or os.path.join(os.getcwd(), "real-mri-broad" + ("-test" if args.test else "")))
    os.makedirs(work, exist_ok=True)
    sets = prepare(work, args.templates, conditions, args.failures)
    voxel = float(abs(np.linalg.det(sets["affine"][:3, :3])))
    labels = [int(x) for x in (args.labels or (TEST_LABELS if args.test else "")).replace(",", " ").split()] or \
        paired_labels(sets["atlas"], voxel, args.min_volume)
    log("real-mri-broad: %d labels, conditions %s, %d jobs, smsm %s" % (len(labels), " ".join(conditions),
                                                                         args.jobs, smsm))
    rows = []
    start = time.time()
    # Rows are appended to WORK/rows.jsonl as each label finishes; --resume keeps the labels already there.
    journal = os.path.join(work, "rows.jsonl")
    if (args.resume or args.report_only) and os.path.exists(journal):
        with open(journal) as f:
            rows = [json.loads(line) for line in f if line.strip()]
        done = {r["label"] for r in rows}
        labels_to_run = [] if args.report_only else [label for label in labels if label not in done]
        log("resuming: %d labels done, %d to run" % (len(done), len(labels_to_run)))
    else:
        open(journal, "w").close()
        labels_to_run = labels
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(run_label, smsm, work, sets, label, conditions, args.failures): label
                   for label in labels_to_run}
        for future in concurrent.futures.as_completed(futures):
            result = future.result()
            with open(journal, "a") as f:
                for r in result:
                    f.write(json.dumps(r, default=str) + "\n")
            for r in result:
                rows.append(r)
                log("label %4d %-17s placed %s adapted %s rest %s quality %s%s%s" % (
                    r["label"], r["condition"], fmt(r.get("placed_dice")), fmt(r.get("adapted_dice")),
                    fmt(r.get("rest_dice")), fmt(r.get("quality"), 2), " REVIEW" if r.get("review") else "",
                    ("  error: " + r["error"]) if "error" in r else ""))
    log("ours: %.0f s" % (time.time() - start))
    if args.test:
        failures = []
        for r in rows:
            if "error" in r:
                failures.append("label %d: %s" % (r["label"], r["error"]))
            elif r["adapted_dice"] < TEST_MIN_ADAPTED and not r.get("review"):
                failures.append("label %d: adapted Dice %.3f < %.2f and not flagged for review"
                                % (r["label"], r["adapted_dice"], TEST_MIN_ADAPTED))
            elif r["adapted_dice"] < r["placed_dice"] - TEST_MAX_LOSS:
                failures.append("label %d: adapted %.3f < placed %.3f - %.2f"
                                % (r["label"], r["adapted_dice"], r["placed_dice"], TEST_MAX_LOSS))
        for f in failures:
            print("real-mri-broad test: FAILED: " + f, file=sys.stderr)
        if not failures:
            log("real-mri-broad test: passed on labels %s" % " ".join(map(str, labels)))
        return 1 if failures else 0
    done_labels = sorted({r["label"] for r in rows})
    elastix = {} if args.no_elastix else elastix_dice(work, sets, conditions, done_labels, args.threads,
                                                      reuse=args.resume or args.report_only)
    write_report(args.out, rows, elastix, conditions, done_labels, args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
