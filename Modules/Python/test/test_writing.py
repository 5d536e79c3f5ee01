"""Limits, full disks and huge spacings: the Python package refuses what the smsm program refuses, with the same
ranges (one table in the library), and a write that fails raises instead of leaving a short file."""
import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import smsm
from smsm import _core

from conftest import smsm_executable


def out_of_range_values(entry):
    """Values outside an entry's range: below, above and (for whole numbers) a fraction inside."""
    low, high = entry["minimum"], entry["maximum"]
    values = [low if entry["minimum_open"] else low - max(1.0, abs(low)), high + max(1.0, abs(high))]
    if entry["whole"]:
        values.append(math.floor((low + high) / 2) + 0.5)
    return values


CLI_ARGUMENTS = {
    "": ["info", "model.vtp"],
    "segment": ["segment", "model.vtp", "image.nii.gz", "-o", "s.nii.gz"],
    "generate": ["generate", "segmentation.nii.gz", "-o", "m.vtp"],
    "phantom": ["phantom", "lv", "-o", "folder"],
}


def python_call(entry, value):
    """Calls the Python function of an entry with the value (the checks run before any image is read)."""
    name, function = entry["name"], entry["function"]
    if name == "threads":
        arguments = {"threads": value}
    elif name in ("rotate_axis", "translate"):
        arguments = {name: [value, 0.0, 0.0]}
    else:
        arguments = {name: value}
    segmentation = np.zeros((4, 4, 4), dtype=np.uint8)
    if function == "generate":
        smsm.generate(segmentation, spacing=(1, 1, 1), **arguments)
    elif function == "segment":
        smsm.segment("no-such-model.vtp", segmentation, spacing=(1, 1, 1), **arguments)
    elif function == "phantom":
        kind = "cartilage" if name == "gaps" else "ventricle"
        smsm.phantom(kind, size=8, **arguments) if name != "size" else smsm.phantom(kind, **arguments)
    else:
        raise AssertionError("no Python function " + function)


def test_the_table_covers_the_python_functions():
    table = _core.option_ranges()
    functions = {(e["function"], e["name"]) for e in table}
    assert ("generate", "surface_faces") in functions
    assert {"generate", "segment", "phantom"} == {e["function"] for e in table}
    assert len(table) >= 30


@pytest.mark.parametrize("entry", _core.option_ranges(), ids=lambda e: e["function"] + "." + e["name"])
def test_python_refuses_what_the_command_line_refuses(entry, tmp_path):
    for value in out_of_range_values(entry):
        text = repr(float(value)) if not float(value).is_integer() else "%.17g" % value
        command = entry["command"]
        arguments = list(CLI_ARGUMENTS[command])
        if command == "phantom" and entry["option"] == "--gaps":
            arguments[1] = "cartilage"
        option = entry["option"] + "=" + text
        arguments = ([option] + arguments) if command == "" else (arguments + [option])
        result = subprocess.run([smsm_executable(), *arguments], capture_output=True, text=True, cwd=tmp_path)
        assert result.returncode == 2, (arguments, result.stderr)
        assert entry["option"] in result.stderr, result.stderr
        with pytest.raises(ValueError) as raised:
            python_call(entry, value)
        assert entry["name"] in str(raised.value), str(raised.value)


def test_surface_faces_beyond_the_limit_is_refused_up_front():
    with pytest.raises(ValueError, match=r"surface_faces: 1e\+09 is out of range; give a whole number in \[4, 1e\+06\]"):
        smsm.generate(np.ones((4, 4, 4), dtype=np.uint8), spacing=(1, 1, 1), surface_faces=10**9)
    with pytest.raises(ValueError, match="too large"):
        smsm.generate(np.ones((4, 4, 4), dtype=np.uint8), spacing=(1, 1, 1), surface_faces=10**400)


def test_huge_spacing_is_refused(tmp_path):
    path = tmp_path / "huge.nrrd"
    path.write_bytes(b"NRRD0004\ntype: unsigned char\ndimension: 3\nsizes: 2 2 2\nspacings: 1 1 1e300\n"
                     b"encoding: raw\n\n" + bytes(8))
    with pytest.raises(RuntimeError, match=r"beyond 3\.4e\+38"):
        smsm.read_image(str(path))
    with pytest.raises(ValueError, match="at most 3.4e"):
        smsm.evaluate(np.ones((2, 2, 2)), np.ones((2, 2, 2)), spacing=(1, 1, 1e300))


def run_with_file_size_limit(code, limit):
    """Runs Python code in a child whose writes beyond `limit` bytes fail with EFBIG (SIGXFSZ ignored)."""
    prelude = textwrap.dedent(f"""
        import resource, signal
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, ({limit}, {limit}))
    """)
    return subprocess.run([sys.executable, "-c", prelude + textwrap.dedent(code)], capture_output=True, text=True,
                          env=os.environ)


def test_model_save_on_a_full_disk_raises(tmp_path, model):
    source = tmp_path / "model.vtp"
    model.save(str(source))
    target = tmp_path / "saved.vtp"
    target.write_text("old")
    result = run_with_file_size_limit(f"""
        import smsm
        model = smsm.Model.load({str(source)!r})
        try:
            model.save({str(target)!r})
        except RuntimeError as e:
            print("RuntimeError:", e)
    """, 2000)
    assert result.returncode == 0, result.stderr
    assert "RuntimeError: Cannot write model file" in result.stdout, result.stdout + result.stderr
    assert "saved.vtp" in result.stdout and "file size limit" in result.stdout, result.stdout
    assert target.read_text() == "old"
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".writing-")]


def test_workflow_table_on_a_full_disk_raises(tmp_path):
    script = os.path.join(os.environ.get("SMSM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "../../..")),
                          "Workflow", "scripts", "collect_statistics.py")
    table = tmp_path / "statistics.csv"
    table.write_text("old")
    result = run_with_file_size_limit(f"""
        import runpy
        module = runpy.run_path({script!r})
        rows = [{{c: "x" * 50 for c in module["COLUMNS"]}} for _ in range(200)]
        try:
            module["write_table"]({str(table)!r}, rows)
        except OSError as e:
            print("OSError:", e.strerror)
    """, 1000)
    assert result.returncode == 0, result.stderr
    assert "OSError: File too large" in result.stdout, result.stdout + result.stderr
    assert table.read_text() == "old"
    assert not [p for p in os.listdir(tmp_path) if p.startswith(".writing-")]
