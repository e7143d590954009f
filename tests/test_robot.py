"""The robot model: presets (Figs. 1-2, section 5), validation, model files."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, reject, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from cddr_opt import PAPER_SQUARE_SIDE, PAPER_TRIANGLE_SIDE, CableRobot

try:
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib


def shoelace(A: np.ndarray) -> float:
    """Signed area [m^2] of the polygon through the anchors in order (> 0: counterclockwise)."""
    x, y = A[:, 0], A[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


# ---------------------------------------------------------------------------- presets
def test_triangle_anchors_by_hand(triangle):
    # side 1: circumradius 1/sqrt(3), inradius sqrt(3)/6; A1 bottom-left, A2 bottom-right
    r_in, r_out = math.sqrt(3) / 6, 1 / math.sqrt(3)
    expected = np.array([[-0.5, -r_in], [0.5, -r_in], [0.0, r_out]])
    np.testing.assert_allclose(triangle.anchors, expected, rtol=0, atol=1e-15)
    assert triangle.n_cables == 3 and triangle.name == "triangle"
    assert PAPER_TRIANGLE_SIDE == 1.0


def test_square_anchors_by_hand(square):
    h = 0.6580 / 2
    expected = np.array([[-h, -h], [h, -h], [h, h], [-h, h]])
    np.testing.assert_array_equal(square.anchors, expected)  # exact: the edges are axis-aligned
    assert PAPER_SQUARE_SIDE == 0.6580


def test_square_has_the_triangle_area_to_four_digits(triangle, square):
    a_tri, a_sq = shoelace(triangle.anchors), shoelace(square.anchors)
    assert a_tri == pytest.approx(math.sqrt(3) / 4, abs=1e-15)
    assert a_sq == pytest.approx(0.658**2, abs=1e-15)
    assert round(a_tri, 4) == round(a_sq, 4) == 0.4330


@pytest.mark.parametrize("n", [3, 4, 5, 6, 8, 12])
def test_regular_polygon_conventions(n):
    side = 0.75
    A = CableRobot.regular(n, side).anchors
    np.testing.assert_allclose(A.mean(axis=0), 0.0, atol=1e-15)  # centroid at the origin
    edges = np.linalg.norm(np.roll(A, -1, axis=0) - A, axis=1)
    np.testing.assert_allclose(edges, side, rtol=1e-14)
    radii = np.hypot(A[:, 0], A[:, 1])
    np.testing.assert_allclose(radii, side / (2 * math.sin(math.pi / n)), rtol=1e-14)
    # cable 1 bottom-left, cable 2 bottom-right, on an exactly horizontal bottom edge
    assert A[0, 1] == A[1, 1] == A[:, 1].min()
    assert A[0, 0] == -side / 2 and A[1, 0] == side / 2
    # numbered counterclockwise: polar angles about the centroid increase from A1
    ang = np.unwrap(np.arctan2(A[:, 1], A[:, 0]))
    np.testing.assert_allclose(np.diff(ang), 2 * math.pi / n, rtol=1e-12)
    assert shoelace(A) > 0
    # mirror symmetry about the y axis is exact: A_j = (-x_i, y_i) for j = 1 - i (mod n)
    m = (1 - np.arange(n)) % n
    np.testing.assert_array_equal(A[m, 0], -A[:, 0])
    np.testing.assert_array_equal(A[m, 1], A[:, 1])


def test_presets_by_name(triangle, square):
    np.testing.assert_array_equal(CableRobot.preset("triangle").anchors, triangle.anchors)
    np.testing.assert_array_equal(CableRobot.preset("square").anchors, square.anchors)
    with pytest.raises(ValueError, match=r"unknown robot preset 'hexagon'.*square.*triangle"):
        CableRobot.preset("hexagon")


@pytest.mark.parametrize(
    ("n", "side", "exc", "msg"),
    [
        (2, 1.0, ValueError, "n >= 3"),
        (3.0, 1.0, TypeError, "integer"),
        (True, 1.0, TypeError, "integer"),
        (3, 0.0, ValueError, "positive finite"),
        (3, -1.0, ValueError, "positive finite"),
        (3, math.nan, ValueError, "positive finite"),
        (3, math.inf, ValueError, "positive finite"),
    ],
)
def test_regular_rejects_bad_arguments(n, side, exc, msg):
    with pytest.raises(exc, match=msg):
        CableRobot.regular(n, side)


# ---------------------------------------------------------------------------- validation
@pytest.mark.parametrize(
    ("anchors", "msg"),
    [
        ([[0, 0], [1, 0], [np.nan, 1]], r"finite; anchor 3"),
        ([[0, 0], [np.inf, 0], [0, 1]], r"finite; anchor 2"),
        ([0.0, 1.0, 2.0], r"shape \(n, 2\)"),
        (np.zeros((2, 2, 2)), r"shape \(n, 2\)"),
        ([[0.0, 0.0]], "at least 2 cables, got 1"),
        (np.zeros((0, 2)), "at least 2 cables, got 0"),
        ([[0, 0], [1, 0], [0, 1], [1, 0]], "anchors 2 and 4 coincide"),
        ([[0, 0], [0, 0]], "anchors 1 and 2 coincide"),
        ([[0, 0], [1, 1], [2, 2], [-3, -3]], "all 4 anchors lie on one line"),
        ([[0, 0], [1, 0], [0.5, 1e-12]], "all 3 anchors lie on one line"),
    ],
)
def test_bad_models_raise_value_error(anchors, msg):
    with pytest.raises(ValueError, match=msg):
        CableRobot(anchors)


def test_three_columns_are_a_spatial_robot_unless_2T_is_asked_for():
    A = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    assert CableRobot(A).motion == "3T"  # (n, 3) anchors: a spatial point robot
    with pytest.raises(ValueError, match=r"anchors of a 2T robot must have shape \(n, 2\)"):
        CableRobot(A, motion="2T")


def test_non_numeric_models_raise_type_error():
    with pytest.raises(TypeError, match="anchors must be an array of numbers"):
        CableRobot("0 0 1 0 0 1")
    with pytest.raises(TypeError, match="anchors must be an array of numbers"):
        CableRobot([[0, 0], [1]])  # ragged
    with pytest.raises(TypeError, match="name must be a string"):
        CableRobot([[0, 0], [1, 0], [0, 1]], name=3)


def test_two_cable_robot_is_valid():
    robot = CableRobot([[0.0, 0.0], [1.0, 0.0]])
    assert robot.n_cables == 2
    assert not robot.contains([0.5, 0.0]) and not robot.contains([0.5, 0.1])


def test_anchors_are_a_read_only_copy():
    src = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    robot = CableRobot(src)
    src[0] = 5.0
    assert robot.anchors[0].tolist() == [0.0, 0.0]
    with pytest.raises(ValueError, match="read-only"):
        robot.anchors[0, 0] = 1.0


def test_contains_strict_interior_and_margin(square):
    h = 0.329
    P = np.array([[0, 0], [h - 0.01, 0], [h, 0], [h + 0.01, 0], [h, h], [0, -h]])
    np.testing.assert_array_equal(square.contains(P), [True, True, False, False, False, False])
    assert square.contains([h - 0.01, 0.0], margin=0.005)
    assert not square.contains([h - 0.01, 0.0], margin=0.02)
    assert square.centroid.tolist() == [0.0, 0.0]


# ---------------------------------------------------------------------------- model files
@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_save_load_round_trip(tmp_path, triangle, square, suffix):
    for robot in (triangle, square, CableRobot([[0.1, -0.2], [1.3, 0.05]], name="two")):
        path = robot.save(tmp_path / f"{robot.name}{suffix}")
        back = CableRobot.load(path)
        np.testing.assert_array_equal(back.anchors, robot.anchors)  # exact: repr round-trips
        assert back.name == robot.name


def test_saved_files_are_human_readable(tmp_path, square):
    text = square.save(tmp_path / "sq.toml").read_text()
    assert 'units = "m"' in text and "anchors = [" in text and "[-0.329, -0.329]" in text
    expected = {"schema_version": 1, "name": "square", "units": "m", "motion": "2T",
                "anchors": square.anchors.tolist(), "t_min": 0.0, "t_max": math.inf,
                "mass": 0.0, "gravity": [0.0, 0.0]}
    assert tomllib.loads(text) == expected  # TOML writes no upper limit as inf
    data = json.loads(square.save(tmp_path / "sq.json").read_text())
    assert data == {**expected, "t_max": None}  # JSON writes it as null


def test_hand_written_files_load(tmp_path):
    (tmp_path / "mine.toml").write_text(
        '# my robot\nname = "lab"\ndescription = "bench rig"\n'
        "anchors = [[0, 0], [2, 0], [2, 1.5], [0, 1.5]]\n"
    )
    robot = CableRobot.load(tmp_path / "mine.toml")
    assert robot.name == "lab" and robot.anchors.tolist() == [[0, 0], [2, 0], [2, 1.5], [0, 1.5]]
    (tmp_path / "mine.json").write_text('{"anchors": [[0, 0], [1, 0], [0, 1]]}')
    robot = CableRobot.load(str(tmp_path / "mine.json"))
    assert robot.name == "robot" and robot.n_cables == 3


@pytest.mark.parametrize(
    ("name", "content", "msg"),
    [
        ("a.toml", 'name = "x"\n', "no 'anchors' entry"),
        ("a.json", '{"name": "x"}', "no 'anchors' entry"),
        ("a.toml", 'units = "mm"\nanchors = [[0, 0], [1, 0], [0, 1]]\n', "metres.*'mm'"),
        ("a.json", '{"units": "ft", "anchors": [[0, 0], [1, 0]]}', "metres.*'ft'"),
        ("a.toml", "anchors = [[0, 0], [1, 0]\n", "is not valid"),
        ("a.toml", "anchors = [[0, 0], [1, 0]]\nanchors = [[1, 1]]\n", "is not valid"),
        ("a.json", '{"anchors": [[0, 0], [1, 0]],}', "is not valid"),
        ("a.json", "[[0, 0], [1, 0]]", "table/object with 'anchors'"),
        ("a.json", '{"anchors": [[0, 0], [1, 0]], "colour": 2}', r"unknown entries.*'colour'"),
        ("a.toml", 'anchors = "0 0 1 0"\n', "anchors must be an array of numbers"),
        ("a.toml", "anchors = [[0, 0], [1, 1], [2, 2]]\n", "lie on one line"),
        ("a.json", '{"anchors": [[0, 0], [1, NaN], [0, 1]]}', "finite"),
        ("a.json", '{"motion": "2T", "anchors": [[0, 0, 1], [1, 0, 1]]}', r"shape \(n, 2\)"),
        ("a.toml", "name = 7\nanchors = [[0, 0], [1, 0]]\n", "name must be a string, got 7"),
        # schema version 1: spatial and rigid-body entries
        ("a.json", '{"schema_version": 2, "anchors": [[0, 0], [1, 0]]}', "version 2 is newer"),
        ("a.json", '{"schema_version": "1", "anchors": [[0, 0], [1, 0]]}', "positive integer"),
        ("a.json", '{"motion": 3, "anchors": [[0, 0], [1, 0]]}', "motion must be a string"),
        ("a.json", '{"motion": "1R2T", "anchors": [[0, 0], [1, 0]]}', "all attachments coincide"),
        ("a.json", '{"anchors": [[0, 0], [1, 0]], "t_min": null}', "t_min must be a number"),
        ("a.json", '{"anchors": [[0, 0], [1, 0]], "mass": "heavy"}', "mass must be a number"),
    ],
)
def test_bad_files_raise_value_error_naming_the_file(tmp_path, name, content, msg):
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(ValueError, match=msg) as info:
        CableRobot.load(path)
    assert str(path) in str(info.value)


def test_unreadable_files_raise_value_error(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"cannot read robot file .*missing.toml.*No such"):
        CableRobot.load(tmp_path / "missing.toml")
    with pytest.raises(ValueError, match="cannot read robot file"):
        CableRobot.load(tmp_path)  # a directory
    (tmp_path / "bin.json").write_bytes(b"\xff\xfe{\x00")
    with pytest.raises(ValueError, match="not UTF-8"):
        CableRobot.load(tmp_path / "bin.json")


finite = st.floats(-10.0, 10.0, allow_nan=False, width=64)


@settings(max_examples=100, deadline=None, derandomize=True)
@given(
    anchors=arrays(np.float64, st.tuples(st.integers(2, 6), st.just(2)), elements=finite),
    name=st.text(max_size=20),
    suffix=st.sampled_from([".toml", ".json"]),
)
def test_property_any_valid_robot_round_trips_through_a_file(tmp_path_factory, anchors, name,
                                                             suffix):
    try:
        robot = CableRobot(anchors, name=name)
    except ValueError:  # coincident or collinear draws are rightly rejected
        reject()
    path = robot.save(tmp_path_factory.mktemp("rt") / f"r{suffix}")
    back = CableRobot.load(path)
    np.testing.assert_array_equal(back.anchors, robot.anchors)
    assert back.name == name


@pytest.mark.parametrize("robot", [CableRobot.paper_square(), CableRobot.preset("cogiro")],
                         ids=["square", "cogiro"])
def test_a_robots_arrays_cannot_be_made_writeable(robot) -> None:
    # the compiled paths remember per-robot constants: a robot must stay as it was built
    for name in ("anchors", "attachments", "t_min", "t_max"):
        a = getattr(robot, name)
        if isinstance(a, np.ndarray):
            assert not a.flags.writeable
            with pytest.raises(ValueError):
                a.setflags(write=True)
