"""The 3-2-1 (yaw, pitch, roll) rotation from body axes to a north-east-down-like frame.

One implementation for the towed module (body axes to the paper's fixed frame, x along the
initial heading, y right, z down) and the JSBSim aircraft (body axes to the local NED axes):
yaw psi about z, then pitch vartheta about the new y, then roll varphi about the new x
(paper-notes.md; Etkin). Its product with the body-axis velocity (u, v, w) is the left-hand
side of the paper's velocity-matching equation (section 3). Arguments are always in the order
yaw, pitch, roll.
"""

import math

import numpy as np
from numba.extending import register_jitable


def body_to_fixed(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """Rotation matrix C with v_fixed = C v_body for 3-2-1 Euler angles (psi, vartheta, varphi)."""
    return np.array(body_to_fixed_rows(yaw, pitch, roll)).reshape(3, 3)


@register_jitable
def body_to_fixed_rows(
    yaw: float, pitch: float, roll: float
) -> tuple[float, float, float, float, float, float, float, float, float]:
    """The nine entries of ``body_to_fixed`` row by row, as plain floats (the fast path of the
    module's residual, evaluated many times per step). A Python function, which compiled code
    may call too (``register_jitable``: the JSBSim tow point's state, towpoint/jsbsim_flight.py)."""
    s_psi, c_psi = math.sin(yaw), math.cos(yaw)
    s_th, c_th = math.sin(pitch), math.cos(pitch)
    s_ph, c_ph = math.sin(roll), math.cos(roll)
    return (
        c_th * c_psi,
        s_ph * s_th * c_psi - c_ph * s_psi,
        c_ph * s_th * c_psi + s_ph * s_psi,
        c_th * s_psi,
        s_ph * s_th * s_psi + c_ph * c_psi,
        c_ph * s_th * s_psi - s_ph * c_psi,
        -s_th,
        s_ph * c_th,
        c_ph * c_th,
    )
