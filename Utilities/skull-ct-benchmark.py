#!/usr/bin/env python3
"""The skull CT benchmark (issue 28): a large, thin object segmented with the defaults.

Prepares the case with Utilities/skull-ct-prepare.py (Debian's invesalius-examples: the CT, bone at 300 HU as the
sample, the CT on a grid moved by 10 degrees and 15 mm as the target), then
  1. the defaults: `smsm generate bone.nii.gz --image ct.nii.gz`, `smsm segment model target-ct.nii.gz` (automatic
     placement), `smsm evaluate target-bone.nii.gz result`, and optionally `smsm render`; each command's wall
     time and peak memory (maximum resident set size, /usr/bin/time -v);
  2. the growth of the segmentation time with the number of masses: the same steps at four model sizes
     (`--surface-edge`), and the exponent b of a least-squares fit seconds = a * masses^b (log-log), for the
     whole segment command and per iteration.
Writes OUT/skull-ct.md and OUT/skull-ct.csv and prints the table.

Usage: python3 Utilities/skull-ct-benchmark.py --smsm PATH [--work DIR] [--out DIR] [--edges "6 4.5 3.4 2.5"]
                                               [--no-scaling] [--render] [--label TEXT]
Exits with 77 (skipped) without Debian's invesalius-examples. Needs numpy and nibabel for the preparation.
"""

import argparse
import csv
import datetime
import json
import math
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def run(command, log):
    """Runs a command under /usr/bin/time -v: (standard output, wall seconds, peak resident MB)."""
    stats = log + ".time"
    timed = ["/usr/bin/time", "-v", "-o", stats] + command if os.path.exists("/usr/bin/time") else command
    start = time.monotonic()
    with open(log, "w") as err:
        result = subprocess.run(timed, stdout=subprocess.PIPE, stderr=err, text=True)
    seconds = time.monotonic() - start
    if result.returncode != 0:
        with open(log) as f:
            sys.exit(f"skull-ct-benchmark: {' '.join(command)} failed (exit {result.returncode}):\n{f.read()[-2000:]}")
    peak = float("nan")
    if os.path.exists(stats):
        with open(stats) as f:
            for line in f:
                if "Maximum resident set size" in line:
                    peak = int(line.split(":")[1]) / 1024.0
    return result.stdout, seconds, peak


def case_run(smsm, work, tag, extra, render):
    """Generates, segments and evaluates one model; returns its row."""
    model = os.path.join(work, f"model-{tag}.vtp")
    result = os.path.join(work, f"result-{tag}.nii.gz")
    out, g_seconds, g_peak = run([smsm, "generate", "--json", os.path.join(work, "bone.nii.gz"), "--image",
                                  os.path.join(work, "ct.nii.gz"), "-o", model] + extra,
                                 os.path.join(work, f"generate-{tag}.log"))
    generated = json.loads(out)
    out, s_seconds, s_peak = run([smsm, "segment", "--json", model, os.path.join(work, "target-ct.nii.gz"), "-o",
                                  result], os.path.join(work, f"segment-{tag}.log"))
    segmented = json.loads(out)
    out, _, _ = run([smsm, "evaluate", "--json", os.path.join(work, "target-bone.nii.gz"), result],
                    os.path.join(work, f"evaluate-{tag}.log"))
    evaluated = json.loads(out)
    row = {
        "case": tag,
        "options": " ".join(extra) or "defaults",
        "masses": generated["sensors"],
        "faces": generated["faces"],
        "surface_edge_mm": generated.get("surface_edge_length_mm"),
        "fidelity": generated.get("fidelity_dice"),
        "model_mb": os.path.getsize(model) / 1e6,
        "generate_s": g_seconds,
        "generate_peak_mb": g_peak,
        "segment_s": s_seconds,
        "adaptation_s": segmented.get("seconds"),
        "iterations": segmented.get("iterations"),
        "segment_peak_mb": s_peak,
        "dice": evaluated["dice"],
        "hausdorff95_mm": evaluated["hausdorff95_mm"],
        "render_s": float("nan"),
    }
    if row["iterations"]:
        row["us_per_mass_iteration"] = 1e6 * row["adaptation_s"] / (row["iterations"] * row["masses"])
    if render:
        _, row["render_s"], _ = run([smsm, "render", model, "-o", os.path.join(work, f"model-{tag}.png")],
                                    os.path.join(work, f"render-{tag}.log"))
    print(f"  {tag}: {row['masses']} masses, edge {row['surface_edge_mm']} mm, generate {g_seconds:.1f} s "
          f"({g_peak:.0f} MB), segment {s_seconds:.1f} s ({s_peak:.0f} MB, {row['iterations']} iterations), "
          f"Dice {row['dice']:.4f}", flush=True)
    return row


def fit_exponent(xs, ys):
    """Least-squares slope of log(y) against log(x)."""
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    sxx = sum((a - mx) ** 2 for a in lx)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sxx if sxx > 0 else float("nan")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--smsm", required=True, help="the smsm program to measure")
    parser.add_argument("--work", default="build/skull-ct", help="working folder (default: %(default)s)")
    parser.add_argument("--out", default=os.path.join(HERE, "..", "Documentation", "benchmarks"),
                        help="where skull-ct.md and skull-ct.csv go (default: Documentation/benchmarks)")
    parser.add_argument("--edges", default="6 4.5 3.4 2.5", help="surface edges (mm) of the scaling study")
    parser.add_argument("--no-scaling", action="store_true", help="only the defaults")
    parser.add_argument("--render", action="store_true", help="also time `smsm render` of each model")
    parser.add_argument("--label", default="", help="a note on what is measured (e.g. the commit)")
    args = parser.parse_args()

    os.makedirs(args.work, exist_ok=True)
    prepared = subprocess.run([sys.executable, os.path.join(HERE, "skull-ct-prepare.py"), args.work])
    if prepared.returncode != 0:
        sys.exit(prepared.returncode)
    smsm = os.path.abspath(args.smsm)
    started = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    load_before = open("/proc/loadavg").read().split()[:3]
    rows = [case_run(smsm, args.work, "defaults", [], args.render)]
    if not args.no_scaling:
        for edge in args.edges.split():
            rows.append(case_run(smsm, args.work, f"edge-{edge}", ["--surface-edge", edge], args.render))
    load_after = open("/proc/loadavg").read().split()[:3]

    scaling = [r for r in rows if r["case"] != "defaults"]
    exponents = {}
    if len(scaling) >= 2:
        masses = [r["masses"] for r in scaling]
        exponents["segment"] = fit_exponent(masses, [r["segment_s"] for r in scaling])
        exponents["per_iteration"] = fit_exponent(masses, [r["adaptation_s"] / max(1, r["iterations"])
                                                           for r in scaling])
        exponents["peak_memory"] = fit_exponent(masses, [r["segment_peak_mb"] for r in scaling])

    os.makedirs(args.out, exist_ok=True)
    fields = list(rows[0].keys())
    with open(os.path.join(args.out, "skull-ct.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)

    def number(value, digits=1):
        return "-" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}f}"

    lines = [
        "# Skull CT benchmark",
        "",
        "Made by `bash Utilities/benchmark.sh --skull` (`Utilities/skull-ct-benchmark.py`). The case: Debian's "
        "invesalius-examples `Cranium.inv3`, a head CT of 256 x 256 x 108 voxels (0.96 x 0.96 x 1.5 mm); the sample "
        "is bone at 300 HU (its largest component), the target the same CT on a grid moved by 10 degrees and "
        "15 mm, segmented with automatic placement and the defaults. Times are wall times of each command, peak "
        "memory its maximum resident set size (`/usr/bin/time -v`), Dice against the moved truth.",
        "",
        f"Run {started}{(' on ' + args.label) if args.label else ''}; load average before {' '.join(load_before)}, "
        f"after {' '.join(load_after)} ({os.cpu_count()} cores, shared).",
        "",
        "| model | masses | faces | surface edge (mm) | fidelity | file (MB) | generate (s) | generate peak (MB) "
        "| segment (s) | iterations | µs per mass and iteration | segment peak (MB) | Dice | HD95 (mm) | render (s) |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        lines.append(f"| {r['options']} | {r['masses']} | {r['faces']} | {number(r['surface_edge_mm'], 2)} | "
                     f"{number(r['fidelity'], 3)} | {number(r['model_mb'])} | {number(r['generate_s'])} | "
                     f"{number(r['generate_peak_mb'], 0)} | {number(r['segment_s'])} | {r['iterations']} | "
                     f"{number(r.get('us_per_mass_iteration'), 2)} | {number(r['segment_peak_mb'], 0)} | "
                     f"{number(r['dice'], 4)} | {number(r['hausdorff95_mm'], 2)} | {number(r['render_s'])} |")
    if exponents:
        lines += ["", f"Growth with the number of masses over the {len(scaling)} `--surface-edge` models "
                  f"(least-squares exponent b of time = a · masses^b): segment command "
                  f"{exponents['segment']:.2f}, adaptation per iteration {exponents['per_iteration']:.2f}, "
                  f"peak memory of segment {exponents['peak_memory']:.2f}."]
    text = "\n".join(lines) + "\n"
    with open(os.path.join(args.out, "skull-ct.md"), "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
