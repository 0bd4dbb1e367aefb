"""The one 3-2-1 rotation (towflight/rotation.py), used by the module and the JSBSim aircraft."""

import math

import numpy as np

from towflight.rotation import body_to_fixed, body_to_fixed_rows


def test_axes_of_yaw_pitch_and_roll() -> None:
    # the arguments are (yaw, pitch, roll): yaw 90 deg points body x east (+y); pitch 90 deg
    # points it up (-z); roll 90 deg right points body y (the right wing) down (+z)
    np.testing.assert_allclose(
        body_to_fixed(math.pi / 2, 0.0, 0.0) @ [1, 0, 0], [0, 1, 0], atol=1e-15
    )
    np.testing.assert_allclose(
        body_to_fixed(0.0, math.pi / 2, 0.0) @ [1, 0, 0], [0, 0, -1], atol=1e-15
    )
    np.testing.assert_allclose(
        body_to_fixed(0.0, 0.0, math.pi / 2) @ [0, 1, 0], [0, 0, 1], atol=1e-15
    )


def test_orthogonal_and_the_rows_are_the_matrix() -> None:
    matrix = body_to_fixed(2.0, -0.2, 0.3)
    np.testing.assert_allclose(matrix @ matrix.T, np.eye(3), atol=1e-15)
    assert abs(np.linalg.det(matrix) - 1.0) < 1e-14  # a rotation, not a reflection
    assert tuple(matrix.ravel()) == body_to_fixed_rows(2.0, -0.2, 0.3)
