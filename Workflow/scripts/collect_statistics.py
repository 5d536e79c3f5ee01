"""Writes the cohort table (one row per image) from the outputs of the segment and evaluate rules.

Run by Snakemake (rule statistics, `snakemake.input` / `snakemake.params` / `snakemake.output`), or by hand:
    python3 collect_statistics.py OUTPUT_DIR NAME...   (writes OUTPUT_DIR/statistics.csv and index.html)
Columns: image, iterations, converged, status (converged, not converged, placed only), quality (the score in
[0, 1]), review (true when the score is below the review threshold: look at this result), placement (auto, rest,
none), placement_trusted, placement_mutual_information, placement_scale, placement_rotation_degrees,
placement_shift_mm (automatic placement only), seconds, voxels, volume_mm3, dice, hausdorff95_mm (the last two
empty for images without a reference), error (empty when the image was segmented; else why it was not, and the other
columns empty; or why its evaluation failed, with dice and hausdorff95_mm empty).
With a model of several structures (generate_options: --labels ...), one row per image and label: label is the
structure's sample label value (empty for a model of one structure); its iterations, status, quality, voxels,
volume and seconds are the structure's, dice and hausdorff95_mm its label's against the reference's same label.
"""
import csv
import gzip
import json
import math
import os
import struct
import sys

COLUMNS = ["image", "label", "iterations", "converged", "status", "quality", "review", "placement", "placement_trusted",
           "placement_mutual_information", "placement_scale", "placement_rotation_degrees",
           "placement_shift_mm", "seconds", "voxels", "volume_mm3", "dice", "hausdorff95_mm", "error"]


def read_json(path):
    with open(path, encoding="utf-8") as f:
        text = f.read().strip()
    if not text:
        raise ValueError(path + " is empty: the smsm command printed no JSON (see the logs folder)")
    return json.loads(text)


def first(mapping, *keys):
    """The first of the keys present in the (possibly nested, dot-separated) mapping, or None."""
    for key in keys:
        value = mapping
        for part in key.split("."):
            value = value.get(part) if isinstance(value, dict) else None
        if value is not None:
            return value
    return None


def nifti_foreground(path):
    """(voxels, volume in mm^3) of the non-zero voxels of a NIfTI-1 image (.nii or .nii.gz)."""
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rb") as f:
        data = f.read()
    if len(data) < 352:
        raise ValueError(path + " is not a NIfTI-1 file")
    endian = "<" if struct.unpack("<i", data[0:4])[0] == 348 else ">"
    if struct.unpack(endian + "i", data[0:4])[0] != 348:
        raise ValueError(path + " is not a NIfTI-1 file")
    dims = struct.unpack(endian + "8h", data[40:56])
    datatype = struct.unpack(endian + "h", data[70:72])[0]
    pixdim = struct.unpack(endian + "8f", data[76:108])
    offset = int(struct.unpack(endian + "f", data[108:112])[0])
    formats = {2: "B", 4: "h", 8: "i", 16: "f", 64: "d", 256: "b", 512: "H", 768: "I"}
    if datatype not in formats:
        raise ValueError("%s: NIfTI datatype %d is not supported here" % (path, datatype))
    count = 1
    for d in range(1, dims[0] + 1):
        count *= max(dims[d], 1)
    values = struct.unpack_from("%s%d%s" % (endian, count, formats[datatype]), data, offset)
    voxels = sum(1 for v in values if v != 0)
    voxel_volume = abs(pixdim[1] * pixdim[2] * pixdim[3]) if dims[0] >= 3 else float("nan")
    return voxels, voxels * voxel_volume


def benchmark_seconds(path):
    if not path or not os.path.exists(path):
        return None
    with open(path, encoding="utf-8") as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    return float(rows[0]["s"]) if rows and rows[0].get("s") not in (None, "", "NA") else None


def number(value):
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "inf" if math.isinf(value) else ("%.6g" % value)
    return str(value)


def printable(text, limit=500):
    """One printable line: control and non-ASCII characters become '?'."""
    text = "".join(c if " " <= c <= "~" else "?" for c in " ".join(str(text).split()))
    return text if len(text) <= limit else text[:limit] + "..."


def row(name, summary_path, segmentation_path, benchmark_path, evaluation_path):
    result = {column: None for column in COLUMNS}
    result["image"] = name
    try:
        summary = read_json(summary_path)
    except (OSError, ValueError) as e:
        summary = {"error": "cannot read the summary of segment: %s" % e}
    if "error" in summary:
        result["error"] = "segment: " + printable(summary["error"])
        return {k: number(v) for k, v in result.items()}
    seconds = first(summary, "seconds.total", "seconds.registration", "elapsed_seconds", "seconds")
    if isinstance(seconds, dict) or seconds is None:
        seconds = benchmark_seconds(benchmark_path)
    voxels = first(summary, "segmented_voxels", "segmentation.voxels", "voxels")
    volume = first(summary, "segmented_volume_mm3", "segmentation.volume_mm3", "volume_mm3", "volume")
    if (voxels is None or volume is None) and segmentation_path.endswith((".nii", ".nii.gz")):
        voxels, volume = nifti_foreground(segmentation_path)
    result.update({
        "iterations": first(summary, "iterations", "iterations_run", "registration.iterations"),
        "converged": first(summary, "converged", "registration.converged"),
        "status": first(summary, "status"),
        "quality": first(summary, "quality.score"),
        "review": first(summary, "quality.review"),
        "placement": first(summary, "placement"),
        "placement_trusted": first(summary, "automatic_placement.trusted"),
        "placement_mutual_information": first(summary, "automatic_placement.mutual_information"),
        "placement_scale": first(summary, "automatic_placement.scale"),
        "placement_rotation_degrees": first(summary, "automatic_placement.rotation_degrees"),
        "placement_shift_mm": first(summary, "automatic_placement.centre_shift_mm"),
        "seconds": seconds,
        "voxels": voxels,
        "volume_mm3": volume,
    })
    if evaluation_path:
        try:
            evaluation = read_json(evaluation_path)
        except (OSError, ValueError) as e:
            evaluation = {"error": "cannot read the evaluation: %s" % e}
        if "error" in evaluation:
            result["error"] = "evaluate: " + printable(evaluation["error"])
        else:
            result["dice"] = first(evaluation, "dice")
            h95 = first(evaluation, "hausdorff95_mm", "hausdorff95")
            # smsm evaluate prints an infinite distance (an empty segmentation) as null.
            result["hausdorff95_mm"] = h95 if h95 is not None else float("inf")
    return {k: (v if k in ("image", "error", "status", "placement") or v is None else number(v))
            for k, v in result.items()}


def rows_of(name, summary_path, segmentation_path, benchmark_path, evaluation_path):
    """The rows of one image: one, or one per structure of a model of several structures."""
    try:
        summary = read_json(summary_path)
    except (OSError, ValueError):
        summary = {}
    structures = summary.get("structures") if isinstance(summary, dict) else None
    single = row(name, summary_path, segmentation_path, benchmark_path, evaluation_path)
    if not structures or single.get("error"):
        return [single]
    per_label = {}
    if evaluation_path:
        try:
            evaluation = read_json(evaluation_path)
            per_label = {int(e["label"]): e for e in evaluation.get("per_label", []) or []}
        except (OSError, ValueError, KeyError, TypeError):
            per_label = {}
    rows = []
    for structure in structures:
        label = int(structure["label"])
        result = dict(single)
        result.update({
            "label": str(label),
            "iterations": number(structure.get("iterations")),
            "converged": number(structure.get("converged")),
            "status": structure.get("status"),
            "quality": number(first(structure, "quality.score")),
            "review": number(first(structure, "quality.review")),
            "seconds": number(structure.get("seconds")),
            "voxels": number(structure.get("voxels")),
            "volume_mm3": number(structure.get("volume_mm3")),
            "dice": "",
            "hausdorff95_mm": "",
        })
        if evaluation_path and not single.get("error"):
            measured = per_label.get(label)
            if measured is None:
                result["error"] = "evaluate: the reference has no label %d" % label
            else:
                result["dice"] = number(measured.get("dice"))
                h95 = measured.get("hausdorff95_mm")
                result["hausdorff95_mm"] = number(h95 if h95 is not None else float("inf"))
        rows.append(result)
    return rows


def write_atomically(path, write, newline=None):
    """Writes a file completely or not at all: write(f) fills it; a full disk raises OSError and leaves no partial
    file."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    temporary = os.path.join(os.path.dirname(path) or ".", ".writing-%d-%s" % (os.getpid(), os.path.basename(path)))
    try:
        with open(temporary, "w", newline=newline, encoding="utf-8", errors="surrogateescape") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.remove(temporary)
        raise


def write_table(path, rows):
    def write(f):
        writer = csv.DictWriter(f, fieldnames=COLUMNS, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)

    write_atomically(path, write, newline="")


def html(text):
    return (str(text).replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace('"', "&quot;"))


def write_index(path, rows, reports):
    """OUTPUT_DIR/index.html: one row per image, the results to review first (lowest quality score first, failed
    images at the top), each linking to its report when it has one."""
    def order(r):
        quality = r.get("quality")
        return (0 if r.get("error") else 1, quality if isinstance(quality, (int, float)) else -1.0, str(r["image"]))

    folder = os.path.dirname(os.path.abspath(path))
    lines = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8"><title>SMSM cohort</title>',
             "<style>body{font-family:sans-serif;margin:1.5em}table{border-collapse:collapse}"
             "td,th{padding:3px 10px;border-bottom:1px solid #ddd;text-align:left}"
             "tr.review td{background:#fde2e0}tr.error td{background:#f4c7c3}</style></head><body>",
             "<h1>SMSM cohort: %d images</h1>" % len(rows),
             "<p>Sorted by the quality score, lowest first: the results to look at are at the top (red: review, "
             "dark red: no result). The table is statistics.csv.</p>",
             "<table><tr><th>image</th><th>quality</th><th>review</th><th>status</th><th>placement trusted</th>"
             "<th>Dice</th><th>volume (mm&sup3;)</th><th>seconds</th><th>error</th></tr>"]
    for r in sorted(rows, key=order):
        report = reports.get(r["image"])
        name = html(r["image"])
        if report and os.path.exists(report):
            name = '<a href="%s">%s</a>' % (html(os.path.relpath(report, folder)), name)
        kind = "error" if r.get("error") else ("review" if r.get("review") in (True, 1, "True", "true") else "")
        cells = [name] + [html("" if r.get(c) is None else (("%.3f" % r[c]) if isinstance(r[c], float) else r[c]))
                          for c in ("quality", "review", "status", "placement_trusted", "dice", "volume_mm3",
                                    "seconds", "error")]
        lines.append('<tr class="%s">' % kind + "".join("<td>%s</td>" % c for c in cells) + "</tr>")
    lines += ["</table>", "</body></html>", ""]
    write_atomically(path, lambda f: f.write("\n".join(lines)))


def main_snakemake(sm):
    names = list(sm.params.names)
    evaluations = dict(zip(sm.params.evaluated, sm.input.evaluations))
    rows = []
    for i, name in enumerate(names):
        rows.extend(rows_of(name, sm.input.summaries[i], sm.params.segmentations[i], sm.params.benchmarks[i],
                            evaluations.get(name)))
    for name, reason in sorted(dict(getattr(sm.params, "skipped", {}) or {}).items()):
        rows.append({**{column: "" for column in COLUMNS}, "image": name, "error": "not processed: " + reason})
    write_table(sm.output[0], rows)
    if len(sm.output) > 1:
        write_index(sm.output[1], rows, dict(zip(names, getattr(sm.params, "reports", []) or [])))


def main_command_line(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    out, names = argv[1], argv[2:]
    rows = []
    for name in names:
        evaluation = os.path.join(out, "evaluation", name + ".json")
        rows.extend(rows_of(name, os.path.join(out, "segmentations", name + ".json"),
                            os.path.join(out, "segmentations", name + ".nii.gz"),
                            os.path.join(out, "benchmarks", "segment-" + name + ".tsv"),
                            evaluation if os.path.exists(evaluation) else None))
    write_table(os.path.join(out, "statistics.csv"), rows)
    write_index(os.path.join(out, "index.html"), rows,
                {name: os.path.join(out, "reports", name + ".html") for name in names})


if "snakemake" in globals():
    main_snakemake(snakemake)  # noqa: F821 (defined by Snakemake's script directive)
elif __name__ == "__main__":
    main_command_line(sys.argv)
