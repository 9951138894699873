"""The one frame-transform module (docs/ports.md section 1).

Earth frame: NED (north, east, down), origin at still-water level.
Body frame: origin amidships on the centreline at the waterline; x forward, y starboard, z down.
Euler angles roll phi, pitch theta, yaw psi in the zyx convention (Fossen 2011, eq. 2.18):
R = Rz(psi) Ry(theta) Rx(phi) maps body-frame vectors to the earth frame.

All functions take and return plain numpy arrays; they are used by every physics module, the
orchestrator's direct mode and the tests, so there is exactly one implementation of each.
"""

from __future__ import annotations

import math

import numpy as np


def rotation_body_to_earth(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """Rotation matrix R(phi, theta, psi): ``v_earth = R @ v_body`` (Fossen 2011, eq. 2.18)."""
    cphi, sphi = math.cos(roll), math.sin(roll)
    cth, sth = math.cos(pitch), math.sin(pitch)
    cpsi, spsi = math.cos(yaw), math.sin(yaw)
    return np.array(
        (
            (cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth),
            (spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi),
            (-sth, cth * sphi, cth * cphi),
        )
    )


def euler_rate_matrix(roll: float, pitch: float) -> np.ndarray:
    """T(phi, theta) with ``d(phi, theta, psi)/dt = T @ (p, q, r)`` (Fossen 2011, eq. 2.29).

    Singular at pitch = +-90 deg, which a floating ship never reaches; the caller guards.
    """
    cphi, sphi = math.cos(roll), math.sin(roll)
    cth, tth = math.cos(pitch), math.tan(pitch)
    return np.array(
        (
            (1.0, sphi * tth, cphi * tth),
            (0.0, cphi, -sphi),
            (0.0, sphi / cth, cphi / cth),
        )
    )


def earth_to_body(rotation: np.ndarray, vector_earth: np.ndarray) -> np.ndarray:
    """Express an earth-frame vector in the body frame (``R.T @ v``)."""
    return rotation.T @ vector_earth


def body_to_earth(rotation: np.ndarray, vector_body: np.ndarray) -> np.ndarray:
    """Express a body-frame vector in the earth frame (``R @ v``)."""
    return rotation @ vector_body


def earth_point_to_body(
    rotation: np.ndarray, origin_earth: np.ndarray, point_earth: np.ndarray
) -> np.ndarray:
    """Body-frame coordinates of an earth-frame point, given the body origin in the earth frame."""
    return rotation.T @ (point_earth - origin_earth)


def body_point_to_earth(
    rotation: np.ndarray, origin_earth: np.ndarray, point_body: np.ndarray
) -> np.ndarray:
    """Earth-frame coordinates of a body-frame point."""
    return origin_earth + rotation @ point_body


def point_velocity(
    linear_velocity: np.ndarray, angular_velocity: np.ndarray, point: np.ndarray
) -> np.ndarray:
    """Velocity of a rigid-body material point: v + omega x r (all in the same frame; arrays
    or sequences of floats, the same arithmetic either way).

    Written out in scalars: ``np.cross`` costs about 10 us per call on 3-vectors, which is
    a third of a contact evaluation in the hot path.
    """
    vx, vy, vz = linear_velocity[0], linear_velocity[1], linear_velocity[2]
    wx, wy, wz = angular_velocity[0], angular_velocity[1], angular_velocity[2]
    rx, ry, rz = point[0], point[1], point[2]
    return np.array((vx + wy * rz - wz * ry, vy + wz * rx - wx * rz, vz + wx * ry - wy * rx))


def moment_about_origin(point: np.ndarray, force: np.ndarray) -> np.ndarray:
    """Moment about the frame origin of ``force`` applied at ``point``: r x F."""
    rx, ry, rz = point[0], point[1], point[2]
    fx, fy, fz = force[0], force[1], force[2]
    return np.array((ry * fz - rz * fy, rz * fx - rx * fz, rx * fy - ry * fx))


# --- the z-up frame of BEM codes (capytaine, WAMIT, NEMOH) -----------------------------------
#: Their body frame has x forward, y to port, z up: ours rotated by pi about x. The DOF sign
#: map S (surge, sway, heave, roll, pitch, yaw) takes a 6-vector between the two frames, and
#: a 6x6 coefficient matrix M to S M S (S is its own inverse).
Z_UP_DOF_SIGNS = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])


def points_to_z_up(points: np.ndarray) -> np.ndarray:
    """Body-frame points (..., 3) in the z-up, y-to-port frame of BEM codes: (x, -y, -z)."""
    return np.asarray(points, dtype=float) * np.array([1.0, -1.0, -1.0])


def z_up_matrix_to_body(matrix: np.ndarray) -> np.ndarray:
    """(..., 6, 6) coefficients between the z-up frame and ours, either way: S M S."""
    return np.asarray(matrix, dtype=float) * Z_UP_DOF_SIGNS[:, None] * Z_UP_DOF_SIGNS[None, :]
