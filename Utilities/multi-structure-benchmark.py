#!/usr/bin/env python3
"""Several structures at once on a real MRI (issue 26): joint against one-by-one, INIA19, mirror protocol.

The set: neighbouring deep structures of the NeuroMaps atlas around label 3 (the caudate-like label of
real-mri.md) and the thalamic and basal-ganglia labels next to it: starting from --seed, the paired label (L and
L + 1000 both present, each 20-3000 mm^3) with the most voxel faces shared with the set so far is added, until
--count labels (12 by default). mricron-data ships the atlas without its label names, so the labels are named by
their NeuroMaps number, volume and centre (LPS mm) in the report.

Mirror protocol (real-mri.py): image and labels flipped by index along the first axis (same affine); the models are
built from the flipped labels L with the flipped image as sample image, and segment the unflipped image, whose
labels L + 1000 are the truth. Defaults throughout (automatic placement).
  joint       smsm generate FLIPPED_LABELS --labels L1,...,LN --image FLIPPED_IMAGE -o set.vtp
              smsm segment set.vtp IMAGE -o joint.nii.gz               (one label map)
  one-by-one  smsm generate FLIPPED_LABELS --label L --image FLIPPED_IMAGE -o L.vtp; smsm segment L.vtp IMAGE
              for each L (each placed by itself)
Measured: the voxels claimed by two structures or more (one-by-one; joint has one label per voxel), Dice per label
against the truth, the wall time of the set against the sum of the one-by-one times, and the time and peak memory
(largest resident set of the generate and segment processes) of the joint run for --scaling sets (10, 30, 60).

Writes OUT/multi-structure.md and OUT/multi-structure.csv.
Usage: multi-structure-benchmark.py [--smsm PATH] [--seed 3] [--count 12] [--scaling "10 30 60"] [--work DIR]
                                    [--out DIR]
Exit 0, 2 when mricron-data, numpy or nibabel is missing.
"""

import argparse
import csv
import importlib.util
import os
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
spec = importlib.util.spec_from_file_location("real_mri", os.path.join(HERE, "real-mri.py"))
real_mri = importlib.util.module_from_spec(spec)
spec.loader.exec_module(real_mri)
np = real_mri.np
nib = real_mri.nib
log = real_mri.log

MIN_VOLUME = 20.0
MAX_VOLUME = 3000.0
SMALL = 500.0  # mm^3: the small structures


def timed(cmd, log_file):
    """Runs cmd; returns (stdout, wall seconds, peak resident memory in MB of the process)."""
    start = time.perf_counter()
    with open(log_file, "a") as f:
        f.write("$ " + " ".join(cmd) + "\n")
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=f, text=True)
        out = proc.stdout.read()
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        f.write(out + "\n")
    seconds = time.perf_counter() - start
    if proc.returncode != 0:
        raise RuntimeError("%s failed (exit %d); see %s" % (" ".join(cmd), proc.returncode, log_file))
    return out, seconds, usage.ru_maxrss / 1024.0


def contacts(labels):
    """Voxel faces shared by each pair of labels below 1000: {label: {neighbour: faces}}."""
    neighbours = {}
    for axis in range(3):
        first = [slice(None)] * 3
        second = [slice(None)] * 3
        first[axis] = slice(0, -1)
        second[axis] = slice(1, None)
        x = labels[tuple(first)].ravel()
        y = labels[tuple(second)].ravel()
        m = (x != y) & (x > 0) & (y > 0) & (x < 1000) & (y < 1000)
        pairs, counts = np.unique(np.stack([np.minimum(x[m], y[m]), np.maximum(x[m], y[m])], 1), axis=0,
                                  return_counts=True)
        for (p, q), n in zip(pairs.tolist(), counts.tolist()):
            neighbours.setdefault(p, {})[q] = neighbours.get(p, {}).get(q, 0) + n
            neighbours.setdefault(q, {})[p] = neighbours.get(q, {}).get(p, 0) + n
    return neighbours


def choose_set(labels, voxel, seed, count):
    values, counts = np.unique(labels, return_counts=True)
    volume = {int(v): float(c) * voxel for v, c in zip(values, counts)}
    usable = {v for v in volume if 0 < v < 1000 and MIN_VOLUME <= volume[v] <= MAX_VOLUME
              and MIN_VOLUME <= volume.get(v + 1000, 0.0)}
    if seed not in usable:
        raise SystemExit("multi-structure: the seed label %d is not a usable paired label" % seed)
    neighbours = contacts(labels)
    chosen = [seed]
    while len(chosen) < count:
        shared = {}
        for c in chosen:
            for q, n in neighbours.get(c, {}).items():
                if q in usable and q not in chosen:
                    shared[q] = shared.get(q, 0) + n
        if not shared:
            break
        chosen.append(max(sorted(shared), key=lambda q: shared[q]))
    return chosen, volume


def dice(a, b):
    total = int(a.sum()) + int(b.sum())
    return 2.0 * int(np.logical_and(a, b).sum()) / total if total else float("nan")


def run_joint(smsm, work, flipped_labels, flipped_image, image_path, chosen, log_file, tag):
    model = os.path.join(work, "set-%s.vtp" % tag)
    out = os.path.join(work, "joint-%s.nii.gz" % tag)
    _, gen_s, gen_mb = timed([smsm, "generate", flipped_labels, "--image", flipped_image, "--labels",
                              ",".join(map(str, chosen)), "-o", model, "--json"], log_file)
    seg_out, seg_s, seg_mb = timed([smsm, "segment", model, image_path, "-o", out, "--json"], log_file)
    summary = real_mri.parse_json(seg_out)
    return out, gen_s, seg_s, max(gen_mb, seg_mb), summary


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--smsm", default=None)
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--count", type=int, default=12)
    parser.add_argument("--scaling", default="10 30 60")
    parser.add_argument("--templates", default=real_mri.TEMPLATES)
    parser.add_argument("--work", default=os.path.join(ROOT, "build", "multi-structure"))
    parser.add_argument("--out", default=os.path.join(ROOT, "Documentation", "benchmarks"))
    args = parser.parse_args()
    smsm = os.path.abspath(args.smsm) if args.smsm else real_mri.default_smsm()
    image_path = os.path.join(args.templates, real_mri.IMAGE_NAME)
    labels_path = os.path.join(args.templates, real_mri.LABELS_NAME)
    if not (os.path.exists(image_path) and os.path.exists(labels_path)):
        print("multi-structure: install Debian's mricron-data", file=sys.stderr)
        return 2
    os.makedirs(args.work, exist_ok=True)
    log_file = os.path.join(args.work, "log.txt")
    open(log_file, "w").close()
    load_before = real_mri.load_average()

    image, affine = real_mri.load(image_path)
    labels, _ = real_mri.load(labels_path)
    labels = np.asarray(labels).astype(np.int32).reshape(labels.shape[:3])
    spacing = np.sqrt((affine[:3, :3] ** 2).sum(axis=0))
    voxel = float(np.prod(spacing))
    flipped_image = os.path.join(args.work, "flipped-image.nii.gz")
    flipped_labels = os.path.join(args.work, "flipped-labels.nii.gz")
    nib.save(nib.Nifti1Image(np.asarray(image)[::-1].astype(np.float32), affine), flipped_image)
    sample = labels[::-1]
    # The sample holds only the left labels (below 1000), as the one-by-one models see them.
    nib.save(nib.Nifti1Image(np.where(sample < 1000, sample, 0).astype(np.int16), affine), flipped_labels)

    counts = sorted({args.count} | {int(n) for n in args.scaling.split()})
    chosen_all, volume = choose_set(sample, voxel, args.seed, max(counts) + 20)
    chosen = chosen_all[:args.count]
    log("set of %d: %s" % (len(chosen), " ".join(map(str, chosen))))

    # Joint.
    joint_path, gen_s, seg_s, joint_mb, summary = run_joint(smsm, args.work, flipped_labels, flipped_image,
                                                             image_path, chosen, log_file, str(args.count))
    joint = real_mri.read_mask_on(joint_path, labels.shape, affine)
    quality = {s["label"]: s["quality"]["score"] for s in summary.get("structures", [])}

    # One by one.
    rows = []
    claims = np.zeros(labels.shape, np.uint8)
    alone_seconds = 0.0
    alone_mb = 0.0
    for label in chosen:
        model = os.path.join(args.work, "label-%d.vtp" % label)
        out = os.path.join(args.work, "label-%d.nii.gz" % label)
        _, g, gm = timed([smsm, "generate", flipped_labels, "--label", str(label), "--image", flipped_image, "-o",
                          model], log_file)
        _, s, sm = timed([smsm, "segment", model, image_path, "-o", out], log_file)
        alone_seconds += g + s
        alone_mb = max(alone_mb, gm, sm)
        mask = real_mri.read_mask_on(out, labels.shape, affine) != 0
        claims += mask.astype(np.uint8)
        truth = labels == label + 1000
        centre = affine[:3, :3] @ np.argwhere(truth).mean(axis=0) + affine[:3, 3]
        rows.append({"label": label, "volume_mm3": volume[label + 1000] if label + 1000 in volume else float("nan"),
                     "centre_lps": "%.0f %.0f %.0f" % (-centre[0], -centre[1], centre[2]),
                     "dice_alone": dice(mask, truth), "dice_joint": dice(joint == label, truth),
                     "quality_joint": quality.get(label, float("nan"))})
        log("label %d: alone %.3f joint %.3f" % (label, rows[-1]["dice_alone"], rows[-1]["dice_joint"]))
    values, volumes = np.unique(labels, return_counts=True)
    truth_volume = dict(zip(values.tolist(), (volumes * voxel).tolist()))
    for row in rows:
        row["volume_mm3"] = truth_volume.get(row["label"] + 1000, float("nan"))
    overlap_alone = int((claims > 1).sum())
    overlap_mm3 = overlap_alone * voxel

    # Scaling: the joint run for larger sets.
    scaling = []
    skipped = []
    for n in counts:
        if n == args.count:
            scaling.append((n, gen_s, seg_s, joint_mb))
            continue
        # A label that cannot be modelled (its every component under the minimum component volume) is named by
        # generate's message; it is left out and the next neighbour taken.
        while True:
            try:
                _, g, s, mb, _ = run_joint(smsm, args.work, flipped_labels, flipped_image, image_path,
                                           chosen_all[:n], log_file, str(n))
                break
            except RuntimeError:
                with open(log_file) as f:
                    found = re.findall(r"Structure label (\d+):", f.read())
                if not found or int(found[-1]) not in chosen_all[:n]:
                    raise
                log("label %s cannot be modelled; left out of the sets" % found[-1])
                skipped.append(int(found[-1]))
                chosen_all.remove(int(found[-1]))
        scaling.append((n, g, s, mb))
        log("scaling %d: generate %.1f s, segment %.1f s, %.0f MB" % (n, g, s, mb))
    load_after = real_mri.load_average()

    # Report.
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "multi-structure.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        writer.writeheader()
        writer.writerows(rows)
    mean_alone = float(np.mean([r["dice_alone"] for r in rows]))
    mean_joint = float(np.mean([r["dice_joint"] for r in rows]))
    at_least = sum(1 for r in rows if r["dice_joint"] >= r["dice_alone"])
    small = [r for r in rows if r["volume_mm3"] < SMALL]
    large = [r for r in rows if r["volume_mm3"] >= SMALL]
    gain = lambda rs: float(np.mean([r["dice_joint"] - r["dice_alone"] for r in rs])) if rs else float("nan")
    cpus, cpu = real_mri.machine()
    f = real_mri.fmt
    lines = [
        "# Several structures at once: joint against one-by-one (INIA19, mirror protocol)",
        "",
        "Written by `Utilities/multi-structure-benchmark.py` (issue 26). Debian's `mricron-data`: the INIA19 T1 "
        "template (0.5 mm) and its NeuroMaps labels. The models are built from the flipped labels L with the "
        "flipped image as sample image and segment the unflipped image; the truth is label L + 1000. Defaults "
        "throughout (automatic placement). Joint: one model of the %d structures (`smsm generate --labels`), one "
        "`smsm segment` (one placement for the union, each structure adapts, one label per voxel; "
        "[JointSegmentation.md](../JointSegmentation.md)). One-by-one: a model and a segmentation per label, each "
        "placed by itself." % len(chosen),
        "",
        "The set: from label %d (the caudate-like label of [real-mri.md](real-mri.md)), the paired label "
        "(%g-%g mm^3) that shares the most voxel faces with the set so far, until %d labels: the structures "
        "around the basal ganglia and the thalamus. mricron-data ships the atlas without a table of names, so "
        "each is named by its NeuroMaps number, its volume and the centre of its truth (LPS mm)."
        % (args.seed, MIN_VOLUME, MAX_VOLUME, len(chosen)),
        "",
        "Machine: %d cores (%s), shared with other work: load average %s before, %s after. smsm: %s."
        % (cpus, cpu, load_before, load_after, real_mri.git_commit(ROOT)),
        "",
        "| label | volume (mm³) | centre (LPS mm) | Dice one-by-one | Dice joint | gain | quality (joint) |",
        "|---:|---:|---|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append("| %d | %.0f | %s | %s | %s | %+.3f | %s |" % (
            r["label"], r["volume_mm3"], r["centre_lps"], f(r["dice_alone"]), f(r["dice_joint"]),
            r["dice_joint"] - r["dice_alone"], f(r["quality_joint"], 2)))
    lines += [
        "| **mean** | | | %s | **%s** | %+.3f | |" % (f(mean_alone), f(mean_joint), mean_joint - mean_alone),
        "",
        "- Joint Dice at least one-by-one on %d of %d labels (%.0f%%); mean %s against %s."
        % (at_least, len(rows), 100.0 * at_least / len(rows), f(mean_joint), f(mean_alone)),
        "- Mean gain of the small structures (under %g mm³, %d labels): %+.3f; of the others (%d): %+.3f."
        % (SMALL, len(small), gain(small), len(large), gain(large)),
        "- Voxels claimed by two structures or more: one-by-one **%d** (%.1f mm³); joint **0** (one label per "
        "voxel by construction; the set's segment gave %s contested claims to the deeper structure, or at equal depth "
        "to the one whose intensities the voxel fits, and %s voxels "
        "to contacts)." % (overlap_alone, overlap_mm3, summary.get("contested_voxels", "?"),
                            summary.get("contact_voxels", "?")),
        "- Time (wall, both commands, reading included): the set %.1f s (generate %.1f s + segment %.1f s) against "
        "%.1f s for the %d structures one by one; peak memory %.0f MB against %.0f MB for the largest single run."
        % (gen_s + seg_s, gen_s, seg_s, alone_seconds, len(chosen), joint_mb, alone_mb),
        "",
        "Targets of issue 26: joint Dice at least one-by-one on the mean: **%s**; on at least 80%% of the labels: "
        "**%s**; no overlaps: **met**; a 12-structure set in under 10 s: **%s** (%.1f s at the load above); small "
        "structures gain the most: **%s**."
        % ("met" if mean_joint >= mean_alone else "not met", "met" if at_least >= 0.8 * len(rows) else "not met",
           "met" if gen_s + seg_s < 10.0 else "not met", gen_s + seg_s,
           "met" if small and gain(small) > gain(large) else "not met"),
        "",
        "## Time and memory of the joint run by the size of the set",
        "",
        "| structures | generate (s) | segment (s) | total (s) | peak memory (MB) |",
        "|---:|---:|---:|---:|---:|",
    ]
    for n, g, s, mb in scaling:
        lines.append("| %d | %.1f | %.1f | %.1f | %.0f |" % (n, g, s, g + s, mb))
    if len(scaling) >= 2:
        (n0, g0, s0, m0), (n1, g1, s1, m1) = scaling[0], scaling[-1]
        exponent = np.log((g1 + s1) / (g0 + s0)) / np.log(n1 / n0)
        if skipped:
            lines += ["", "Left out of the larger sets because they cannot be modelled from the sample (every component "
                      "under the minimum component volume): labels %s." % ", ".join(map(str, skipped))]
        lines += ["", "Time grows as structures^%.2f from %d to %d structures (the union's volume grows less than the "
                  "count: the later structures are smaller); memory from %.0f to %.0f MB (the image and one "
                  "structure's work at a time, plus the set's model)." % (exponent, n0, n1, m0, m1)]
    with open(os.path.join(args.out, "multi-structure.md"), "w") as out:
        out.write("\n".join(lines) + "\n")
    log("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
