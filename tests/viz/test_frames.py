"""Display frame, attitude quaternions, colour scale and run loading."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from towflight.results import RunData, load_run
from towflight.schedule import Schedule
from towflight.viz.frames import (
    aircraft_attitude,
    attitude_from_velocity,
    attitude_to_display_wxyz,
    nice_ceil,
    tension_colors,
    tension_range_for,
    to_display,
)


def rotate(q_wxyz: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate v by the unit quaternion q (w, x, y, z), written out independently of frames.py."""
    w, x, y, z = q_wxyz
    matrix = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    return matrix @ v


def test_display_is_a_half_turn_about_x() -> None:
    np.testing.assert_array_equal(to_display(np.array([1.0, 2.0, 3.0])), [1.0, -2.0, -3.0])


@pytest.mark.parametrize(
    ("roll", "pitch", "yaw", "body_axis", "expected_display"),
    [
        # Yawing 90 deg to the right points the nose along physics +y, i.e. display -y.
        (0.0, 0.0, np.pi / 2, [1, 0, 0], [0, -1, 0]),
        # Pitching 30 deg nose up raises the nose: display z > 0.
        (0.0, np.pi / 6, 0.0, [1, 0, 0], [np.cos(np.pi / 6), 0, np.sin(np.pi / 6)]),
        # Rolling 30 deg right lowers the right wing, so the left wing (display body +y) rises.
        (np.pi / 6, 0.0, 0.0, [0, 1, 0], [0, np.cos(np.pi / 6), np.sin(np.pi / 6)]),
        # Yaw is applied before pitch (3-2-1): nose to the right and up.
        (0.0, np.pi / 6, np.pi / 2, [1, 0, 0], [0, -np.cos(np.pi / 6), np.sin(np.pi / 6)]),
    ],
)
def test_attitude_quaternion_turns_body_axes_the_right_way(
    roll: float, pitch: float, yaw: float, body_axis: list, expected_display: list
) -> None:
    q = attitude_to_display_wxyz(np.array(roll), np.array(pitch), np.array(yaw))
    assert np.linalg.norm(q) == pytest.approx(1.0)
    np.testing.assert_allclose(rotate(q, np.array(body_axis, float)), expected_display, atol=1e-12)


def test_attitude_from_velocity() -> None:
    roll, pitch, yaw = attitude_from_velocity(np.array([[0.0, 150.0, 0.0], [150.0, 0.0, -15.0]]))
    np.testing.assert_allclose(yaw, [np.pi / 2, 0.0])
    np.testing.assert_allclose(pitch, [0.0, np.arctan2(15.0, 150.0)])  # climbing: nose up
    np.testing.assert_array_equal(roll, [0.0, 0.0])


def test_tension_scale_and_colours() -> None:
    assert nice_ceil(3.7) == 5.0 and nice_ceil(2000.0) == 2000.0 and nice_ceil(2001.0) == 2500.0
    low, high = tension_range_for(np.array([3012.0, 3950.0, np.nan]))
    assert low <= 3012.0 and high >= 3950.0 and high - low < 2000.0
    colours = tension_colors(np.array([low, high, low - 100.0, np.nan]), (low, high))
    # The ends of the scale differ; values off the scale clip to its ends; NaN shows as the low end.
    assert tuple(colours[0]) != tuple(colours[1])
    np.testing.assert_array_equal(colours[2], colours[0])
    np.testing.assert_array_equal(colours[3], colours[0])


def test_run_loaded_from_disk_equals_the_records(
    coupled_records, coupled_results_dir: Path
) -> None:
    # the coupled run: every optional series makes the round trip through the files
    disk = load_run(coupled_results_dir)
    memory = RunData.from_records(coupled_records)
    assert disk.scenario_name == "coupled module turn"
    assert disk.is_coupled and disk.has_body_attitude
    for name in (
        "time",
        "node_count",
        "cable_position",
        "cable_tension",
        "tension_aircraft_end",
        "tension_body_end",
        "cable_length",
        "aircraft_position",
        "body_position",
        "aircraft_velocity",
        "body_attitude",
        "aircraft_attitude",
        "aircraft_airspeed",
        "aircraft_throttle",
    ):
        np.testing.assert_array_equal(getattr(disk, name), getattr(memory, name), err_msg=name)


def test_drogue_run_has_no_optional_series(drogue_results_dir: Path) -> None:
    data = load_run(drogue_results_dir)
    assert data.body_attitude is None and not data.is_coupled
    attitude = aircraft_attitude(data)
    # the heading from the velocity is the integral of the run's turn-rate schedule
    turn = Schedule((0.5, 1.5), (0.0, 0.0748), "cosine")
    expected = np.array([turn.integral(0.0, t) for t in data.time])
    np.testing.assert_allclose(attitude[:, 2], expected, atol=1e-12)


def test_live_scale_leaves_room_above_and_below_the_first_level() -> None:
    from towflight.viz.frames import tension_range_from_first

    first = np.linspace(2260.0, 2700.0, 31)  # the paper-3 run's first level, roughly
    low, high = tension_range_from_first(first)
    # Room for the retrieval's rise (~1.3x) and drop, yet not so wide that one cable is one colour.
    assert low <= 0.6 * first.min() and high >= 1.5 * first.max()
    assert high - low <= 3.0 * first.max()
