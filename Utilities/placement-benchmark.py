#!/usr/bin/env python3
"""The automatic-placement benchmark (issue 19) on the phantoms: capture range and time.

A ventricle (lv) and a cartilage sample phantom give two models (`smsm generate`, presets, with the sample image).
Each case is a patient phantom moved away from the sample's frame (translation, rotation about an axis through the
origin, scale, another grid); it is segmented twice: placed automatically (`smsm segment --placement auto`) and
placed from its true transform (`--initial-transform`, the similarity of the phantom's parameters). The report
gives both Dice values (against the exact ground truth), their difference, and the placement's time and mutual
information.

Usage: placement-benchmark.py [--smsm PATH] [--work DIR] [--out DIR]
Writes OUT/placement.md (default Documentation/benchmarks).
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

# kind, name, translation (mm), rotation (deg), axis, scale, size, spacing (mm)
CASES = [
    ("lv", "40 mm", (40, 0, 0), 0, (1, 0, 0), 1.0, "84", "2.2"),
    ("lv", "25 mm, 30 deg", (25, 10, 0), 30, (1, 1, 0), 1.1, "84", "2.2"),
    ("lv", "35 mm, 30 deg, x1.2", (-22, 25, 15), 30, (1, 1, 0), 1.2, "84", "2.2"),
    ("lv", "39 mm, -30 deg, x0.8, anisotropic", (0, -30, 25), -30, (0, 1, 1), 0.8, "100,84,64", "1.8,2.2,2.9"),
    ("lv", "30 mm, 30 deg about z, x1.25", (15, 15, -20), 30, (0, 0, 1), 1.25, "90", "2.0"),
    ("lv", "40 mm, 20 deg, x0.9, fine grid", (0, 28, -28), 20, (1, 0, 1), 0.9, "120", "1.4"),
    ("cartilage", "15 mm, 25 deg, x1.1", (12, -8, 6), 25, (0, 1, 1), 1.1, "96", "0.8"),
    ("cartilage", "20 mm, -30 deg, x0.85", (-10, 15, 8), -30, (1, 0, 0), 0.85, "100", "0.8"),
]
SAMPLES = {"lv": ("64", "2", "ventricle"), "cartilage": ("80", "0.8", "cartilage")}


def run(cmd):
    start = time.perf_counter()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        raise RuntimeError("%s failed:\n%s" % (" ".join(cmd), (p.stdout + p.stderr)[-1500:]))
    return p.stdout, time.perf_counter() - start


def last_json(text):
    return json.loads(text[text.find("{"):])


def true_transform(path, translation, degrees, axis, scale):
    n = math.sqrt(sum(a * a for a in axis))
    s = math.sin(math.radians(degrees) / 2.0)
    versor = [a / n * s for a in axis]
    with open(path, "w") as f:
        f.write("#Insight Transform File V1.0\n#Transform 0\nTransform: Similarity3DTransform_double_3_3\n")
        f.write("Parameters: %r %r %r %r %r %r %r\n" % tuple(versor + list(map(float, translation)) + [scale]))
        f.write("FixedParameters: 0 0 0\n")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--smsm", default=os.path.join(ROOT, "build", "Modules", "smsm"))
    parser.add_argument("--work", default=os.path.join(ROOT, "build", "placement-benchmark"))
    parser.add_argument("--out", default=os.path.join(ROOT, "Documentation", "benchmarks"))
    args = parser.parse_args()
    smsm, work = os.path.abspath(args.smsm), os.path.abspath(args.work)
    os.makedirs(work, exist_ok=True)
    models = {}
    for kind, (size, spacing, preset) in SAMPLES.items():
        d = os.path.join(work, "sample-" + kind)
        run([smsm, "-q", "phantom", kind, "-o", d, "--size", size, "--spacing", spacing])
        model = os.path.join(work, "model-%s.vtp" % kind)
        run([smsm, "-q", "generate", os.path.join(d, "segmentation.nii.gz"), "--image", os.path.join(d, "image.nii.gz"),
             "--preset", preset, "-o", model])
        models[kind] = model
    rows = []
    for i, (kind, name, t, degrees, axis, scale, size, spacing) in enumerate(CASES):
        d = os.path.join(work, "case-%d" % i)
        run([smsm, "-q", "phantom", kind, "-o", d, "--size", size, "--spacing", spacing, "--seed", "7",
             "--translate", ",".join(map(str, t)), "--rotate", str(degrees), "--rotate-axis",
             ",".join(map(str, axis)), "--scale", str(scale), "--deform", "1.5" if kind == "lv" else "0.5"])
        truth = os.path.join(d, "segmentation.nii.gz")
        tfm = os.path.join(d, "true.tfm")
        true_transform(tfm, t, degrees, axis, scale)
        dice = {}
        for how, extra in (("auto", ["--placement", "auto"]), ("true", ["--initial-transform", tfm])):
            seg = os.path.join(d, "seg-%s.nii.gz" % how)
            out, seconds = run([smsm, "segment", models[kind], os.path.join(d, "image.nii.gz"), "-o", seg, "--json"]
                               + extra)
            summary = last_json(out)
            if how == "auto":
                placement = summary.get("automatic_placement", {})
                warnings = "; ".join(summary.get("warnings") or [])
            ev, _ = run([smsm, "evaluate", truth, seg, "--json"])
            dice[how] = float(last_json(ev)["dice"])
        rows.append((kind, name, dice["auto"], dice["true"], placement, warnings))
        print("%-9s %-36s auto %.3f true %.3f placement %.2f s MI %.3f%s" % (
            kind, name, dice["auto"], dice["true"], placement.get("seconds", float("nan")),
            placement.get("mutual_information", 0.0), " WARN " + warnings if warnings else ""), flush=True)
    with open("/proc/loadavg") as f:
        load = " ".join(f.read().split()[:3])
    lines = ["# Automatic placement on the phantoms (issue 19)", "",
             "Written by `Utilities/placement-benchmark.py`. Models: ventricle (lv, 64^3 at 2 mm) and cartilage "
             "(80^3 at 0.8 mm) sample phantoms, `smsm generate --preset ...` with the sample image. Each patient "
             "phantom (seed 7, deformed 1.5 mm (lv) or 0.5 mm (cartilage)) is moved as given, on the grid given; "
             "it is segmented placed automatically (`smsm segment --placement auto`) and from its true transform "
             "(`--initial-transform`), both then adapted with the defaults. Placement time: the JSON summary's "
             "`automatic_placement.seconds` (wall clock, the image's downsampling included).", "",
             "| phantom | move | grid | Dice, automatic | Dice, true transform | difference | placement (s) | "
             "mutual information | scale found |",
             "|---|---|---|---:|---:|---:|---:|---:|---:|"]
    for (kind, name, auto, true, placement, warnings), case in zip(rows, CASES):
        lines.append("| %s | %s | %s at %s mm | %.3f | %.3f | %+.3f | %.2f | %.3f | %.3f |" % (
            kind, name, case[6], case[7], auto, true, auto - true, placement.get("seconds", float("nan")),
            placement.get("mutual_information", 0.0), placement.get("scale", float("nan"))))
    worst = min(r[2] - r[3] for r in rows)
    lines += ["", "- Worst difference (automatic - true transform): %+.3f Dice." % worst,
              "- Mean placement time: %.2f s; load average after the run: %s (2 cores shared)." % (
                  sum(r[4].get("seconds", 0.0) for r in rows) / len(rows), load)]
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "placement.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("wrote " + os.path.join(args.out, "placement.md"))
    return 0 if worst >= -0.01 else 1


if __name__ == "__main__":
    sys.exit(main())
