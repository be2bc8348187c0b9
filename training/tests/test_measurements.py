"""Tape measurements: convex hull perimeter and horizontal sections on known shapes."""
from __future__ import annotations

import numpy as np
import trimesh

from training.data.measurements import convex_hull_perimeter, horizontal_section, indexed_definitions, measure


def test_convex_hull_perimeter_of_a_square_with_inner_points():
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5], [0.2, 0.7], [1, 0.5]], float)
    assert abs(convex_hull_perimeter(square) - 4.0) < 1e-12


def test_section_of_a_cylinder_measures_its_circumference():
    cylinder = trimesh.creation.cylinder(radius=0.15, height=1.0, sections=256)
    points, faces = np.asarray(cylinder.vertices), np.asarray(cylinder.faces)
    section = horizontal_section(points, faces, 0.1)
    assert len(section) > 100
    np.testing.assert_allclose(np.linalg.norm(section, axis=1), 0.15, rtol=1e-3)
    assert abs(convex_hull_perimeter(section) - 2 * np.pi * 0.15) < 1e-3


def test_tape_spans_concavities():
    # Two disjoint circles side by side: a tape goes around both (hull), not each.
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    circle = np.stack([np.cos(t), np.sin(t)], 1) * 0.1
    both = np.concatenate([circle + [-0.2, 0], circle + [0.2, 0]])
    assert abs(convex_hull_perimeter(both) - (2 * np.pi * 0.1 + 2 * 0.4)) < 1e-3


def test_measure_uses_landmark_height_and_ring_chains():
    cylinder = trimesh.creation.cylinder(radius=0.1, height=1.0, sections=128)
    points, faces = np.asarray(cylinder.vertices), np.asarray(cylinder.faces)
    top = np.flatnonzero(points[:, 2] > 0.49)
    bottom = np.flatnonzero(points[:, 2] < -0.49)
    definitions = {
        "lengths": {"axis": {"layer": "wrap", "chains": [[bottom.tolist(), top.tolist()]]}},
        "circumferences": {"girth": {"layer": "skin", "landmarks": [int(top[0]), int(bottom[0])],
                                     "triangles": "all"}},
        "triangle_sets": {"all": faces.tolist()},
    }
    values = measure(points, points, definitions)
    assert abs(values["axis"] - 1.0) < 1e-9
    assert abs(values["girth"] - 2 * np.pi * 0.1) < 1e-3


def test_indexed_definitions_measure_the_same_to_the_bit():
    cylinder = trimesh.creation.cylinder(radius=0.1, height=1.0, sections=128)
    points, faces = np.asarray(cylinder.vertices), np.asarray(cylinder.faces)
    points = points + np.random.default_rng(0).normal(0.0, 1e-3, points.shape)
    top, bottom = np.flatnonzero(points[:, 2] > 0.49), np.flatnonzero(points[:, 2] < -0.49)
    definitions = {
        "lengths": {"axis": {"layer": "wrap", "chains": [[bottom.tolist(), top.tolist()]]}},
        "circumferences": {"girth": {"layer": "skin", "landmarks": [int(top[0])], "triangles": "all"}},
        "triangle_sets": {"all": faces.tolist()},
    }
    indexed = indexed_definitions(definitions)
    assert isinstance(indexed["triangle_sets"]["all"], np.ndarray)
    assert isinstance(definitions["triangle_sets"]["all"], list)  # the written definitions stay as they are
    assert measure(points, points, indexed) == measure(points, points, definitions)
