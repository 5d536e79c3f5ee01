"""The settings of generate and segment come from one table in the library: the command line and Python accept,
refuse and default the same values, and the same model and image give the same voxels from either front end."""
import math
import re
import subprocess

import nibabel
import numpy as np
import pytest

import smsm
from smsm import _core

from conftest import run_cli, smsm_executable, voxels

TABLES = {"generate": _core.generation_settings(), "segment": _core.segmentation_settings(),
          "structures": _core.structure_set_settings()}
ENTRIES = [(function, entry) for function, table in TABLES.items() for entry in table]
# The table of each function's settings; the structure set's settings are generate's too.
COMMAND = {"generate": "generate", "segment": "segment", "structures": "generate"}
# Settings that apply only together with another: given with it.
COMPANIONS = {"min_volume": {"all_labels": True}}


def entry_id(item):
    return item[0] + "." + item[1]["name"]


def cli(function, *options):
    """Runs the command with inputs that do not exist: exit 2 when the options are refused, 1 when they are
    accepted (and the missing input is what fails)."""
    inputs = {"generate": ["generate", "no-such-segmentation.nii.gz", "-o", "m.vtp"],
              "segment": ["segment", "no-such-model.vtp", "no-such-image.nii.gz", "-o", "s.nii.gz"]}[COMMAND[function]]
    return subprocess.run([smsm_executable(), "-q", *inputs, *options], capture_output=True, text=True)


def python(function, **settings):
    """Calls the Python function with inputs the library refuses (RuntimeError) once the settings are accepted
    (ValueError when they are not)."""
    if COMMAND[function] == "generate":
        smsm.generate(np.zeros((4, 4, 4), dtype=np.uint8), spacing=(1, 1, 1), **settings)
    else:
        smsm.segment("no-such-model.vtp", np.zeros((4, 4, 4)), spacing=(1, 1, 1), **settings)


def accepted_values(entry):
    """Values both front ends must accept: each end of a range, every choice, a flag given."""
    if entry["kind"] == "choice":
        return entry["choices"] + [entry["choices"][0].upper()]
    if entry["kind"] == "flag":
        return [True]
    low = entry["minimum"] + (1e-6 if entry["minimum_open"] else 0.0)
    if entry["kind"] == "list":
        return [[low, entry["maximum"]]]
    return [low, entry["maximum"]]


def refused_values(entry):
    """Values both must refuse: beyond each end, between whole numbers, a choice that is not one."""
    if entry["kind"] == "choice":
        return ["sideways"]
    if entry["kind"] == "flag":
        return []
    low, high = entry["minimum"], entry["maximum"]
    values = [low if entry["minimum_open"] else low - max(1.0, abs(low)), high + max(1.0, abs(high))]
    if entry["whole"]:
        values.append(math.floor((low + high) / 2) + 0.5)
    if entry["kind"] == "list":
        return [[v, high] for v in values]
    return values


def option_arguments(entry, value):
    if entry["kind"] == "flag":
        return [entry["option"]] if value else []
    if isinstance(value, list):
        return [entry["option"] + "=" + ",".join("%.17g" % v for v in value)]
    text = value if isinstance(value, str) else ("%.17g" % value)
    return [entry["option"] + "=" + text]


def companion_arguments(entry):
    """The options and keywords of the settings an entry needs beside it."""
    given = COMPANIONS.get(entry["name"], {})
    options = [o for name, value in given.items() for o in option_arguments(
        next(e for table in TABLES.values() for e in table if e["name"] == name), value)]
    return options, given


def test_the_tables_name_every_setting_once_with_its_option_and_help():
    for function, table in TABLES.items():
        names = [e["name"] for e in table]
        assert len(names) == len(set(names)), function
        assert all(e["option"] == "--" + e["name"].replace("_", "-") for e in table)
        assert all(e["documentation"] for e in table)
    assert "no_placement_image" in [e["name"] for e in TABLES["generate"]]
    assert "convergence_tolerance" in [e["name"] for e in TABLES["segment"]]
    # Python's keywords are the tables' (generate's and the structure set's for smsm.generate).
    assert set(smsm._GENERATE_PARAMETERS) == {e["name"] for e in TABLES["generate"] + TABLES["structures"]}
    assert set(smsm._SEGMENT_PARAMETERS) == {e["name"] for e in TABLES["segment"]}


@pytest.mark.parametrize("item", ENTRIES, ids=entry_id)
def test_both_front_ends_accept_and_refuse_the_same_values(item, tmp_path, monkeypatch):
    function, entry = item
    monkeypatch.chdir(tmp_path)
    options, keywords = companion_arguments(entry)
    for value in accepted_values(entry):
        result = cli(function, *option_arguments(entry, value), *options)
        assert result.returncode == 1, (entry["name"], value, result.stderr)
        with pytest.raises(RuntimeError):
            python(function, **{entry["name"]: value}, **keywords)
    for value in refused_values(entry):
        result = cli(function, *option_arguments(entry, value), *options)
        assert result.returncode == 2, (entry["name"], value, result.stderr)
        assert entry["option"] in result.stderr, result.stderr
        with pytest.raises(ValueError, match=entry["name"]):
            python(function, **{entry["name"]: value}, **keywords)


@pytest.mark.parametrize("item", ENTRIES, ids=entry_id)
def test_both_front_ends_give_the_same_default(item):
    """The command line's help shows the table's default; Python's keyword defaults to None, which leaves the
    library's default (the same table) in place."""
    function, entry = item
    help_text = " ".join(subprocess.run([smsm_executable(), COMMAND[function], "--help"], capture_output=True,
                                        text=True).stdout.split())
    if entry["kind"] != "flag":
        shown = entry["default"] or entry["default_text"] or "none"
        assert f"default {' '.join(shown.split())}" in help_text, (entry["name"], help_text)
    assert entry["option"] in help_text


@pytest.mark.parametrize("function", ["generate", "segment", "structures"])
def test_settings_that_exclude_each_other_are_refused_by_both(function, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    pairs = {(e["name"], other) for e in TABLES[function] for other in e["excludes"]}
    assert pairs
    kinds = {e["name"]: e for e in TABLES[function]}
    for first, second in pairs:
        values = {name: (True if kinds[name]["kind"] == "flag" else accepted_values(kinds[name])[-1])
                  for name in (first, second)}
        arguments = [a for name, value in values.items() for a in option_arguments(kinds[name], value)]
        assert cli(function, *arguments).returncode == 2, (first, second)
        with pytest.raises(ValueError, match="exclude each other"):
            python(function, **values)


def test_the_same_model_and_image_give_the_same_voxels_from_either_front_end(data, model, patient, tmp_path):
    """Python's model in memory, generated from the sample's nibabel images, and the command line's model file give
    the same segmentation with the defaults (the placement image in memory is the file's, to the bit)."""
    out = tmp_path / "cli.nii.gz"
    run_cli("segment", data / "model.vtp", data / "patient" / "image.nii.gz", "-o", out)
    from_cli = voxels(nibabel.load(out))
    in_memory = smsm.segment(model, patient)
    assert in_memory.placement == "auto"
    assert int((voxels(in_memory.segmentation) != from_cli).sum()) == 0
    saved = tmp_path / "python.vtp"
    model.save(saved)
    assert np.array_equal(voxels(smsm.segment(saved, data / "patient" / "image.nii.gz").segmentation), from_cli)


def test_the_command_line_names_options_where_the_library_names_settings(data, tmp_path):
    """A library message names settings ("placement = rest"); the program shows its options."""
    model = tmp_path / "no-placement.vtp"
    run_cli("generate", data / "sample" / "segmentation.nii.gz", "--preset", "ventricle", "--no-placement-image",
            "-o", model)
    result = run_cli("segment", model, data / "patient" / "image.nii.gz", "-o", tmp_path / "s.nii.gz",
                     "--placement", "auto", check=False)
    assert result.returncode == 1
    assert "--placement auto: the model has no placement image" in result.stderr, result.stderr
    assert "--placement rest, --initial-transform or landmarks" in result.stderr, result.stderr
    assert "placement = " not in result.stderr
    with pytest.raises(RuntimeError, match=r"placement = auto: the model has no placement image.*placement = rest"):
        smsm.segment(model, data / "patient" / "image.nii.gz", placement="auto")
    # Without an automatic placement the model starts at rest, with a note from either front end.
    with pytest.warns(smsm.SMSMWarning, match="no placement image"):
        smsm.segment(model, data / "patient" / "image.nii.gz", iterations=0)
    noted = run_cli("segment", model, data / "patient" / "image.nii.gz", "-o", tmp_path / "r.nii.gz",
                    "--iterations", "0", quiet=False)
    assert re.search(r"smsm: note: the model has no placement image .*--no-placement-image", noted.stderr), \
        noted.stderr


def test_placement_contradictions_are_refused_by_both_with_their_names(data, tmp_path):
    """placement = auto (or rest) with an initial transform or landmarks, and placement_affine without the automatic
    placement: a usage error of the program (its options named), a ValueError of Python (the settings named)."""
    transform = tmp_path / "identity.tfm"
    transform.write_text("#Insight Transform File V1.0\n#Transform 0\nTransform: AffineTransform_double_3_3\n"
                         "Parameters: 1 0 0 0 1 0 0 0 1 0 0 0\nFixedParameters: 0 0 0\n")
    image = data / "patient" / "image.nii.gz"
    result = run_cli("segment", data / "model.vtp", image, "-o", tmp_path / "s.nii.gz", "--placement", "auto",
                     "--initial-transform", transform, check=False)
    assert result.returncode == 2, result.stderr
    assert "--placement auto cannot be combined with --initial-transform or landmarks" in result.stderr
    with pytest.raises(ValueError, match="placement = auto cannot be combined with initial_transform or landmarks"):
        smsm.segment(data / "model.vtp", image, initial_transform=transform, placement="auto")
    result = run_cli("segment", data / "model.vtp", image, "-o", tmp_path / "s.nii.gz", "--placement", "rest",
                     "--placement-affine", check=False)
    assert result.returncode == 2 and "--placement-affine refines the automatic placement only" in result.stderr
    with pytest.raises(ValueError, match="placement_affine = on refines the automatic placement only"):
        smsm.segment(data / "model.vtp", image, placement="rest", placement_affine=True)
