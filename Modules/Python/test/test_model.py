"""smsm.Model: NumPy arrays (shapes, dtypes, contents), the statistics of `smsm info --json`, save/load."""
import math

import numpy as np
import pytest

import smsm
from conftest import cli_info


def test_arrays_have_documented_shapes_and_dtypes(model):
    n = len(model)
    info = model.info()
    assert n == info["sensors"] > 100
    assert model.masses.shape == (n, 3) and model.masses.dtype == np.float64
    assert model.springs.shape == (info["springs"], 2) and model.springs.dtype == np.int64
    assert model.faces.shape == (info["faces"], 3) and model.faces.dtype == np.int64
    assert model.mass_groups.shape == (n,) and model.mass_groups.dtype == np.int64
    assert model.rest_lengths.shape == (info["springs"],) and model.rest_lengths.dtype == np.float64
    assert model.rest_directions.shape == (info["springs"], 3)
    assert model.stiffnesses.shape == (info["springs"],)
    assert model.sensor_kinds.shape == (n,) and model.sensor_kinds.dtype == np.uint8
    assert model.normals.shape == (n, 3)
    assert model.target_intensities.shape == (n,)
    assert model.group_names == ["wall", "blood-pool", "wall-surface"]


def test_arrays_are_consistent_with_each_other(model):
    n = len(model)
    springs, faces = model.springs, model.faces
    assert springs.min() >= 0 and springs.max() < n and np.all(springs[:, 0] != springs[:, 1])
    assert faces.min() >= 0 and faces.max() < n
    # The model is anchored: the rest lengths and directions are those of the mass positions.
    vectors = model.masses[springs[:, 1]] - model.masses[springs[:, 0]]
    np.testing.assert_allclose(np.linalg.norm(vectors, axis=1), model.rest_lengths, rtol=1e-9)
    np.testing.assert_allclose(vectors / model.rest_lengths[:, None], model.rest_directions, atol=1e-9)
    # Groups: per-group counts agree with the statistics; faces lie on the surface group's contour sensors.
    per_group = model.info()["per_group"]
    counts = np.bincount(model.mass_groups, minlength=len(per_group))
    assert list(counts) == [g["sensors"] for g in per_group]
    surface = model.group_names.index("wall-surface")
    assert np.all(model.mass_groups[faces] == surface)
    assert np.all(model.sensor_kinds[model.mass_groups == surface] == 1)
    assert np.all(model.sensor_kinds[model.mass_groups != surface] == 0)
    np.testing.assert_allclose(np.linalg.norm(model.normals[model.sensor_kinds == 1], axis=1), 1.0, atol=1e-6)
    # The masses lie in the phantom's physical extent (mm, world coordinates): the wall is 50 x 50 x ~80 mm.
    extent = model.masses.max(axis=0) - model.masses.min(axis=0)
    assert np.all(extent > 40.0) and np.all(extent < 90.0)


def test_info_matches_smsm_info_json(model, tmp_path):
    path = tmp_path / "model.vtp"
    model.save(path)
    cli = cli_info(path)
    mine = smsm.Model.load(path).info()
    assert set(mine) == set(cli)

    def same(a, b):
        if isinstance(a, dict):
            return set(a) == set(b) and all(same(a[k], b[k]) for k in a)
        if isinstance(a, list):
            return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
        if isinstance(a, float) or isinstance(b, float):
            return math.isclose(a, b, rel_tol=1e-5, abs_tol=1e-9)  # the CLI prints 6 significant digits
        return a == b

    assert same(mine, cli), (mine, cli)
    assert mine["file"] == str(path)
    assert 0.95 <= mine["fidelity_dice"] <= 1.0
    assert mine["surface"]["closed"] and mine["surface"]["manifold"]


def test_save_load_round_trip_is_exact(model, tmp_path):
    path = tmp_path / "round-trip.vtp"
    model.save(path)
    loaded = smsm.Model.load(str(path))
    for name in ("masses", "springs", "faces", "mass_groups", "rest_lengths", "rest_directions", "stiffnesses",
                 "sensor_kinds", "normals", "target_intensities"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(model, name), err_msg=name)
    assert loaded.group_names == model.group_names
    assert loaded.torsion_frame == model.torsion_frame
    assert loaded.generation_parameters == model.generation_parameters
    assert loaded.file == str(path)


def test_python_model_equals_the_cli_model(model, data):
    cli = smsm.Model.load(data / "model.vtp")
    np.testing.assert_array_equal(model.masses, cli.masses)
    np.testing.assert_array_equal(model.springs, cli.springs)
    np.testing.assert_array_equal(model.faces, cli.faces)
    np.testing.assert_array_equal(model.target_intensities, cli.target_intensities)


def test_masses_can_be_moved_and_copies_are_independent(model, tmp_path):
    copy = model.copy()
    shifted = copy.masses + np.array([10.0, -5.0, 2.5])
    copy.masses = shifted
    np.testing.assert_array_equal(copy.masses, shifted)
    assert not np.array_equal(model.masses, copy.masses)
    np.testing.assert_array_equal(copy.rest_lengths, model.rest_lengths)  # rest shape kept
    copy.save(tmp_path / "moved.vtp")
    np.testing.assert_array_equal(smsm.Model.load(tmp_path / "moved.vtp").masses, shifted)
    with pytest.raises(ValueError, match="shape"):
        copy.masses = shifted[:-1]
    bad = shifted.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="finite"):
        copy.masses = bad


def test_generation_details(model):
    details = model.generation_details
    assert details["fidelity_dice"] == pytest.approx(model.info()["fidelity_dice"], abs=1e-6)
    assert details["sensor_spacing_mm"] > 0 and details["surface_edge_length_mm"] > 0
    assert details["profiles"] is True
    regions = np.asarray(details["regions"].dataobj)
    assert set(np.unique(regions)) == {0, 1, 2}  # background, wall, blood pool (hull)


def test_surface_is_the_closed_triangle_mesh_in_lps_or_ras(model, tmp_path):
    points, triangles = model.surface()
    assert points.dtype == np.float64 and points.shape[1] == 3
    assert triangles.dtype == np.int64 and triangles.shape == model.faces.shape
    assert triangles.min() == 0 and triangles.max() == len(points) - 1
    # The surface masses unchanged (LPS, the model's frame), renumbered in their order.
    used = np.unique(model.faces)
    np.testing.assert_array_equal(points, model.masses[used])
    np.testing.assert_array_equal(used[triangles], model.faces)
    # Closed: every edge is shared by exactly two triangles, once in each direction (consistent orientation).
    edges = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    directed = {tuple(e) for e in edges.tolist()}
    assert len(directed) == len(edges) and all((b, a) in directed for a, b in directed)
    ras, ras_triangles = model.surface(coordinates="RAS")
    np.testing.assert_array_equal(ras, points * [-1.0, -1.0, 1.0])
    np.testing.assert_array_equal(ras_triangles, triangles)
    # Written too: a binary STL of 50 bytes per triangle after its 84-byte header, which names the frame.
    path = tmp_path / "surface.stl"
    model.surface(path, coordinates="ras")
    content = path.read_bytes()
    assert len(content) == 84 + 50 * len(triangles) and content.startswith(b"SPACE=RAS")
    with pytest.raises(ValueError, match="coordinates"):
        model.surface(coordinates="xyz")
    with pytest.raises(RuntimeError, match=r"\.stl, \.obj, \.ply or \.vtp"):
        model.surface(tmp_path / "surface.png")
    assert not (tmp_path / "surface.png").exists()
