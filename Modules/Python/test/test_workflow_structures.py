"""The cohort workflow's table with a model of several structures: one row per image and label."""
import csv
import importlib.util
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "..", "Workflow", "scripts", "collect_statistics.py")


def collect():
    spec = importlib.util.spec_from_file_location("collect_statistics", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def write(path, obj):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(obj, f)


def structure(label, voxels, score):
    return {"label": label, "voxels": voxels, "volume_mm3": voxels * 0.5, "iterations": 40 + label,
            "converged": True, "status": "converged", "seconds": 0.25, "ceded_voxels": 3, "contact_voxels": 1,
            "quality": {"score": score, "review": score < 0.5, "reasons": []}}


def test_one_row_per_image_and_label(tmp_path):
    out = str(tmp_path)
    # a: a set of two structures with a reference; b: a set without a reference; c: a model of one structure.
    write(os.path.join(out, "segmentations", "a.json"),
          {"placement": "auto", "automatic_placement": {"trusted": True, "scale": 1.0}, "segmented_voxels": 30,
           "segmented_volume_mm3": 15.0, "quality": {"score": 0.4, "review": True}, "structures": [structure(11, 10, 0.9), structure(12, 20, 0.4)]})
    write(os.path.join(out, "evaluation", "a.json"),
          {"dice": 0.8, "hausdorff95_mm": 2.0, "per_label": [{"label": 11, "dice": 0.91, "hausdorff95_mm": 1.0},
                                                             {"label": 12, "dice": 0.72, "hausdorff95_mm": None}]})
    write(os.path.join(out, "segmentations", "b.json"),
          {"placement": "auto", "segmented_voxels": 30, "segmented_volume_mm3": 15.0, "quality": {"score": 0.9, "review": False},
           "structures": [structure(11, 11, 0.9), structure(12, 19, 0.8)]})
    write(os.path.join(out, "segmentations", "c.json"),
          {"placement": "rest", "iterations": 12, "converged": True, "status": "converged", "segmented_voxels": 7,
           "segmented_volume_mm3": 3.5, "quality": {"score": 0.7, "review": False}})
    collect().main_command_line(["collect_statistics.py", out, "a", "b", "c"])
    with open(os.path.join(out, "statistics.csv")) as f:
        rows = list(csv.DictReader(f))
    assert [(r["image"], r["label"]) for r in rows] == [("a", "11"), ("a", "12"), ("b", "11"), ("b", "12"), ("c", "")]
    a11, a12, b11, _, c = rows
    assert (a11["dice"], a11["hausdorff95_mm"], a11["quality"], a11["review"]) == ("0.91", "1", "0.9", "false")
    assert (a12["dice"], a12["hausdorff95_mm"], a12["review"]) == ("0.72", "inf", "true")
    assert (a11["voxels"], a11["volume_mm3"], a11["iterations"], a11["placement"]) == ("10", "5", "51", "auto")
    assert a11["placement_trusted"] == "true" and a11["error"] == ""
    assert (b11["dice"], b11["error"]) == ("", "")
    assert (c["iterations"], c["voxels"], c["quality"]) == ("12", "7", "0.7")
