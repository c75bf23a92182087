"""Numba kernels of the dynamic model: rotations, Hertz ball-race contact and strip traction.

Everything here is ``@njit`` on float64 scalars and flat float64 arrays, allocation-free, so
that the right-hand side can call it thousands of times per simulated millisecond. The slow,
obviously correct NumPy twins live in ``tests/naive.py``; every kernel is compared with them.

Conventions
-----------
- Inertial frame: x along the bearing axis; the radial unit vector at azimuth ψ is
  ``e_r = (0, -sin ψ, cos ψ)`` and the circumferential one ``e_t = e_x × e_r``, so the shaft
  turns positively about +x (see :mod:`simcore.quasistatic`).
- Quaternions are ``(w, x, y, z)`` and rotate body-frame vectors into the inertial frame.
- A ball-race contact is described in its contact frame ``Ok xk yk zk``: ``zk`` the unit
  vector from the ball centre towards the contact point, ``yk = e_t`` the rolling direction
  and ``xk = yk × zk`` the major axis of the ellipse (across the groove), as in the seed paper.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# Brewe-Hamrock fits, the same constants as simcore.hertz (kept literal for numba).
from simcore.hertz import HB_E_A, HB_E_B, HB_KAPPA_COEF, HB_KAPPA_EXP

RACE_INNER = 0
RACE_OUTER = 1

#: Traction laws, selected by an integer code with a coefficient array (see traction_ratio).
TRACTION_NIU2017 = 0  # μ = μ_max·min(u/u_sat, 1): paper Eq. 18 (μ_max = 0.08, u_sat = 1 m/s)
TRACTION_COULOMB = 1  # μ = μ_max·u/sqrt(u² + u_reg²): regularised Coulomb friction

#: Size of the per-contact diagnostics record written by race_contact (see its docstring).
CONTACT_DIAG_SIZE = 18


# ---------------------------------------------------------------------------------------------
# Small vector helpers
# ---------------------------------------------------------------------------------------------
@njit(cache=True)
def cross(a0, a1, a2, b0, b1, b2):
    """Cross product of two 3-vectors given by components."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)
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


@njit(cache=True)
def quat_derivative_inertial(q, wx, wy, wz, out):
    """dq/dt for an angular velocity given in the inertial frame: ½·(0, ω) ⊗ q."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    out[0] = 0.5 * (-wx * x - wy * y - wz * z)
    out[1] = 0.5 * (wx * w + wy * z - wz * y)
    out[2] = 0.5 * (-wx * z + wy * w + wz * x)
    out[3] = 0.5 * (wx * y - wy * x + wz * w)


@njit(cache=True)
def quat_derivative_body(q, wx, wy, wz, out):
    """dq/dt for an angular velocity given in the body frame: ½·q ⊗ (0, ω)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    out[0] = 0.5 * (-x * wx - y * wy - z * wz)
    out[1] = 0.5 * (w * wx + y * wz - z * wy)
    out[2] = 0.5 * (w * wy - x * wz + z * wx)
    out[3] = 0.5 * (w * wz + x * wy - y * wx)


# ---------------------------------------------------------------------------------------------
# Hertz contact (Brewe-Hamrock fits; see simcore.hertz for the exact solution and the docs)
# ---------------------------------------------------------------------------------------------
@njit(cache=True)
def hertz_ellipse(load_n, ball_diameter_m, pitch_diameter_m, groove_factor, contact_angle_rad,
                  race, compliance_per_pa):
    """Semi-axes a (across the groove) and b (rolling direction) of a ball-race contact [m].

    Parameters
    ----------
    load_n : float
        Normal load Q >= 0 [N].
    ball_diameter_m, pitch_diameter_m : float
        D and d_m [m].
    groove_factor : float
        f of the race [-].
    contact_angle_rad : float
        Contact angle at that race [rad].
    race : int
        RACE_INNER or RACE_OUTER.
    compliance_per_pa : float
        η = (1-ν1²)/E1 + (1-ν2²)/E2 [1/Pa].

    Returns
    -------
    a_m, b_m : float
    """
    d = ball_diameter_m
    gamma = d * math.cos(contact_angle_rad) / pitch_diameter_m
    if race == RACE_INNER:
        rho_roll = (2.0 / d) * gamma / (1.0 - gamma)
    else:
        rho_roll = -(2.0 / d) * gamma / (1.0 + gamma)
    inv_rx = 2.0 / d + rho_roll
    inv_ry = 2.0 / d - 1.0 / (groove_factor * d)
    ratio = inv_rx / inv_ry
    if ratio < 1.0:
        ratio = 1.0 / ratio
    kappa = HB_KAPPA_COEF * ratio**HB_KAPPA_EXP
    e_int = HB_E_A + HB_E_B / ratio
    sum_rho = inv_rx + inv_ry
    scale = (3.0 * compliance_per_pa * load_n / (2.0 * sum_rho)) ** (1.0 / 3.0)
    a = (2.0 * kappa * kappa * e_int / math.pi) ** (1.0 / 3.0) * scale
    b = (2.0 * e_int / (math.pi * kappa)) ** (1.0 / 3.0) * scale
    return a, b


# ---------------------------------------------------------------------------------------------
# Traction law
# ---------------------------------------------------------------------------------------------
@njit(cache=True)
def traction_ratio(slip_speed_m_s, law, coefficients):
    """μ(u)/u for a traction law [s/m]: the traction force is -μ(u)/u · dQ · (slip vector).

    Returning μ/u instead of μ keeps the force smooth through u = 0 (no direction to divide by).

    Parameters
    ----------
    slip_speed_m_s : float
        Magnitude u of the local slip velocity [m/s].
    law : int
        TRACTION_NIU2017: μ = c0·min(u/c1, 1) (paper Eq. 18: c0 = 0.08, c1 = 1 m/s);
        TRACTION_COULOMB: μ = c0·u/sqrt(u² + c1²) (regularised Coulomb, c1 the regularisation
        speed).
    coefficients : ndarray
        c0, c1 as above.
    """
    c0 = coefficients[0]
    c1 = coefficients[1]
    if law == TRACTION_NIU2017:
        if slip_speed_m_s < c1:
            return c0 / c1
        return c0 / slip_speed_m_s
    return c0 / math.sqrt(slip_speed_m_s * slip_speed_m_s + c1 * c1)


# ---------------------------------------------------------------------------------------------
# Ball-race contact
# ---------------------------------------------------------------------------------------------
@njit(cache=True)
def race_contact(ball_pos, ball_vel, ball_omega, race_pos, race_vel, race_spin_rad_s,
                 groove_axial_m, groove_radius_m, groove_factor, ball_diameter_m,
                 pitch_diameter_m, race, stiffness, damping_ratio, compliance_per_pa,
                 n_strips, law, law_coefficients, force, moment, diag):
    """Normal and traction forces of one ball on one race groove.

    The race is a body whose axis stays along x (no tilt), centred at ``race_pos`` and turning
    at ``race_spin_rad_s`` about x. Its groove-curvature centre lies, in the azimuthal plane of
    the ball, at axial offset ``groove_axial_m`` and radius ``groove_radius_m`` (seed paper
    Eqs. 2-4). The approach is δ = |r_b - c| - (f - ½)·D, the normal load
    Q = K·δ^1.5·(1 + damping_ratio·dδ/dt / δ-scale) (Hunt-Crossley form, only while δ > 0 and
    never pulling), and the traction is integrated over ``n_strips`` equal strips along the major
    axis of the Hertz ellipse. Each strip carries the Hertz share of the load,
    (3Q/4a)·(1 - x²/a²)·dx, at a point of the deformed contact surface (radius
    R = 2fD/(2f + 1) across the groove), where the slip is the ball's surface velocity minus the
    race's there.

    Parameters
    ----------
    ball_pos, ball_vel, ball_omega : ndarray (3,)
        Ball centre [m], velocity [m/s], angular velocity (inertial frame) [rad/s].
    race_pos, race_vel : ndarray (3,)
        Race centre [m] and velocity [m/s].
    race_spin_rad_s : float
        Race angular speed about +x [rad/s].
    groove_axial_m, groove_radius_m : float
        Groove-curvature-centre locus: axial offset from the race centre and radius [m].
    groove_factor : float
        f of this race [-].
    ball_diameter_m, pitch_diameter_m : float
        D, d_m [m].
    race : int
        RACE_INNER or RACE_OUTER (for the curvature of the ellipse).
    stiffness : float
        K of Q = K·δ^1.5 [N/m^1.5].
    damping_ratio : float
        Hunt-Crossley coefficient [s/m]: Q = K·δ^1.5·(1 + damping_ratio·dδ/dt), 0 switches off.
    compliance_per_pa : float
        Combined compliance for the ellipse size [1/Pa].
    n_strips : int
        Strips across the ellipse; 0 switches traction off.
    law : int
        Traction law code (see :func:`traction_ratio`).
    law_coefficients : ndarray
        Its coefficients.
    force, moment : ndarray (3,)
        Output: force on the ball [N] and moment on the ball about its centre [N·m]. The race
        receives -force at the contact, i.e. its moment follows from ``diag``.
    diag : ndarray (CONTACT_DIAG_SIZE,)
        Output: [0] δ [m], [1] Q [N], [2] contact angle [rad], [3] a [m], [4] b [m],
        [5] p_max [Pa], [6:9] contact point [m], [9:12] traction force on the ball [N],
        [12:15] v_x and [15:18] v_y (ball minus race) at A1 (x = -a), Ok (0) and A2 (+a)
        [m/s]. All zero when there is no contact.

    Returns
    -------
    bool
        True when the ball touches the race.
    """
    for i in range(3):
        force[i] = 0.0
        moment[i] = 0.0
    for i in range(CONTACT_DIAG_SIZE):
        diag[i] = 0.0
    # Ball centre relative to the race centre; its azimuthal plane.
    dx = ball_pos[0] - race_pos[0]
    dy = ball_pos[1] - race_pos[1]
    dz = ball_pos[2] - race_pos[2]
    rho = math.sqrt(dy * dy + dz * dz)
    ery = dy / rho
    erz = dz / rho
    # Ball centre relative to the groove-curvature centre (Eq. 3).
    vx = dx - groove_axial_m
    vr = rho - groove_radius_m
    dist = math.sqrt(vx * vx + vr * vr)
    half = 0.5 * ball_diameter_m
    delta = dist - (groove_factor - 0.5) * ball_diameter_m
    if delta <= 0.0:
        return False
    # Unit vector from the ball centre towards the contact point (zk), in the azimuthal plane.
    ux = vx / dist
    ur = vr / dist
    zk0 = ux
    zk1 = ur * ery
    zk2 = ur * erz
    # Rolling direction yk = e_t = e_x × e_r, and major axis xk = yk × zk.
    yk0 = 0.0
    yk1 = -erz
    yk2 = ery
    xk0, xk1, xk2 = cross(yk0, yk1, yk2, zk0, zk1, zk2)
    if race == RACE_OUTER:
        alpha = math.atan2(ux, ur)
    else:
        alpha = math.atan2(-ux, -ur)
    # Approach rate: relative velocity of ball and race centres along zk (groove translates).
    rel_v0 = ball_vel[0] - race_vel[0]
    rel_v1 = ball_vel[1] - race_vel[1]
    rel_v2 = ball_vel[2] - race_vel[2]
    # The curvature centre also moves with the ball's azimuth, but only tangentially to zk.
    delta_rate = rel_v0 * zk0 + rel_v1 * zk1 + rel_v2 * zk2
    q_elastic = stiffness * delta**1.5
    load = q_elastic * (1.0 + damping_ratio * delta_rate)
    if load < 0.0:
        load = 0.0
    # Normal force on the ball pushes it away from the contact point.
    force[0] = -load * zk0
    force[1] = -load * zk1
    force[2] = -load * zk2
    a, b = hertz_ellipse(load, ball_diameter_m, pitch_diameter_m, groove_factor, alpha, race,
                         compliance_per_pa)
    diag[0] = delta
    diag[1] = load
    diag[2] = alpha
    diag[3] = a
    diag[4] = b
    if a > 0.0 and b > 0.0:
        diag[5] = 3.0 * load / (2.0 * math.pi * a * b)
    pc0 = ball_pos[0] + half * zk0
    pc1 = ball_pos[1] + half * zk1
    pc2 = ball_pos[2] + half * zk2
    diag[6] = pc0
    diag[7] = pc1
    diag[8] = pc2
    # Slip at the ends and centre of the major axis (the paper's A1, Ok, A2).
    radius_def = 2.0 * groove_factor * ball_diameter_m / (2.0 * groove_factor + 1.0)
    for k in range(3):
        xk_pos = (k - 1.0) * a
        sx, sy = slip_at(xk_pos, ball_pos, ball_vel, ball_omega, race_pos, race_vel,
                         race_spin_rad_s, half, radius_def, zk0, zk1, zk2, xk0, xk1, xk2,
                         yk0, yk1, yk2)
        diag[12 + k] = sx
        diag[15 + k] = sy
    if n_strips <= 0 or load == 0.0:
        return True
    # Strip weights (1 - ξ²) normalised so that the strips carry exactly Q.
    weight_sum = 0.0
    for k in range(n_strips):
        xi = -1.0 + (2.0 * k + 1.0) / n_strips
        weight_sum += 1.0 - xi * xi
    t0 = 0.0
    t1 = 0.0
    t2 = 0.0
    m0 = 0.0
    m1 = 0.0
    m2 = 0.0
    for k in range(n_strips):
        xi = -1.0 + (2.0 * k + 1.0) / n_strips
        x_pos = xi * a
        sx, sy = slip_at(x_pos, ball_pos, ball_vel, ball_omega, race_pos, race_vel,
                         race_spin_rad_s, half, radius_def, zk0, zk1, zk2, xk0, xk1, xk2,
                         yk0, yk1, yk2)
        u = math.sqrt(sx * sx + sy * sy)
        dq = load * (1.0 - xi * xi) / weight_sum
        coef = -traction_ratio(u, law, law_coefficients) * dq
        f0 = coef * (sx * xk0 + sy * yk0)
        f1 = coef * (sx * xk1 + sy * yk1)
        f2 = coef * (sx * xk2 + sy * yk2)
        t0 += f0
        t1 += f1
        t2 += f2
        # Lever arm from the ball centre to the strip's point on the deformed surface.
        phi = x_pos / radius_def
        c = radius_def * math.cos(phi) + half - radius_def
        s = radius_def * math.sin(phi)
        r0 = c * zk0 + s * xk0
        r1 = c * zk1 + s * xk1
        r2 = c * zk2 + s * xk2
        c0, c1, c2 = cross(r0, r1, r2, f0, f1, f2)
        m0 += c0
        m1 += c1
        m2 += c2
    force[0] += t0
    force[1] += t1
    force[2] += t2
    moment[0] = m0
    moment[1] = m1
    moment[2] = m2
    diag[9] = t0
    diag[10] = t1
    diag[11] = t2
    return True


@njit(cache=True)
def slip_at(x_pos, ball_pos, ball_vel, ball_omega, race_pos, race_vel, race_spin_rad_s, half,
            radius_def, zk0, zk1, zk2, xk0, xk1, xk2, yk0, yk1, yk2):
    """Slip velocity (ball minus race) at abscissa x_pos on the major axis [m/s].

    The point lies on the deformed contact surface, an arc of radius ``radius_def`` across the
    groove through the contact point. Returns its components along xk and yk.
    """
    phi = x_pos / radius_def
    c = radius_def * math.cos(phi) + half - radius_def
    s = radius_def * math.sin(phi)
    r0 = c * zk0 + s * xk0
    r1 = c * zk1 + s * xk1
    r2 = c * zk2 + s * xk2
    # Ball surface velocity at the point.
    w0, w1, w2 = cross(ball_omega[0], ball_omega[1], ball_omega[2], r0, r1, r2)
    vb0 = ball_vel[0] + w0
    vb1 = ball_vel[1] + w1
    vb2 = ball_vel[2] + w2
    # Race surface velocity: spin about the race's x axis through its centre.
    p0 = ball_pos[0] + r0 - race_pos[0]
    p1 = ball_pos[1] + r1 - race_pos[1]
    p2 = ball_pos[2] + r2 - race_pos[2]
    q0, q1, q2 = cross(race_spin_rad_s, 0.0, 0.0, p0, p1, p2)
    vr0 = race_vel[0] + q0
    vr1 = race_vel[1] + q1
    vr2 = race_vel[2] + q2
    d0 = vb0 - vr0
    d1 = vb1 - vr1
    d2 = vb2 - vr2
    return d0 * xk0 + d1 * xk1 + d2 * xk2, d0 * yk0 + d1 * yk1 + d2 * yk2


def empty_contact_outputs():
    """Allocate (force, moment, diag) buffers for :func:`race_contact`."""
    return np.zeros(3), np.zeros(3), np.zeros(CONTACT_DIAG_SIZE)
