"""Numba kernels of the dynamic model: rotations, Hertz ball-race contact and strip traction.

Everything here is ``@njit`` on float64 scalars and flat float64 arrays, allocation-free, so
that the right-hand side can call it thousands of times per simulated millisecond. The kernels
use numba's ``error_model="numpy"``: a division by zero gives inf/NaN (which the integrator
reports as a non-finite state) instead of raising, and spares a check on every division. The slow,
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
CONTACT_DIAG_SIZE = 28
DIAG_DEFECT_LEVER = 22  # 3: ball centre -> point touching a defect [m]
DIAG_DEFECT_NORMAL = 25  # 3: line of that contact force


# ---------------------------------------------------------------------------------------------
# Small vector helpers
# ---------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def cross(a0, a1, a2, b0, b1, b2):
    """Cross product of two 3-vectors given by components."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
def quat_derivative_inertial(q, wx, wy, wz, out):
    """dq/dt for an angular velocity given in the inertial frame: ½·(0, ω) ⊗ q."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    out[0] = 0.5 * (-wx * x - wy * y - wz * z)
    out[1] = 0.5 * (wx * w + wy * z - wz * y)
    out[2] = 0.5 * (-wx * z + wy * w + wz * x)
    out[3] = 0.5 * (wx * y - wy * x + wz * w)


@njit(cache=True, error_model="numpy")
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
@njit(cache=True, error_model="numpy")
def hertz_ellipse(load_n, ball_diameter_m, pitch_diameter_m, groove_factor, contact_angle_rad,
                  race, compliance_per_pa):
    """Semi-axes of a ball-race contact; see :func:`hertz_ellipse_cos`."""
    return hertz_ellipse_cos(load_n, ball_diameter_m, pitch_diameter_m, groove_factor,
                             math.cos(contact_angle_rad), race, compliance_per_pa)


@njit(cache=True, error_model="numpy")
def hertz_ellipse_cos(load_n, ball_diameter_m, pitch_diameter_m, groove_factor, cos_alpha,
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
    cos_alpha : float
        Cosine of the contact angle at that race [-].
    race : int
        RACE_INNER or RACE_OUTER.
    compliance_per_pa : float
        η = (1-ν1²)/E1 + (1-ν2²)/E2 [1/Pa].

    Returns
    -------
    a_m, b_m : float
    """
    d = ball_diameter_m
    gamma = d * cos_alpha / pitch_diameter_m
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
    # a = (2κ²E/π)^(1/3)·(3ηQ/(2Σρ))^(1/3), as one cube root (pow is a sizeable share of the
    # right-hand side: two per contact instead of three).
    a = (3.0 * kappa * kappa * e_int * compliance_per_pa * load_n / (math.pi * sum_rho)) ** (
        1.0 / 3.0)
    b = a / kappa  # b* = a*/κ
    return a, b


@njit(cache=True, error_model="numpy")
def cos_sin_small(x):
    """cos x and sin x by their Taylor series, for |x| <= 0.5 (error < 1e-15); else libm.

    The contact-ellipse angles on the deformed surface are below 0.3 rad, and four calls to
    libm per contact were a sizeable share of the right-hand side.
    """
    if abs(x) > 0.5:
        return math.cos(x), math.sin(x)
    x2 = x * x
    c = 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0 * (
        1.0 - x2 / 90.0 * (1.0 - x2 / 132.0 * (1.0 - x2 / 182.0))))))
    s = x * (1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0 * (
        1.0 - x2 / 110.0 * (1.0 - x2 / 156.0 * (1.0 - x2 / 210.0)))))))
    return c, s


# ---------------------------------------------------------------------------------------------
# Ball defect: a circular pit on one ball (seed paper Sect. 2.2, Eqs. 10-16)
# ---------------------------------------------------------------------------------------------
PIT_ACTIVE = 0
PIT_DIRECTION = 1  # 3: unit vector to the pit centre, ball-fixed frame
PIT_HALF_ANGLE = 4  # θ_d = arcsin(w_d/D) [rad]
PIT_RIM_POINTS = 5  # 0: exact maximum over the rim; N: the paper's N equally spaced rim points
PIT_SIZE = 6

# ---------------------------------------------------------------------------------------------
# Race spall: a material absence on the inner or outer raceway
# ---------------------------------------------------------------------------------------------
SPALL_RACE = 0  # RACE_INNER, RACE_OUTER, or -1 for none
SPALL_AZIMUTH = 1  # centre azimuth [rad]: fixed (outer), or at ring angle 0 (inner)
SPALL_HALF_ANGLE = 2  # circumferential half-length as an angle on the contact track [rad]
SPALL_HALF_WIDTH_ANGLE = 3  # transverse half-width as an angle about the curvature centre [rad]
SPALL_DEPTH = 4  # [m]
SPALL_NOMINAL_X = 5  # unit vector of the nominal contact direction (ball centre -> contact)
SPALL_NOMINAL_R = 6  # in the azimuthal plane: axial and radial components
SPALL_SIZE = 8


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
def _store_defect_contact(diag, l0, l1, l2, n0, n1, n2):
    diag[20] = 1.0
    diag[DIAG_DEFECT_LEVER] = l0
    diag[DIAG_DEFECT_LEVER + 1] = l1
    diag[DIAG_DEFECT_LEVER + 2] = l2
    diag[DIAG_DEFECT_NORMAL] = n0
    diag[DIAG_DEFECT_NORMAL + 1] = n1
    diag[DIAG_DEFECT_NORMAL + 2] = n2


@njit(cache=True, error_model="numpy")
def pit_rim_interference(u0, u1, u2, dist, half, groove_radius, ball_quat, pit):
    """Angle θ_b between contact normal and pit, and the rim interference of Eq. 16.

    With r_bc = dist·u the ball centre seen from the groove-curvature centre (u the unit vector
    from the ball centre towards the contact, inertial axes), a rim point p = b + (D/2)·n_p lies
    at |r_bc + (D/2)·n_p| from the curvature centre, so its interference with the groove is
    δ_bp = |r_bc + (D/2)·n_p| - f·D (Eq. 16). The rim is the circle of angular radius θ_d about
    the pit direction e; |r_bc + (D/2)·n_p|² = dist² + (D/2)² + 2·dist·(D/2)·(u·n_p), so the
    maximum over the rim is at the rim point nearest to u, on the great circle from e through u,
    at the angle θ_d - θ_b beyond u. With pit[PIT_RIM_POINTS] = N > 0 the maximum is instead
    taken over N equally spaced rim points, as in the paper (this converges to the exact
    maximum as 1/N²).

    Returns
    -------
    theta_b : float
        Angle between u and the pit direction [rad] (Eq. 13).
    delta : float
        Rim interference [m] (meaningful while θ_b < θ_d).
    n0, n1, n2 : float
        Unit vector from the ball centre to the governing rim point (inertial).
    w0, w1, w2 : float
        Unit groove normal at that rim point (from the curvature centre through it).
    """
    theta_d = pit[PIT_HALF_ANGLE]
    e0, e1, e2 = rotate_to_inertial(ball_quat, pit[PIT_DIRECTION], pit[PIT_DIRECTION + 1],
                                    pit[PIT_DIRECTION + 2])
    cos_b = u0 * e0 + u1 * e1 + u2 * e2
    cos_b = min(max(cos_b, -1.0), 1.0)
    theta_b = math.acos(cos_b)
    if theta_b >= theta_d:
        return theta_b, 0.0, u0, u1, u2, u0, u1, u2
    n_points = int(pit[PIT_RIM_POINTS])
    if n_points <= 0:
        # t: unit vector perpendicular to u in the plane (u, e), pointing away from e.
        t0 = u0 * cos_b - e0
        t1 = u1 * cos_b - e1
        t2 = u2 * cos_b - e2
        tn = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
        if tn < 1e-12:
            # Pit centred on the contact: every rim point is as close; take one across u.
            if abs(u0) < 0.9:
                t0, t1, t2 = cross(u0, u1, u2, 1.0, 0.0, 0.0)
            else:
                t0, t1, t2 = cross(u0, u1, u2, 0.0, 1.0, 0.0)
            tn = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
        t0 /= tn
        t1 /= tn
        t2 /= tn
        gap = theta_d - theta_b
        c = math.cos(gap)
        s = math.sin(gap)
        n0 = c * u0 + s * t0
        n1 = c * u1 + s * t1
        n2 = c * u2 + s * t2
    else:
        # Rim points e·cos θ_d + (f1·cos φ + f2·sin φ)·sin θ_d, with f1, f2 ⊥ e.
        if abs(e0) < 0.9:
            f10, f11, f12 = cross(e0, e1, e2, 1.0, 0.0, 0.0)
        else:
            f10, f11, f12 = cross(e0, e1, e2, 0.0, 1.0, 0.0)
        fn = math.sqrt(f10 * f10 + f11 * f11 + f12 * f12)
        f10 /= fn
        f11 /= fn
        f12 /= fn
        f20, f21, f22 = cross(e0, e1, e2, f10, f11, f12)
        ct = math.cos(theta_d)
        st = math.sin(theta_d)
        best = -2.0
        n0 = u0
        n1 = u1
        n2 = u2
        for k in range(n_points):
            phi = 2.0 * math.pi * k / n_points
            cp = math.cos(phi) * st
            sp = math.sin(phi) * st
            p0 = ct * e0 + cp * f10 + sp * f20
            p1 = ct * e1 + cp * f11 + sp * f21
            p2 = ct * e2 + cp * f12 + sp * f22
            dot = p0 * u0 + p1 * u1 + p2 * u2
            if dot > best:
                best = dot
                n0 = p0
                n1 = p1
                n2 = p2
    r0 = dist * u0 + half * n0
    r1 = dist * u1 + half * n1
    r2 = dist * u2 + half * n2
    rn = math.sqrt(r0 * r0 + r1 * r1 + r2 * r2)
    return theta_b, rn - groove_radius, n0, n1, n2, r0 / rn, r1 / rn, r2 / rn


@njit(cache=True, error_model="numpy")
def spall_current_azimuth(y, spall):
    """Azimuth of the spall centre now: an inner-race spall turns with the ring [rad]."""
    if spall[SPALL_RACE] == RACE_INNER:
        return spall[SPALL_AZIMUTH] + y[S_RING_ANGLE]
    return spall[SPALL_AZIMUTH]


@njit(cache=True, error_model="numpy")
def spall_interference(ball_pos, race_pos, groove_axial_m, groove_radius_m, groove_radius,
                       half, ux, ur, ery, erz, dist, spall, spall_azimuth):
    """Approach of a ball whose contact lies over a race spall, and where it pushes.

    The spall is a rectangular absence of material on the raceway, centred at azimuth
    ``spall_azimuth`` on the nominal contact track, ``2·half angle`` long (circumferentially)
    and ``2·half-width angle`` wide (across the groove, about the curvature centre), and
    ``depth`` deep. While the contact point (direction u from the ball centre) lies inside it,
    the intact surface is gone: the ball can touch the spall floor (approach δ_b - depth) or the
    spall's two circumferential edges, where the edge point e nearest the ball (at the
    contact's transverse position) overlaps the ball by D/2 - |e - b|. The largest of the three
    governs (the same rim-interference treatment as the ball pit): the ball drops in, unloads,
    and strikes the exit edge as it rolls out.

    Returns
    -------
    inside : bool
        The contact point lies over the spall.
    delta : float
        Governing approach [m].
    l0, l1, l2 : float
        Lever arm from the ball centre to the point of the ball that touches [m].
    n0, n1, n2 : float
        Unit vector of the force's line, from the touching point towards the ball side of the
        contact (the force on the ball is -Q·n).
    """
    u0x = spall[SPALL_NOMINAL_X]
    u0r = spall[SPALL_NOMINAL_R]
    # Ball azimuth (e_r = (0, -sin ψ, cos ψ)) and the contact's transverse angle χ from nominal.
    psi = math.atan2(-ery, erz)
    offset = (psi - spall_azimuth + math.pi) % (2.0 * math.pi) - math.pi
    chi = math.atan2(u0x * ur - u0r * ux, u0x * ux + u0r * ur)
    half_angle = spall[SPALL_HALF_ANGLE]
    half_width = spall[SPALL_HALF_WIDTH_ANGLE]
    delta_b = dist - (groove_radius - half)
    if abs(offset) >= half_angle or abs(chi) >= half_width:
        return False, delta_b, half * ux, half * ur * ery, half * ur * erz, ux, ur * ery, ur * erz
    # Floor: the intact approach less the depth, along the same line.
    best = delta_b - spall[SPALL_DEPTH]
    l0 = half * ux
    l1 = half * ur * ery
    l2 = half * ur * erz
    n0 = ux
    n1 = ur * ery
    n2 = ur * erz
    cos_c = math.cos(chi)
    sin_c = math.sin(chi)
    # Nominal direction rotated by χ in the azimuthal plane: (x, r) -> cos χ·u0 + sin χ·(-r, x).
    ex_dir = cos_c * u0x - sin_c * u0r
    er_dir = cos_c * u0r + sin_c * u0x
    for side in (-1.0, 1.0):
        psi_e = spall_azimuth + side * half_angle
        ey = -math.sin(psi_e)
        ez = math.cos(psi_e)
        # Edge point: curvature centre in the edge's azimuthal plane, then the groove surface.
        px = race_pos[0] + groove_axial_m + groove_radius * ex_dir
        pr = groove_radius_m + groove_radius * er_dir
        py = race_pos[1] + pr * ey
        pz = race_pos[2] + pr * ez
        d0 = px - ball_pos[0]
        d1 = py - ball_pos[1]
        d2 = pz - ball_pos[2]
        gap = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        overlap = half - gap
        if overlap > best:
            best = overlap
            n0 = d0 / gap
            n1 = d1 / gap
            n2 = d2 / gap
            l0 = half * n0
            l1 = half * n1
            l2 = half * n2
    return True, best, l0, l1, l2, n0, n1, n2


# ---------------------------------------------------------------------------------------------
# Traction law
# ---------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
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


@njit(cache=True, error_model="numpy")
def traction_ratio_sq(slip_speed_sq, law, coefficients):
    """:func:`traction_ratio` from the squared slip speed u² (skips the square root where the
    law does not need it)."""
    c0 = coefficients[0]
    c1 = coefficients[1]
    if law == TRACTION_NIU2017:
        if slip_speed_sq < c1 * c1:
            return c0 / c1
        return c0 / math.sqrt(slip_speed_sq)
    return c0 / math.sqrt(slip_speed_sq + c1 * c1)


# ---------------------------------------------------------------------------------------------
# Ball-race contact
# ---------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def race_contact(ball_pos, ball_vel, ball_omega, race_pos, race_vel, race_spin_rad_s,
                 groove_axial_m, groove_radius_m, groove_factor, ball_diameter_m,
                 pitch_diameter_m, race, stiffness, damping_ratio, compliance_per_pa,
                 strip_nodes, strip_weights, law, law_coefficients, diagnostics, force, moment,
                 diag, ball_quat, pit, spall, spall_azimuth):
    """Normal and traction forces of one ball on one race groove.

    The race is a body whose axis stays along x (no tilt), centred at ``race_pos`` and turning
    at ``race_spin_rad_s`` about x. Its groove-curvature centre lies, in the azimuthal plane of
    the ball, at axial offset ``groove_axial_m`` and radius ``groove_radius_m`` (seed paper
    Eqs. 2-4). The approach is δ = |r_b - c| - (f - ½)·D, the normal load
    Q = K·δ^1.5·(1 + λ·dδ/dt) (Hunt-Crossley form, only while δ > 0 and never pulling), and
    the traction is integrated over strips along the major axis of the Hertz ellipse. Strip k
    sits at x = ξ_k·a and carries the share w_k·Q of the load, where the ξ_k and w_k are a
    quadrature of the Hertz load profile (3Q/4a)·(1 - x²/a²) (Gauss-Legendre nodes, weights
    times 1 - ξ², normalised to sum 1; see :func:`simcore.model.strip_quadrature`). The strip's
    point lies on the deformed contact surface (radius R = 2fD/(2f + 1) across the groove), and
    its slip is the ball's surface velocity minus the race's there.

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
    strip_nodes, strip_weights : ndarray (n,)
        Strip abscissae ξ_k in (-1, 1), ascending, and their load shares (sum 1); n = 0
        switches traction off.
    law : int
        Traction law code (see :func:`traction_ratio`).
    law_coefficients : ndarray
        Its coefficients.
    diagnostics : bool
        Fill all of ``diag``; when False (inside the right-hand side) only δ, Q, a and b are
        written; the contact angle, p_max, contact point, A1/Ok/A2 slips and rolling centres
        are skipped to save time.
    force, moment : ndarray (3,)
        Output: force on the ball [N] and moment on the ball about its centre [N·m]. The race
        receives -force at the contact, i.e. its moment follows from ``diag``.
    ball_quat : ndarray (4,)
        The ball's attitude (body -> inertial), used when it carries a pit.
    pit : ndarray (PIT_SIZE,)
        Ball defect (seed paper Sect. 2.2): pit[PIT_ACTIVE] = 1 if this ball carries a pit,
        pit[PIT_DIRECTION:+3] the unit vector from the ball centre to the pit centre in the
        ball-fixed frame, pit[PIT_HALF_ANGLE] = θ_d = arcsin(w_d/D) (Eq. 11). When the angle
        θ_b between the contact normal and the pit direction (Eqs. 12-13) is below θ_d, the
        race meets the pit's rim instead of the ball surface: the approach becomes the rim
        interference of Eq. 16, maximised over the rim (see :func:`pit_rim_interference`), the
        normal force acts at that rim point along the groove normal there, and the traction is
        integrated as usual with the reduced load.
    spall : ndarray (SPALL_SIZE,)
        Race spall; active when spall[SPALL_RACE] equals ``race`` (see
        :func:`spall_interference`).
    spall_azimuth : float
        Current azimuth of the spall centre [rad] (it turns with an inner ring).
    diag : ndarray (CONTACT_DIAG_SIZE,)
        Output: [0] δ [m], [1] Q [N], [2] contact angle [rad], [3] a [m], [4] b [m],
        [5] p_max [Pa], [6:9] contact point [m], [9:12] traction force on the ball [N],
        [12:15] v_x and [15:18] v_y (ball minus race) at A1 (x_k = +a), Ok (0) and A2 (-a)
        [m/s] (A1 at +a reproduces the orientation of the paper's Tables 3 and 5); [18] rolling
        centres, counted as the paper does from the signs of v_y at A1, Ok and A2; [19] θ_b of
        the pit for this race [rad] (only with a pit; π otherwise); [20] 1 while the pit is
        under the contact (θ_b < θ_d) or the contact lies over a spall, else 0; [21] the
        approach the intact surfaces would have [m]; [22:25], [25:28] the lever and line of a
        defect contact (valid while [20] = 1). Entries 6-18 are written in diagnostics mode only.

    Returns
    -------
    bool
        True when the ball touches the race.
    """
    for i in range(3):
        force[i] = 0.0
        moment[i] = 0.0
    # Zero only what every call writes or reads; the rest is written in diagnostics mode only
    # (zeroing all of diag on every call cost 15% of the right-hand side).
    for i in range(6):
        diag[i] = 0.0
    if diagnostics:
        for i in range(6, DIAG_DEFECT_LEVER):
            diag[i] = 0.0
    diag[20] = 0.0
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
    diag[19] = math.pi
    diag[21] = delta
    # A defect under the contact changes the approach and the line of the normal force; its
    # point of application (lever from the ball centre) and line go to diag, so that the
    # healthy path keeps few live values.
    if spall[SPALL_RACE] == race:
        inside, spall_delta, l0, l1, l2, n0, n1, n2 = spall_interference(
            ball_pos, race_pos, groove_axial_m, groove_radius_m,
            groove_factor * ball_diameter_m, half, vx / dist, vr / dist, ery, erz, dist, spall,
            spall_azimuth)
        if inside:
            _store_defect_contact(diag, l0, l1, l2, n0, n1, n2)
            delta = spall_delta
    if delta <= 0.0:
        return False
    # Unit vector from the ball centre towards the contact point (zk), in the azimuthal plane.
    ux = vx / dist
    ur = vr / dist
    zk0 = ux
    zk1 = ur * ery
    zk2 = ur * erz
    if pit[PIT_ACTIVE] > 0.0:
        theta_b, rim_delta, n0, n1, n2, w0, w1, w2 = pit_rim_interference(
            zk0, zk1, zk2, dist, half, groove_factor * ball_diameter_m, ball_quat, pit)
        diag[19] = theta_b
        if theta_b < pit[PIT_HALF_ANGLE]:
            _store_defect_contact(diag, half * n0, half * n1, half * n2, w0, w1, w2)
            delta = rim_delta
            if delta <= 0.0:
                return False  # the pit unloads this contact
    # Rolling direction yk = e_t = e_x × e_r, and major axis xk = yk × zk.
    yk0 = 0.0
    yk1 = -erz
    yk2 = ery
    xk0, xk1, xk2 = cross(yk0, yk1, yk2, zk0, zk1, zk2)
    # Approach rate: relative velocity of ball and race centres along zk (groove translates).
    rel_v0 = ball_vel[0] - race_vel[0]
    rel_v1 = ball_vel[1] - race_vel[1]
    rel_v2 = ball_vel[2] - race_vel[2]
    # The curvature centre also moves with the ball's azimuth, but only tangentially to zk.
    defect = diag[20] > 0.0
    if defect:
        nx = diag[DIAG_DEFECT_NORMAL]
        ny = diag[DIAG_DEFECT_NORMAL + 1]
        nz = diag[DIAG_DEFECT_NORMAL + 2]
    else:
        nx = zk0
        ny = zk1
        nz = zk2
    delta_rate = rel_v0 * nx + rel_v1 * ny + rel_v2 * nz
    q_elastic = stiffness * delta * math.sqrt(delta)
    load = q_elastic * (1.0 + damping_ratio * delta_rate)
    if load < 0.0:
        load = 0.0
    # Normal force on the ball pushes it away from the contact point; off the ball centre's
    # line only at a defect (pit rim or spall edge).
    force[0] = -load * nx
    force[1] = -load * ny
    force[2] = -load * nz
    if defect:
        m0, m1, m2 = cross(diag[DIAG_DEFECT_LEVER], diag[DIAG_DEFECT_LEVER + 1],
                           diag[DIAG_DEFECT_LEVER + 2], force[0], force[1], force[2])
        moment[0] += m0
        moment[1] += m1
        moment[2] += m2
    # cos α = ±u_r (the radial component of zk): no trigonometry needed.
    a, b = hertz_ellipse_cos(load, ball_diameter_m, pitch_diameter_m, groove_factor, abs(ur),
                             race, compliance_per_pa)
    diag[0] = delta
    diag[1] = load
    diag[3] = a
    diag[4] = b
    if diagnostics:
        diag[2] = math.atan2(ux, ur) if race == RACE_OUTER else math.atan2(-ux, -ur)
        if a > 0.0 and b > 0.0:
            diag[5] = 3.0 * load / (2.0 * math.pi * a * b)
        diag[6] = ball_pos[0] + half * zk0
        diag[7] = ball_pos[1] + half * zk1
        diag[8] = ball_pos[2] + half * zk2
    # Slip is affine in the lever arm r from the ball centre: slip(r) = s0 + ω_rel × r, with
    # s0 the slip of a point at the ball centre and ω_rel = ω_ball - ω_race. With
    # r = c·zk + s·xk (a point of the deformed surface) its contact-frame components are
    #   v_x = S_x + c·W_y,   v_y = S_y - c·W_x + s·W_z,
    # where S = s0 and W = ω_rel in contact axes (xk, yk, zk right-handed).
    g0, g1, g2 = cross(race_spin_rad_s, 0.0, 0.0, dx, dy, dz)
    s0 = ball_vel[0] - race_vel[0] - g0
    s1 = ball_vel[1] - race_vel[1] - g1
    s2 = ball_vel[2] - race_vel[2] - g2
    big_sx = s0 * xk0 + s1 * xk1 + s2 * xk2
    big_sy = s0 * yk0 + s1 * yk1 + s2 * yk2
    w0 = ball_omega[0] - race_spin_rad_s
    w1 = ball_omega[1]
    w2 = ball_omega[2]
    big_wx = w0 * xk0 + w1 * xk1 + w2 * xk2
    big_wy = w0 * yk0 + w1 * yk1 + w2 * yk2
    big_wz = w0 * zk0 + w1 * zk1 + w2 * zk2
    radius_def = 2.0 * groove_factor * ball_diameter_m / (2.0 * groove_factor + 1.0)
    if diagnostics:
        # Slip at the ends and centre of the major axis (the paper's A1, Ok, A2).
        cos_end, sin_end = cos_sin_small(a / radius_def)
        c_end = radius_def * cos_end + half - radius_def
        s_end = radius_def * sin_end
        diag[12] = big_sx + c_end * big_wy
        diag[13] = big_sx + half * big_wy
        diag[14] = diag[12]
        diag[15] = big_sy - c_end * big_wx + s_end * big_wz
        diag[16] = big_sy - half * big_wx
        diag[17] = big_sy - c_end * big_wx - s_end * big_wz
        diag[18] = (1.0 if diag[15] * diag[16] < 0.0 else 0.0) + (
            1.0 if diag[16] * diag[17] < 0.0 else 0.0)
    n_strips = strip_nodes.shape[0]
    if n_strips == 0 or load == 0.0:
        return True
    fx = 0.0
    fy = 0.0
    mx = 0.0
    my = 0.0
    mz = 0.0
    phi_scale = a / radius_def
    for k in range(n_strips):
        cos_k, sin_k = cos_sin_small(strip_nodes[k] * phi_scale)
        c = radius_def * cos_k + half - radius_def
        s = radius_def * sin_k
        sx = big_sx + c * big_wy
        sy = big_sy - c * big_wx + s * big_wz
        coef = -traction_ratio_sq(sx * sx + sy * sy, law, law_coefficients) * (
            load * strip_weights[k])
        # Force coef·(sx·xk + sy·yk) at r = c·zk + s·xk; its moment in contact axes.
        fx += coef * sx
        fy += coef * sy
        mx -= coef * c * sy
        my += coef * c * sx
        mz += coef * s * sy
    t0 = fx * xk0 + fy * yk0
    t1 = fx * xk1 + fy * yk1
    t2 = fx * xk2 + fy * yk2
    force[0] += t0
    force[1] += t1
    force[2] += t2
    moment[0] += mx * xk0 + my * yk0 + mz * zk0
    moment[1] += mx * xk1 + my * yk1 + mz * zk1
    moment[2] += mx * xk2 + my * yk2 + mz * zk2
    diag[9] = t0
    diag[10] = t1
    diag[11] = t2
    return True


def empty_contact_outputs():
    """Allocate (force, moment, diag) buffers for :func:`race_contact`."""
    return np.zeros(3), np.zeros(3), np.zeros(CONTACT_DIAG_SIZE)


# ---------------------------------------------------------------------------------------------
# Layout of the state vector y (flat float64)
# ---------------------------------------------------------------------------------------------
S_RING_POS = 0  # inner ring centre x, y, z [m]
S_RING_VEL = 3  # its velocity [m/s]
S_HOUSING_POS = 6  # housing (outer ring) y, z [m]
S_HOUSING_VEL = 8  # its velocity [m/s]
S_CAGE_POS = 10  # cage centre [m]
S_CAGE_VEL = 13  # [m/s]
S_CAGE_QUAT = 16  # cage attitude, body -> inertial (w, x, y, z)
S_CAGE_OMEGA = 20  # cage angular velocity in cage axes [rad/s]
S_RING_ANGLE = 23  # inner-ring rotation angle [rad] (prescribed speed)
S_FILTER = 24  # anti-alias filter states: N_CHANNELS × FILTER_ORDER
N_CHANNELS = 6  # housing y, z displacement, velocity, acceleration
FILTER_ORDER = 12  # Butterworth order of the anti-alias filter (6 second-order sections)
S_BALLS = S_FILTER + N_CHANNELS * FILTER_ORDER
BALL_STRIDE = 13  # per ball: position 3, velocity 3, quaternion 4, angular velocity 3 (inertial)
B_POS = 0
B_VEL = 3
B_QUAT = 6
B_OMEGA = 10


def state_size(balls: int) -> int:
    """Length of the state vector for a bearing with ``balls`` balls."""
    return S_BALLS + BALL_STRIDE * balls


# ---------------------------------------------------------------------------------------------
# Layout of the parameter vector p (flat float64). Names are documented in simcore.model.
# ---------------------------------------------------------------------------------------------
P_BALLS = 0
P_BALL_DIAMETER = 1
P_PITCH_DIAMETER = 2
P_INNER_GROOVE_FACTOR = 3
P_OUTER_GROOVE_FACTOR = 4
P_BALL_MASS = 5
P_BALL_INERTIA = 6
P_INNER_GROOVE_AXIAL = 7
P_INNER_GROOVE_RADIUS = 8
P_OUTER_GROOVE_AXIAL = 9
P_OUTER_GROOVE_RADIUS = 10
P_INNER_STIFFNESS = 11
P_OUTER_STIFFNESS = 12
P_INNER_COMPLIANCE = 13
P_OUTER_COMPLIANCE = 14
P_RACE_DAMPING = 15  # Hunt-Crossley coefficient [s/m]
P_STRIPS = 16
P_TRACTION_LAW = 17
P_TRACTION_C0 = 18
P_TRACTION_C1 = 19
P_SHAFT_SPEED = 20  # [rad/s]
P_AXIAL_LOAD = 21  # along +x on the inner ring [N]
P_RADIAL_LOAD = 22  # towards azimuth 180° (-z) on the inner ring [N]
P_RING_MASS = 23
P_HOUSING_MASS = 24
P_HOUSING_STIFFNESS = 25
P_HOUSING_DAMPING = 26
P_CAGE_MASS = 27
P_CAGE_INERTIA_AXIAL = 28
P_CAGE_INERTIA_DIAMETRAL = 29
P_POCKET_CLEARANCE = 30  # diametral [m]
P_POCKET_STIFFNESS = 31
P_POCKET_DAMPING = 32  # Hunt-Crossley [s/m]
P_POCKET_FRICTION = 33
P_FRICTION_REG_SPEED = 34  # regularisation speed of the Coulomb contacts [m/s]
P_GUIDE = 35  # GUIDE_NONE (ball-riding), GUIDE_OUTER, GUIDE_INNER
P_GUIDE_CLEARANCE = 36  # diametral [m]
P_GUIDE_STIFFNESS = 37  # linear [N/m]
P_GUIDE_DAMPING = 38  # [N·s/m]
P_GUIDE_FRICTION = 39
P_GUIDE_RADIUS = 40  # cage radius at the guiding land [m]
P_FILTER_OMEGA = 41  # anti-alias cut-off [rad/s]
P_FILTER_ZETA = 42  # FILTER_ORDER/2 damping ratios of the Butterworth sections (42..47)
P_POCKET_SHAPE = 48  # POCKET_CYLINDRICAL (ring-guided cages) or POCKET_SPHERICAL (ball-riding)
P_POCKET_RADIUS = 49  # radius of the pocket centres in the cage [m]
P_PIT_BALL = 50  # index of the ball carrying a pit, -1 for none
P_PIT = 51  # PIT_SIZE entries: the pit (see PIT_*)
P_NO_PIT = 57  # PIT_SIZE zeros: what the other balls see
P_SPALL = 63  # SPALL_SIZE entries: a race spall (see SPALL_*)
P_POCKET_AZIMUTH = 71  # z pocket azimuths in the cage frame [rad], then their z cosines, z sines
N_SCALAR_PARAMS = P_POCKET_AZIMUTH
# After the 3·z pocket entries: the strip abscissae (n = p[P_STRIPS]), then their load shares.

GUIDE_NONE = 0
GUIDE_OUTER = 1
GUIDE_INNER = 2

POCKET_CYLINDRICAL = 0
POCKET_SPHERICAL = 1

# Work-array layout (scratch shared by rhs and observe).
W_FORCE = 0  # 3: force from the last contact call
W_MOMENT = 3  # 3: moment on the ball from it
W_POCKET_MOMENT = 6  # 3: moment on the cage from a pocket contact
W_DIAG_INNER = 9  # CONTACT_DIAG_SIZE: diagnostics of the last inner contact
W_DIAG_OUTER = W_DIAG_INNER + CONTACT_DIAG_SIZE  # and of the last outer contact
W_CAGE_R = W_DIAG_OUTER + CONTACT_DIAG_SIZE  # 9: cage rotation matrix (row-major)
W_HOUSING_POS = W_CAGE_R + 9  # 3: outer-ring centre (0, y_h, z_h)
W_HOUSING_VEL = W_HOUSING_POS + 3  # 3
W_CAGE_QUAT_UNIT = W_HOUSING_VEL + 3  # 4: normalised cage quaternion
W_CAGE_OMEGA = W_CAGE_QUAT_UNIT + 4  # 3: cage angular velocity, inertial axes
W_HOUSING_ACCEL = W_CAGE_OMEGA + 3  # 2: housing acceleration (y, z) of the last rhs call
# Defect-contact event log, written by bearing_post_step at every accepted step.
W_EVENT_COUNT = W_HOUSING_ACCEL + 2  # events logged
W_EVENT_OVERFLOW = W_EVENT_COUNT + 1  # events lost because the log was full
W_EVENT_CAPACITY = W_EVENT_OVERFLOW + 1  # room in the log [events]
W_EVENT_OPEN = W_EVENT_CAPACITY + 1  # 2 × (active flag, entry time, peak load, peak time)
W_EVENTS = W_EVENT_OPEN + 8  # the log: EVENT_SIZE per event
WORK_SIZE = W_EVENTS  # with no room for events
EVENT_ENTRY = 0  # time the defect came under the contact [s]
EVENT_EXIT = 1  # time it left [s]
EVENT_RACE = 2  # RACE_INNER or RACE_OUTER
EVENT_PEAK_LOAD = 3  # largest contact load while under the defect [N]
EVENT_PEAK_TIME = 4  # [s]
EVENT_SIZE = 5


def work_size(event_capacity: int = 0) -> int:
    """Length of the work array with room for ``event_capacity`` logged defect contacts."""
    return W_EVENTS + EVENT_SIZE * event_capacity


def param_size(balls: int, strips: int) -> int:
    """Length of the parameter vector for ``balls`` balls and ``strips`` traction strips."""
    return N_SCALAR_PARAMS + 3 * balls + 2 * strips


# ---------------------------------------------------------------------------------------------
# Cage contacts
# ---------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def pocket_contact(ball_pos, ball_vel, ball_omega, cage_pos, cage_vel, cage_omega, cage_r,
                   pocket_cos, pocket_sin, half_diameter, clearance, stiffness, damping, friction,
                   reg_speed, spherical, pocket_radius, force, moment_ball, moment_cage):
    """Ball against its cage pocket: a cylinder along the pocket's radial direction, or a
    sphere.

    A cylindrical pocket (machined, ring-guided cages) holds the ball circumferentially and
    axially but lets the cage slide radially; a spherical pocket (pressed-steel, ball-riding
    cages) also centres the cage on the balls. The ball touches the wall when its centre is more
    than half the diametral clearance from the pocket axis (cylinder) or centre (sphere).
    Normal load K·δ^1.5·(1 + damping·dδ/dt) through the ball centre;
    regularised Coulomb friction μ·Q·v_t/sqrt(v_t² + v_reg²) at the contact point.

    Parameters
    ----------
    ball_pos, ball_vel, ball_omega : ndarray (3,)
        Ball centre [m], velocity [m/s], angular velocity (inertial) [rad/s].
    cage_pos, cage_vel, cage_omega : ndarray (3,)
        Cage centre [m], velocity [m/s], angular velocity (inertial) [rad/s].
    cage_r : ndarray (3, 3)
        Cage rotation matrix, body -> inertial.
    pocket_cos, pocket_sin : float
        Cosine and sine of the pocket's azimuth in the cage frame [-].
    spherical : bool
        Spherical pocket (else cylindrical).
    pocket_radius : float
        Radius of the pocket centre from the cage centre [m] (spherical pockets only).
    half_diameter, clearance : float
        D/2 and the pocket's diametral clearance [m].
    stiffness, damping, friction, reg_speed : float
        K [N/m^1.5], Hunt-Crossley coefficient [s/m], μ [-], v_reg [m/s].
    force, moment_ball, moment_cage : ndarray (3,)
        Output: force on the ball [N]; moments on the ball about its centre and on the cage
        about its centre [N·m] (the cage receives -force).

    Returns
    -------
    float
        Normal load [N] (0 without contact).
    """
    for i in range(3):
        force[i] = 0.0
        moment_ball[i] = 0.0
        moment_cage[i] = 0.0
    # Ball centre in cage axes, relative to the pocket centre on the pitch circle.
    rx = ball_pos[0] - cage_pos[0]
    ry = ball_pos[1] - cage_pos[1]
    rz = ball_pos[2] - cage_pos[2]
    bx = cage_r[0, 0] * rx + cage_r[1, 0] * ry + cage_r[2, 0] * rz
    by = cage_r[0, 1] * rx + cage_r[1, 1] * ry + cage_r[2, 1] * rz
    bz = cage_r[0, 2] * rx + cage_r[1, 2] * ry + cage_r[2, 2] * rz
    ay = -pocket_sin
    az = pocket_cos
    along = by * ay + bz * az
    if spherical:
        along = pocket_radius  # distance from the pocket centre, not from its axis
    px = bx
    py = by - along * ay
    pz = bz - along * az
    dist = math.sqrt(px * px + py * py + pz * pz)
    delta = dist - 0.5 * clearance
    if delta <= 0.0:
        return 0.0
    # Outward normal (pocket axis -> ball centre), inertial frame.
    nbx = px / dist
    nby = py / dist
    nbz = pz / dist
    n0 = cage_r[0, 0] * nbx + cage_r[0, 1] * nby + cage_r[0, 2] * nbz
    n1 = cage_r[1, 0] * nbx + cage_r[1, 1] * nby + cage_r[1, 2] * nbz
    n2 = cage_r[2, 0] * nbx + cage_r[2, 1] * nby + cage_r[2, 2] * nbz
    # Pocket-wall velocity at the ball centre (cage rigid motion).
    w0, w1, w2 = cross(cage_omega[0], cage_omega[1], cage_omega[2], rx, ry, rz)
    rel0 = ball_vel[0] - cage_vel[0] - w0
    rel1 = ball_vel[1] - cage_vel[1] - w1
    rel2 = ball_vel[2] - cage_vel[2] - w2
    rate = rel0 * n0 + rel1 * n1 + rel2 * n2
    load = stiffness * delta**1.5 * (1.0 + damping * rate)
    if load < 0.0:
        load = 0.0
    f0 = -load * n0
    f1 = -load * n1
    f2 = -load * n2
    # The normal force acts along a line through the ball centre: the cage's moment uses it.
    c0, c1, c2 = cross(rx, ry, rz, -f0, -f1, -f2)
    moment_cage[0] = c0
    moment_cage[1] = c1
    moment_cage[2] = c2
    if friction > 0.0:
        # Contact point on the ball surface, and the sliding velocity there.
        l0 = half_diameter * n0
        l1 = half_diameter * n1
        l2 = half_diameter * n2
        s0, s1, s2 = cross(ball_omega[0], ball_omega[1], ball_omega[2], l0, l1, l2)
        k0, k1, k2 = cross(cage_omega[0], cage_omega[1], cage_omega[2], rx + l0, ry + l1,
                           rz + l2)
        v0 = ball_vel[0] + s0 - cage_vel[0] - k0
        v1 = ball_vel[1] + s1 - cage_vel[1] - k1
        v2 = ball_vel[2] + s2 - cage_vel[2] - k2
        vn = v0 * n0 + v1 * n1 + v2 * n2
        v0 -= vn * n0
        v1 -= vn * n1
        v2 -= vn * n2
        scale = -friction * load / math.sqrt(v0 * v0 + v1 * v1 + v2 * v2 + reg_speed * reg_speed)
        g0 = scale * v0
        g1 = scale * v1
        g2 = scale * v2
        f0 += g0
        f1 += g1
        f2 += g2
        m0, m1, m2 = cross(l0, l1, l2, g0, g1, g2)
        moment_ball[0] = m0
        moment_ball[1] = m1
        moment_ball[2] = m2
        e0, e1, e2 = cross(rx + l0, ry + l1, rz + l2, -g0, -g1, -g2)
        moment_cage[0] += e0
        moment_cage[1] += e1
        moment_cage[2] += e2
    force[0] = f0
    force[1] = f1
    force[2] = f2
    return load


@njit(cache=True, error_model="numpy")
def guide_contact(cage_pos, cage_vel, cage_omega, land_pos, land_vel, land_spin,
                  guide_radius, clearance, stiffness, damping, friction, reg_speed, outer,
                  force, moment):
    """Cage against its guiding land (a rigid cylinder, axis x), linear spring and friction.

    Contact when the cage centre is more than half the diametral clearance off the land's
    axis; the contact point is on the cage rim at ``guide_radius`` (on the side of the offset
    for an outer land, opposite it for an inner land).

    Returns
    -------
    float
        Normal load [N]; ``force`` and ``moment`` receive the force on the cage [N] and its
        moment about the cage centre [N·m]; the land receives -force.
    """
    for i in range(3):
        force[i] = 0.0
        moment[i] = 0.0
    ey = cage_pos[1] - land_pos[1]
    ez = cage_pos[2] - land_pos[2]
    offset = math.sqrt(ey * ey + ez * ez)
    delta = offset - 0.5 * clearance
    if delta <= 0.0:
        return 0.0
    uy = ey / offset
    uz = ez / offset
    rate = (cage_vel[1] - land_vel[1]) * uy + (cage_vel[2] - land_vel[2]) * uz
    load = stiffness * delta + damping * rate
    if load < 0.0:
        load = 0.0
    side = 1.0 if outer else -1.0
    ly = side * guide_radius * uy
    lz = side * guide_radius * uz
    force[1] = -load * uy
    force[2] = -load * uz
    if friction > 0.0:
        c0, c1, c2 = cross(cage_omega[0], cage_omega[1], cage_omega[2], 0.0, ly, lz)
        # Land surface velocity at the contact point (an inner land turns with its ring).
        px = cage_pos[0] - land_pos[0]
        py = cage_pos[1] + ly - land_pos[1]
        pz = cage_pos[2] + lz - land_pos[2]
        q0, q1, q2 = cross(land_spin, 0.0, 0.0, px, py, pz)
        v0 = cage_vel[0] + c0 - land_vel[0] - q0
        v1 = cage_vel[1] + c1 - land_vel[1] - q1
        v2 = cage_vel[2] + c2 - land_vel[2] - q2
        vn = v1 * uy + v2 * uz
        v1 -= vn * uy
        v2 -= vn * uz
        scale = -friction * load / math.sqrt(v0 * v0 + v1 * v1 + v2 * v2 + reg_speed * reg_speed)
        force[0] += scale * v0
        force[1] += scale * v1
        force[2] += scale * v2
        m0, m1, m2 = cross(0.0, ly, lz, scale * v0, scale * v1, scale * v2)
        moment[0] = m0
        moment[1] = m1
        moment[2] = m2
    return load


# ---------------------------------------------------------------------------------------------
# Shared pieces of the right-hand side, the observer and the post-step hook
# ---------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def housing_state(y, work):
    """Outer-ring centre (0, y_h, z_h) and its velocity, as views into the work array."""
    housing_pos = work[W_HOUSING_POS:W_HOUSING_POS + 3]
    housing_vel = work[W_HOUSING_VEL:W_HOUSING_VEL + 3]
    housing_pos[0] = 0.0
    housing_pos[1] = y[S_HOUSING_POS]
    housing_pos[2] = y[S_HOUSING_POS + 1]
    housing_vel[0] = 0.0
    housing_vel[1] = y[S_HOUSING_VEL]
    housing_vel[2] = y[S_HOUSING_VEL + 1]
    return housing_pos, housing_vel


@njit(cache=True, error_model="numpy")
def cage_rotation(y, work):
    """The cage's rotation matrix (body -> inertial) from its quaternion, normalised first
    (within a step the state's quaternion drifts off unit), as a view into the work array."""
    cage_q = y[S_CAGE_QUAT:S_CAGE_QUAT + 4]
    cage_r = work[W_CAGE_R:W_CAGE_R + 9].reshape((3, 3))
    q_unit = work[W_CAGE_QUAT_UNIT:W_CAGE_QUAT_UNIT + 4]
    qn = math.sqrt(cage_q[0] ** 2 + cage_q[1] ** 2 + cage_q[2] ** 2 + cage_q[3] ** 2)
    for i in range(4):
        q_unit[i] = cage_q[i] / qn
    quat_to_matrix(q_unit, cage_r)
    return cage_r


@njit(cache=True, error_model="numpy")
def strip_rule(p):
    """The traction strips' abscissae and load shares stored in the parameter vector."""
    z = int(p[P_BALLS])
    n_strips = int(p[P_STRIPS])
    base = N_SCALAR_PARAMS + 3 * z
    return p[base:base + n_strips], p[base + n_strips:base + 2 * n_strips]


@njit(cache=True, error_model="numpy")
def ball_pit(p, j):
    """The pit parameters ball j sees: the pit if it carries it, else inactive zeros."""
    if j == int(p[P_PIT_BALL]):
        return p[P_PIT:P_PIT + PIT_SIZE]
    return p[P_NO_PIT:P_NO_PIT + PIT_SIZE]


@njit(cache=True, error_model="numpy")
def ball_race_contact(p, y, j, race, race_pos, race_vel, nodes, weights, diagnostics, force,
                      moment, diag, spall, spall_azimuth):
    """:func:`race_contact` of ball j with the inner or outer race, arguments from p and y."""
    o = S_BALLS + BALL_STRIDE * j
    law_c = p[P_TRACTION_C0:P_TRACTION_C0 + 2]
    if race == RACE_INNER:
        return race_contact(y[o + B_POS:o + B_POS + 3], y[o + B_VEL:o + B_VEL + 3],
                            y[o + B_OMEGA:o + B_OMEGA + 3], race_pos, race_vel,
                            p[P_SHAFT_SPEED], p[P_INNER_GROOVE_AXIAL], p[P_INNER_GROOVE_RADIUS],
                            p[P_INNER_GROOVE_FACTOR], p[P_BALL_DIAMETER], p[P_PITCH_DIAMETER],
                            RACE_INNER, p[P_INNER_STIFFNESS], p[P_RACE_DAMPING],
                            p[P_INNER_COMPLIANCE], nodes, weights, int(p[P_TRACTION_LAW]),
                            law_c, diagnostics, force, moment, diag,
                            y[o + B_QUAT:o + B_QUAT + 4], ball_pit(p, j), spall, spall_azimuth)
    return race_contact(y[o + B_POS:o + B_POS + 3], y[o + B_VEL:o + B_VEL + 3],
                        y[o + B_OMEGA:o + B_OMEGA + 3], race_pos, race_vel, 0.0,
                        p[P_OUTER_GROOVE_AXIAL], p[P_OUTER_GROOVE_RADIUS],
                        p[P_OUTER_GROOVE_FACTOR], p[P_BALL_DIAMETER], p[P_PITCH_DIAMETER],
                        RACE_OUTER, p[P_OUTER_STIFFNESS], p[P_RACE_DAMPING],
                        p[P_OUTER_COMPLIANCE], nodes, weights, int(p[P_TRACTION_LAW]), law_c,
                        diagnostics, force, moment, diag, y[o + B_QUAT:o + B_QUAT + 4],
                        ball_pit(p, j), spall, spall_azimuth)


# ---------------------------------------------------------------------------------------------
# Right-hand side of the bearing model
# ---------------------------------------------------------------------------------------------
@njit(cache=True, error_model="numpy")
def bearing_rhs(t, y, p, work, dydt):
    """dy/dt of the whole bearing: balls (6 DOF each), cage (6 DOF), inner ring, housing.

    Newton's and Euler's equations for every body; ball angular momentum in inertial axes
    (isotropic inertia), the cage's in its body axes. Centrifugal and gyroscopic effects are
    not added: they arise from these equations. The inner ring turns at the prescribed speed
    and translates under the applied loads; the outer ring moves with the 2-DOF housing
    (paper Eq. 17). The housing's displacement, velocity and acceleration drive the analog
    anti-alias filter states. See the S_*, P_*, W_* layout constants.
    """
    z = int(p[P_BALLS])
    half = 0.5 * p[P_BALL_DIAMETER]
    m_ball = p[P_BALL_MASS]
    j_ball = p[P_BALL_INERTIA]
    omega_i = p[P_SHAFT_SPEED]
    nodes, weights = strip_rule(p)
    law = int(p[P_TRACTION_LAW])
    law_c = p[P_TRACTION_C0:P_TRACTION_C0 + 2]
    for i in range(dydt.shape[0]):
        dydt[i] = 0.0

    ring_pos = y[S_RING_POS:S_RING_POS + 3]
    ring_vel = y[S_RING_VEL:S_RING_VEL + 3]
    housing_pos, housing_vel = housing_state(y, work)
    cage_pos = y[S_CAGE_POS:S_CAGE_POS + 3]
    cage_vel = y[S_CAGE_VEL:S_CAGE_VEL + 3]
    cage_q = y[S_CAGE_QUAT:S_CAGE_QUAT + 4]
    cage_wb = y[S_CAGE_OMEGA:S_CAGE_OMEGA + 3]
    cage_r = cage_rotation(y, work)
    cage_w = work[W_CAGE_OMEGA:W_CAGE_OMEGA + 3]
    for i in range(3):
        cage_w[i] = (cage_r[i, 0] * cage_wb[0] + cage_r[i, 1] * cage_wb[1]
                     + cage_r[i, 2] * cage_wb[2])

    force = work[W_FORCE:W_FORCE + 3]
    moment = work[W_MOMENT:W_MOMENT + 3]
    diag_i = work[W_DIAG_INNER:W_DIAG_INNER + CONTACT_DIAG_SIZE]
    diag_o = work[W_DIAG_OUTER:W_DIAG_OUTER + CONTACT_DIAG_SIZE]

    ring_f0 = p[P_AXIAL_LOAD]
    ring_f1 = 0.0
    ring_f2 = -p[P_RADIAL_LOAD]
    house_f1 = 0.0
    house_f2 = 0.0
    cage_f0 = 0.0
    cage_f1 = 0.0
    cage_f2 = 0.0
    cage_m0 = 0.0
    cage_m1 = 0.0
    cage_m2 = 0.0
    cage_moment = work[W_POCKET_MOMENT:W_POCKET_MOMENT + 3]
    spall = p[P_SPALL:P_SPALL + SPALL_SIZE]
    spall_azimuth = spall_current_azimuth(y, spall)
    for j in range(z):
        o = S_BALLS + BALL_STRIDE * j
        bp = y[o + B_POS:o + B_POS + 3]
        bv = y[o + B_VEL:o + B_VEL + 3]
        bq = y[o + B_QUAT:o + B_QUAT + 4]
        bw = y[o + B_OMEGA:o + B_OMEGA + 3]
        fb0 = 0.0
        fb1 = 0.0
        fb2 = 0.0
        mb0 = 0.0
        mb1 = 0.0
        mb2 = 0.0
        # Direct calls here, not ball_race_contact: the wrapper costs 40% in this hot loop.
        pit = ball_pit(p, j)
        if race_contact(bp, bv, bw, ring_pos, ring_vel, p[P_SHAFT_SPEED],
                        p[P_INNER_GROOVE_AXIAL], p[P_INNER_GROOVE_RADIUS],
                        p[P_INNER_GROOVE_FACTOR], p[P_BALL_DIAMETER], p[P_PITCH_DIAMETER],
                        RACE_INNER, p[P_INNER_STIFFNESS], p[P_RACE_DAMPING],
                        p[P_INNER_COMPLIANCE], nodes, weights, law, law_c, False, force,
                        moment, diag_i, bq, pit, spall, spall_azimuth):
            fb0 += force[0]
            fb1 += force[1]
            fb2 += force[2]
            mb0 += moment[0]
            mb1 += moment[1]
            mb2 += moment[2]
            ring_f0 -= force[0]
            ring_f1 -= force[1]
            ring_f2 -= force[2]
        if race_contact(bp, bv, bw, housing_pos, housing_vel, 0.0, p[P_OUTER_GROOVE_AXIAL],
                        p[P_OUTER_GROOVE_RADIUS], p[P_OUTER_GROOVE_FACTOR], p[P_BALL_DIAMETER],
                        p[P_PITCH_DIAMETER], RACE_OUTER, p[P_OUTER_STIFFNESS],
                        p[P_RACE_DAMPING], p[P_OUTER_COMPLIANCE], nodes, weights, law, law_c,
                        False, force, moment, diag_o, bq, pit, spall, spall_azimuth):
            fb0 += force[0]
            fb1 += force[1]
            fb2 += force[2]
            mb0 += moment[0]
            mb1 += moment[1]
            mb2 += moment[2]
            house_f1 -= force[1]
            house_f2 -= force[2]
        if pocket_contact(bp, bv, bw, cage_pos, cage_vel, cage_w, cage_r,
                          p[P_POCKET_AZIMUTH + z + j], p[P_POCKET_AZIMUTH + 2 * z + j], half,
                          p[P_POCKET_CLEARANCE],
                          p[P_POCKET_STIFFNESS], p[P_POCKET_DAMPING], p[P_POCKET_FRICTION],
                          p[P_FRICTION_REG_SPEED], p[P_POCKET_SHAPE] == POCKET_SPHERICAL,
                          p[P_POCKET_RADIUS], force, moment, cage_moment) > 0.0:
            fb0 += force[0]
            fb1 += force[1]
            fb2 += force[2]
            mb0 += moment[0]
            mb1 += moment[1]
            mb2 += moment[2]
            cage_f0 -= force[0]
            cage_f1 -= force[1]
            cage_f2 -= force[2]
            cage_m0 += cage_moment[0]
            cage_m1 += cage_moment[1]
            cage_m2 += cage_moment[2]
        dydt[o + B_POS] = bv[0]
        dydt[o + B_POS + 1] = bv[1]
        dydt[o + B_POS + 2] = bv[2]
        dydt[o + B_VEL] = fb0 / m_ball
        dydt[o + B_VEL + 1] = fb1 / m_ball
        dydt[o + B_VEL + 2] = fb2 / m_ball
        quat_derivative_inertial(bq, bw[0], bw[1], bw[2], dydt[o + B_QUAT:o + B_QUAT + 4])
        dydt[o + B_OMEGA] = mb0 / j_ball
        dydt[o + B_OMEGA + 1] = mb1 / j_ball
        dydt[o + B_OMEGA + 2] = mb2 / j_ball

    guide = int(p[P_GUIDE])
    if guide != GUIDE_NONE:
        outer = guide == GUIDE_OUTER
        land_pos = housing_pos if outer else ring_pos
        land_vel = housing_vel if outer else ring_vel
        land_spin = 0.0 if outer else omega_i
        if guide_contact(cage_pos, cage_vel, cage_w, land_pos, land_vel, land_spin,
                         p[P_GUIDE_RADIUS], p[P_GUIDE_CLEARANCE], p[P_GUIDE_STIFFNESS],
                         p[P_GUIDE_DAMPING], p[P_GUIDE_FRICTION], p[P_FRICTION_REG_SPEED],
                         outer, force, moment) > 0.0:
            cage_f0 += force[0]
            cage_f1 += force[1]
            cage_f2 += force[2]
            cage_m0 += moment[0]
            cage_m1 += moment[1]
            cage_m2 += moment[2]
            if outer:
                house_f1 -= force[1]
                house_f2 -= force[2]
            else:
                ring_f0 -= force[0]
                ring_f1 -= force[1]
                ring_f2 -= force[2]

    # Inner ring: translation under the loads; rotation prescribed.
    m_ring = p[P_RING_MASS]
    for i in range(3):
        dydt[S_RING_POS + i] = ring_vel[i]
    dydt[S_RING_VEL] = ring_f0 / m_ring
    dydt[S_RING_VEL + 1] = ring_f1 / m_ring
    dydt[S_RING_VEL + 2] = ring_f2 / m_ring
    dydt[S_RING_ANGLE] = omega_i

    # Housing, paper Eq. 17.
    m_h = p[P_HOUSING_MASS]
    k_h = p[P_HOUSING_STIFFNESS]
    c_h = p[P_HOUSING_DAMPING]
    acc_y = (house_f1 - c_h * housing_vel[1] - k_h * housing_pos[1]) / m_h
    acc_z = (house_f2 - c_h * housing_vel[2] - k_h * housing_pos[2]) / m_h
    dydt[S_HOUSING_POS] = housing_vel[1]
    dydt[S_HOUSING_POS + 1] = housing_vel[2]
    dydt[S_HOUSING_VEL] = acc_y
    dydt[S_HOUSING_VEL + 1] = acc_z
    work[W_HOUSING_ACCEL] = acc_y
    work[W_HOUSING_ACCEL + 1] = acc_z

    # Cage: Newton in inertial axes, Euler in body axes (axisymmetric ring).
    m_c = p[P_CAGE_MASS]
    for i in range(3):
        dydt[S_CAGE_POS + i] = cage_vel[i]
    dydt[S_CAGE_VEL] = cage_f0 / m_c
    dydt[S_CAGE_VEL + 1] = cage_f1 / m_c
    dydt[S_CAGE_VEL + 2] = cage_f2 / m_c
    mbx = cage_r[0, 0] * cage_m0 + cage_r[1, 0] * cage_m1 + cage_r[2, 0] * cage_m2
    mby = cage_r[0, 1] * cage_m0 + cage_r[1, 1] * cage_m1 + cage_r[2, 1] * cage_m2
    mbz = cage_r[0, 2] * cage_m0 + cage_r[1, 2] * cage_m1 + cage_r[2, 2] * cage_m2
    i_ax = p[P_CAGE_INERTIA_AXIAL]
    i_di = p[P_CAGE_INERTIA_DIAMETRAL]
    wx, wy, wz = cage_wb[0], cage_wb[1], cage_wb[2]
    # ω × (I ω) with I = diag(i_ax, i_di, i_di)
    gx, gy, gz = cross(wx, wy, wz, i_ax * wx, i_di * wy, i_di * wz)
    dydt[S_CAGE_OMEGA] = (mbx - gx) / i_ax
    dydt[S_CAGE_OMEGA + 1] = (mby - gy) / i_di
    dydt[S_CAGE_OMEGA + 2] = (mbz - gz) / i_di
    quat_derivative_body(cage_q, wx, wy, wz, dydt[S_CAGE_QUAT:S_CAGE_QUAT + 4])

    # Analog anti-alias filter: per channel, FILTER_ORDER/2 second-order Butterworth sections
    # in cascade, states (x, v) scaled so that x' = ω_c·v, v' = ω_c·(u - x - 2ζ·v).
    omega_c = p[P_FILTER_OMEGA]
    for ch in range(N_CHANNELS):
        if ch == 0:
            u = housing_pos[1]
        elif ch == 1:
            u = housing_pos[2]
        elif ch == 2:
            u = housing_vel[1]
        elif ch == 3:
            u = housing_vel[2]
        elif ch == 4:
            u = acc_y
        else:
            u = acc_z
        base = S_FILTER + FILTER_ORDER * ch
        for sec in range(FILTER_ORDER // 2):
            xs = y[base + 2 * sec]
            vs = y[base + 2 * sec + 1]
            zeta = p[P_FILTER_ZETA + sec]
            dydt[base + 2 * sec] = omega_c * vs
            dydt[base + 2 * sec + 1] = omega_c * (u - xs - 2.0 * zeta * vs)
            u = xs


@njit(cache=True, error_model="numpy")
def bearing_post_step(t, y, p, work):
    """After every accepted step: renormalise the quaternions, then log defect contacts.

    A defect contact on a race opens when the defect comes under a loaded contact (a pit with
    θ_b < θ_d on a race the ball touches, or a ball's contact over a spall) and closes when it
    leaves; the log keeps entry and exit times, the race, and the peak contact load in between.
    Sampling at accepted steps resolves the peak to the step size, which the integrator shrinks
    to microseconds during an impact.
    """
    renormalise_quaternions(t, y, p, work)
    pit_ball = int(p[P_PIT_BALL])
    spall = p[P_SPALL:P_SPALL + SPALL_SIZE]
    spall_race = int(spall[SPALL_RACE])
    if pit_ball < 0 and spall_race < 0:
        return
    z = int(p[P_BALLS])
    force = work[W_FORCE:W_FORCE + 3]
    moment = work[W_MOMENT:W_MOMENT + 3]
    diag = work[W_DIAG_INNER:W_DIAG_INNER + CONTACT_DIAG_SIZE]
    no_strips = p[0:0]  # traction is not needed for the log
    spall_azimuth = spall_current_azimuth(y, spall)
    ring_pos = y[S_RING_POS:S_RING_POS + 3]
    ring_vel = y[S_RING_VEL:S_RING_VEL + 3]
    housing_pos, housing_vel = housing_state(y, work)
    for race in (RACE_INNER, RACE_OUTER):
        active = False
        load = 0.0
        if pit_ball >= 0:
            first = pit_ball
            last = pit_ball + 1
        elif spall_race == race:
            first = 0
            last = z
        else:
            first = 0
            last = 0
        for j in range(first, last):
            if race == RACE_INNER:
                ball_race_contact(p, y, j, RACE_INNER, ring_pos, ring_vel, no_strips, no_strips,
                                  False, force, moment, diag, spall, spall_azimuth)
            else:
                ball_race_contact(p, y, j, RACE_OUTER, housing_pos, housing_vel, no_strips,
                                  no_strips, False, force, moment, diag, spall, spall_azimuth)
            if diag[20] > 0.0 and diag[21] > 0.0:
                active = True
                load = max(load, diag[1])
        slot = W_EVENT_OPEN + 4 * race
        if active:
            if work[slot] == 0.0:
                work[slot] = 1.0
                work[slot + 1] = t
                work[slot + 2] = load
                work[slot + 3] = t
            elif load > work[slot + 2]:
                work[slot + 2] = load
                work[slot + 3] = t
        elif work[slot] > 0.0:
            work[slot] = 0.0
            count = int(work[W_EVENT_COUNT])
            if count < int(work[W_EVENT_CAPACITY]):
                e = W_EVENTS + EVENT_SIZE * count
                work[e + EVENT_ENTRY] = work[slot + 1]
                work[e + EVENT_EXIT] = t
                work[e + EVENT_RACE] = race
                work[e + EVENT_PEAK_LOAD] = work[slot + 2]
                work[e + EVENT_PEAK_TIME] = work[slot + 3]
                work[W_EVENT_COUNT] = count + 1
            else:
                work[W_EVENT_OVERFLOW] += 1.0


@njit(cache=True, error_model="numpy")
def renormalise_quaternions(t, y, p, work):
    """Post-step projection: scale every quaternion (cage and balls) back to unit length."""
    z = int(p[P_BALLS])
    _normalise4(y, S_CAGE_QUAT)
    for j in range(z):
        _normalise4(y, S_BALLS + BALL_STRIDE * j + B_QUAT)


@njit(cache=True, error_model="numpy")
def _normalise4(y, o):
    n = math.sqrt(y[o] ** 2 + y[o + 1] ** 2 + y[o + 2] ** 2 + y[o + 3] ** 2)
    for i in range(4):
        y[o + i] /= n


# ---------------------------------------------------------------------------------------------
# Observed quantities at the output samples
# ---------------------------------------------------------------------------------------------
O_CHANNELS = 0  # 6: anti-aliased housing y, z displacement [m], velocity [m/s], accel [m/s²]
O_CAGE_SPEED = 6  # cage angular speed about x [rad/s]
O_CAGE_ANGLE = 7  # cage rotation angle about x, wrapped to (-π, π] [rad]
O_RING_ANGLE = 8  # inner-ring rotation angle [rad]
O_RING_POS = 9  # 3: inner-ring centre [m]
O_BALLS = 12
OB_LOAD_INNER = 0
OB_LOAD_OUTER = 1
OB_ALPHA_INNER = 2
OB_ALPHA_OUTER = 3
OB_BETA = 4  # angle between the ball's spin axis (in its orbiting frame) and the bearing axis
OB_AZIMUTH = 5  # orbital position ψ, wrapped to (-π, π] [rad]
OB_ORBITAL_SPEED = 6  # dψ/dt [rad/s]
OB_SPIN_SPEED = 7  # |ω_ball - ψ'·e_x| [rad/s]
OB_SLIP_INNER = 8  # 6: v_x at A1, Ok, A2 then v_y at A1, Ok, A2 [m/s]
OB_SLIP_OUTER = 14  # 6
OB_CENTRES_INNER = 20  # rolling centres
OB_CENTRES_OUTER = 21
OB_ELLIPSE_INNER = 22  # 3: a, b [m], p_max [Pa]
OB_ELLIPSE_OUTER = 25  # 3
OB_PIT_ANGLE_INNER = 28  # θ_b of the pit for the inner contact [rad] (π without a pit)
OB_PIT_ANGLE_OUTER = 29
OB_STRIDE = 30


def observe_size(balls: int) -> int:
    """Number of observed quantities per output sample."""
    return O_BALLS + OB_STRIDE * balls


@njit(cache=True, error_model="numpy")
def bearing_observe(t, y, p, work, out):
    """Write the observed quantities of state y into one output row (see the O_* layout)."""
    z = int(p[P_BALLS])
    nodes, weights = strip_rule(p)
    sections = FILTER_ORDER // 2
    for ch in range(N_CHANNELS):
        out[O_CHANNELS + ch] = y[S_FILTER + FILTER_ORDER * ch + 2 * (sections - 1)]
    cage_r = cage_rotation(y, work)
    wb = y[S_CAGE_OMEGA:S_CAGE_OMEGA + 3]
    out[O_CAGE_SPEED] = cage_r[0, 0] * wb[0] + cage_r[0, 1] * wb[1] + cage_r[0, 2] * wb[2]
    # Rotation about x: where the cage's body y axis points in the inertial y-z plane.
    out[O_CAGE_ANGLE] = math.atan2(cage_r[2, 1], cage_r[1, 1])
    out[O_RING_ANGLE] = y[S_RING_ANGLE]
    for i in range(3):
        out[O_RING_POS + i] = y[S_RING_POS + i]
    ring_pos = y[S_RING_POS:S_RING_POS + 3]
    ring_vel = y[S_RING_VEL:S_RING_VEL + 3]
    housing_pos, housing_vel = housing_state(y, work)
    force = work[W_FORCE:W_FORCE + 3]
    moment = work[W_MOMENT:W_MOMENT + 3]
    diag_i = work[W_DIAG_INNER:W_DIAG_INNER + CONTACT_DIAG_SIZE]
    diag_o = work[W_DIAG_OUTER:W_DIAG_OUTER + CONTACT_DIAG_SIZE]
    spall = p[P_SPALL:P_SPALL + SPALL_SIZE]
    spall_azimuth = spall_current_azimuth(y, spall)
    for j in range(z):
        o = S_BALLS + BALL_STRIDE * j
        ob = O_BALLS + OB_STRIDE * j
        bp = y[o + B_POS:o + B_POS + 3]
        bv = y[o + B_VEL:o + B_VEL + 3]
        bw = y[o + B_OMEGA:o + B_OMEGA + 3]
        ball_race_contact(p, y, j, RACE_INNER, ring_pos, ring_vel, nodes, weights, True, force,
                          moment, diag_i, spall, spall_azimuth)
        ball_race_contact(p, y, j, RACE_OUTER, housing_pos, housing_vel, nodes, weights, True,
                          force, moment, diag_o, spall, spall_azimuth)
        out[ob + OB_LOAD_INNER] = diag_i[1]
        out[ob + OB_LOAD_OUTER] = diag_o[1]
        out[ob + OB_ALPHA_INNER] = diag_i[2]
        out[ob + OB_ALPHA_OUTER] = diag_o[2]
        ry = bp[1] - housing_pos[1]
        rz = bp[2] - housing_pos[2]
        r2 = ry * ry + rz * rz
        out[ob + OB_AZIMUTH] = math.atan2(-ry, rz)
        psi_dot = (ry * (bv[2] - housing_vel[2]) - rz * (bv[1] - housing_vel[1])) / r2
        out[ob + OB_ORBITAL_SPEED] = psi_dot
        wx = bw[0] - psi_dot
        spin = math.sqrt(wx * wx + bw[1] * bw[1] + bw[2] * bw[2])
        out[ob + OB_SPIN_SPEED] = spin
        out[ob + OB_BETA] = math.acos(min(abs(wx) / spin, 1.0)) if spin > 0.0 else 0.0
        for k in range(6):
            out[ob + OB_SLIP_INNER + k] = diag_i[12 + k]
            out[ob + OB_SLIP_OUTER + k] = diag_o[12 + k]
        out[ob + OB_CENTRES_INNER] = diag_i[18]
        out[ob + OB_CENTRES_OUTER] = diag_o[18]
        for k in range(3):
            out[ob + OB_ELLIPSE_INNER + k] = diag_i[3 + k]
            out[ob + OB_ELLIPSE_OUTER + k] = diag_o[3 + k]
        out[ob + OB_PIT_ANGLE_INNER] = diag_i[19]
        out[ob + OB_PIT_ANGLE_OUTER] = diag_o[19]
