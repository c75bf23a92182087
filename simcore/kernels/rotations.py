"""Vectors and rotations for the kernels: cross products, unit quaternions, frame changes.

Quaternions are ``(w, x, y, z)`` and rotate body-frame vectors into the inertial frame. Vectors
are passed as components (three floats) where that spares an allocation in the hot path.
"""

from __future__ import annotations

import math

from simcore.kernels.jit import kernel


@kernel
def cross(a0, a1, a2, b0, b1, b2):
    """Cross product of two 3-vectors given by components."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@kernel
def perpendicular(a0, a1, a2):
    """A vector perpendicular to a, not normalised: a × e_x, or a × e_y where a is near e_x."""
    if abs(a0) < 0.9:
        return cross(a0, a1, a2, 1.0, 0.0, 0.0)
    return cross(a0, a1, a2, 0.0, 1.0, 0.0)


@kernel
def quat_to_matrix(q, out):
    """Rotation matrix (3×3, row-major into ``out``) of a unit quaternion (w, x, y, z)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    out[0, 0] = 1.0 - 2.0 * (y * y + z * z)
    out[0, 1] = 2.0 * (x * y - w * z)
    out[0, 2] = 2.0 * (x * z + w * y)
    out[1, 0] = 2.0 * (x * y + w * z)
    out[1, 1] = 1.0 - 2.0 * (x * x + z * z)
    out[1, 2] = 2.0 * (y * z - w * x)
    out[2, 0] = 2.0 * (x * z - w * y)
    out[2, 1] = 2.0 * (y * z + w * x)
    out[2, 2] = 1.0 - 2.0 * (x * x + y * y)


@kernel
def quat_derivative_inertial(q, wx, wy, wz, out):
    """dq/dt for an angular velocity given in the inertial frame: ½·(0, ω) ⊗ q."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    out[0] = 0.5 * (-wx * x - wy * y - wz * z)
    out[1] = 0.5 * (wx * w + wy * z - wz * y)
    out[2] = 0.5 * (-wx * z + wy * w + wz * x)
    out[3] = 0.5 * (wx * y - wy * x + wz * w)


@kernel
def quat_derivative_body(q, wx, wy, wz, out):
    """dq/dt for an angular velocity given in the body frame: ½·q ⊗ (0, ω)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    out[0] = 0.5 * (-x * wx - y * wy - z * wz)
    out[1] = 0.5 * (w * wx + y * wz - z * wy)
    out[2] = 0.5 * (w * wy - x * wz + z * wx)
    out[3] = 0.5 * (w * wz + x * wy - y * wx)


@kernel
def rotate_to_body(q, v0, v1, v2):
    """Components in the body frame of an inertial vector (q rotates body -> inertial)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    # R^T v, R the rotation matrix of q (see quat_to_matrix).
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    b0 = (1.0 - 2.0 * (yy + zz)) * v0 + 2.0 * (xy + wz) * v1 + 2.0 * (xz - wy) * v2
    b1 = 2.0 * (xy - wz) * v0 + (1.0 - 2.0 * (xx + zz)) * v1 + 2.0 * (yz + wx) * v2
    b2 = 2.0 * (xz + wy) * v0 + 2.0 * (yz - wx) * v1 + (1.0 - 2.0 * (xx + yy)) * v2
    return b0, b1, b2


@kernel
def rotate_to_inertial(q, b0, b1, b2):
    """Inertial components of a body-frame vector (q rotates body -> inertial)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    v0 = (1.0 - 2.0 * (yy + zz)) * b0 + 2.0 * (xy - wz) * b1 + 2.0 * (xz + wy) * b2
    v1 = 2.0 * (xy + wz) * b0 + (1.0 - 2.0 * (xx + zz)) * b1 + 2.0 * (yz - wx) * b2
    v2 = 2.0 * (xz - wy) * b0 + 2.0 * (yz + wx) * b1 + (1.0 - 2.0 * (xx + yy)) * b2
    return v0, v1, v2


@kernel
def _normalise4(y, o):
    n = math.sqrt(y[o] ** 2 + y[o + 1] ** 2 + y[o + 2] ** 2 + y[o + 3] ** 2)
    for i in range(4):
        y[o + i] /= n
