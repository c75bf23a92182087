"""The dynamic model's parameters and initial state, packed into the kernels' flat arrays.

:func:`build_parameters` turns a :class:`~simcore.bearing.Bearing`, an :class:`OperatingPoint`
and :class:`ModelOptions` into the float64 parameter vector of
:func:`simcore.kernels.rhs.bearing_rhs` (layout: the ``P_*`` constants of
:mod:`simcore.kernels.layout`). :func:`initial_state` starts every body from the
Jones-Harris quasi-static solution and the race-control kinematic speeds, so that the start-up
transient is short.

Values the bearing file does not hold (ring and cage masses, cage-land stiffness) are estimated
from the geometry by the formulas documented on :class:`ModelOptions` and may be overridden.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from simcore.bearing import Bearing
from simcore.defects import BallDefect, RaceSpall, unit_attitude
from simcore.errors import InputError, check_number
from simcore.hertz import Curvature, compliance, load_deflection_constant, solve_contact
from simcore.kernels import layout as L
from simcore.kernels.antialias import filtered_channels, set_at_rest, set_filter_parameters
from simcore.kernels.defects import SPALL_LOG_MARGIN, SPALL_REACH_WIDENING
from simcore.operating import (  # noqa: F401 - re-exported: the model's inputs
    SPEED_PROFILE_CODES,
    SPEED_PROFILE_KINDS,
    OperatingPoint,
    SpeedProfile,
    check_speed_profile,
    rpm_to_rad_s,
)
from simcore.quasistatic import QuasiStaticResult, solve_quasistatic

TRACTION_LAWS = {"niu2017": L.TRACTION_NIU2017, "coulomb": L.TRACTION_COULOMB}
#: ISO 3290-1:2014, variation of ball lot diameter V_DwL [m] by grade: the largest difference
#: of the mean diameters of the balls of one lot (one bearing's balls come from one lot).
BALL_GRADES_LOT_VARIATION_M = {
    "G3": 0.13e-6, "G5": 0.25e-6, "G10": 0.5e-6, "G16": 0.8e-6, "G20": 1.0e-6, "G24": 1.2e-6,
    "G28": 1.4e-6, "G40": 2.0e-6, "G60": 3.0e-6, "G100": 5.0e-6, "G200": 10.0e-6}
#: Air at 20-40 °C and 1 atm, the gas of the oil-air mixture: density [kg/m³] and viscosity
#: [Pa·s] (VDI Heat Atlas values, rounded).
AIR_DENSITY_KG_M3 = 1.16
AIR_VISCOSITY_PA_S = 1.85e-5
#: Cap of the cage-land film's eccentricity ratio (docs/model.md §3.4).
LAND_ECCENTRICITY_MAX = 0.95
#: The ball-pocket film's gap is held at (1 - LAND_ECCENTRICITY_MAX) of the radial pocket
#: clearance or more, the land film's cap (docs/model.md §3.4).
POCKET_GAP_FLOOR_RATIO = 1.0 - LAND_ECCENTRICITY_MAX
#: Sub-streams of ModelOptions.seed (numpy SeedSequence spawn keys).
SCATTER_STREAM = 1
DRAG_STREAM = 2
GUIDE_CODES = {"ball": L.GUIDE_NONE, "outer": L.GUIDE_OUTER, "inner": L.GUIDE_INNER}


@dataclass(frozen=True)
class ModelOptions:
    """Switches and the parameters the bearing file does not hold.

    Attributes
    ----------
    traction_law : {"niu2017", "coulomb"}
        Ball-race traction law: the paper's Eq. 18 μ = μ_max·min(u/u_sat, 1), or a
        regularised Coulomb law μ_max·u/sqrt(u² + u_sat²).
    traction_max : float
        μ_max [-] (paper: 0.08).
    traction_saturation_speed_m_s : float
        u_sat [m/s] (paper: 1).
    strips : int
        Strips across each contact ellipse for the traction integral (Gauss-Legendre, see
        :func:`strip_quadrature`); 0 switches ball-race traction off.
    race_damping_s_m : float
        Hunt-Crossley coefficient λ of the ball-race contacts, Q = K·δ^1.5·(1 + λ·dδ/dt) [s/m].
        The default 0.5 s/m gives a ball-race vibration mode a damping ratio of about 5%
        (ζ ≈ λ·sqrt(Q·δ/(6·m_ball)) at 190 N); 0 switches it off.
    pocket_friction, guide_friction : float
        Friction coefficients of the ball-pocket and cage-land contacts (paper: 0.1).
    friction_regularisation_m_s : float
        Sliding speed below which Coulomb friction is smoothed [m/s].
    pocket_damping_s_m : float
        Hunt-Crossley coefficient of the pocket contacts [s/m].
    guide_damping_ratio : float
        Damping ratio of the cage-land contact against the cage mass [-].
    inner_ring_mass_kg : float or None
        Mass of the inner ring with its share of the shaft; None estimates the ring alone as a
        steel annulus from d_m/2 - 1.25·D to d_m/2 - 0.35·D, 1.3·D wide.
    cage_mass_kg : float or None
        None estimates the cage as an annulus from d_m/2 - 0.35·D to the guiding land
        (d_m/2 + 0.35·D less half the guide clearance), 1.25·D wide, less the pockets.
    race_control : {"outer", "inner"}
        Hypothesis of the quasi-static start (initial conditions only).
    gravity_m_s2 : float
        Gravity [m/s²] towards azimuth 180° (-z, 6 o'clock: the side the radial load pushes the
        inner ring to, as on a horizontal shaft), on the balls, the cage, the inner ring and the
        rotor it carries (``Bearing.rotor``); 0 (the default, and the seed paper's model)
        switches it off. The housing's mount carries the housing's own weight.
    lubricant : bool
        Use the bearing's ``[lubricant]`` (ball drag, EHL rolling resistance, the cage-land
        film, the ball-pocket film of spherical pockets; docs/model.md §3.4) when it has one;
        False runs the dry model.
    ball_grade : str or None
        ISO 3290 grade of the balls ("G3" ... "G200"): each ball's diameter is drawn uniform
        within the grade's lot diameter variation V_DwL about the nominal D
        (:data:`BALL_GRADES_LOT_VARIATION_M`); None: all balls nominal.
    drag_fluctuation : float
        Relative RMS σ of each ball's drag [-]: the drag is multiplied by max(1 + σ·ξ_j(t), 0),
        ξ_j a smooth unit-variance random process per ball with correlation time
        ``drag_correlation_s`` (needs a lubricant); 0 switches it off.
    drag_correlation_s : float
        Correlation time of the random drag [s] (the knot spacing of ξ_j).
    seed : int
        Seed of the ball diameters and the random drag (``numpy.random.SeedSequence(seed)``,
        spawn keys 1 and 2).
    guide_land_width_m : float or None
        Axial width of the cage-land oil film [m]; None takes 0.3·D, the length the dry land
        contact assumes.
    """

    traction_law: str = "niu2017"
    traction_max: float = 0.08
    traction_saturation_speed_m_s: float = 1.0
    strips: int = 5
    race_damping_s_m: float = 0.5
    pocket_friction: float = 0.1
    guide_friction: float = 0.1
    friction_regularisation_m_s: float = 1e-3
    pocket_damping_s_m: float = 0.5
    guide_damping_ratio: float = 0.1
    inner_ring_mass_kg: float | None = None
    cage_mass_kg: float | None = None
    race_control: str = "outer"
    gravity_m_s2: float = 0.0
    lubricant: bool = True
    ball_grade: str | None = None
    drag_fluctuation: float = 0.0
    drag_correlation_s: float = 2e-3
    seed: int = 0
    guide_land_width_m: float | None = None

    def __post_init__(self):
        if self.ball_grade is not None and self.ball_grade not in BALL_GRADES_LOT_VARIATION_M:
            raise InputError(f"ball_grade: must be one of "
                             f"{', '.join(BALL_GRADES_LOT_VARIATION_M)} or None "
                             f"(got {self.ball_grade!r})")
        check_number("drag_fluctuation", self.drag_fluctuation, low=0.0, high=10.0)
        check_number("drag_correlation_s", self.drag_correlation_s, low=1e-5, high=10.0,
                     unit="s")
        check_number("seed", self.seed, integer=True, low=0, high=2**63 - 1)
        if self.traction_law not in TRACTION_LAWS:
            raise InputError(f"traction_law: must be one of {', '.join(TRACTION_LAWS)} "
                             f"(got {self.traction_law!r})")
        if not (isinstance(self.strips, int) and 0 <= self.strips <= 201):
            raise InputError(f"strips: must be an integer in [0, 201] (got {self.strips!r})")


@dataclass(frozen=True)
class CageGeometry:
    """Estimated cage ring dimensions [m], mass [kg] and inertia [kg·m²]."""

    inner_radius_m: float
    outer_radius_m: float
    width_m: float
    mass_kg: float
    inertia_axial_kg_m2: float
    inertia_diametral_kg_m2: float
    guide_radius_m: float


def cage_geometry(bearing: Bearing, mass_kg: float | None = None) -> CageGeometry:
    """Cage ring estimate (see :class:`ModelOptions`)."""
    g = bearing.geometry
    d, half_pitch = g.ball_diameter_m, 0.5 * g.pitch_diameter_m
    clearance = bearing.cage.guide_clearance_m
    r_out = half_pitch + 0.35 * d
    r_in = half_pitch - 0.35 * d
    if bearing.cage.guided_on == "outer":
        r_out -= 0.5 * clearance
    elif bearing.cage.guided_on == "inner":
        r_in += 0.5 * clearance
    width = 1.25 * d
    volume = math.pi * (r_out**2 - r_in**2) * width - g.balls * math.pi * (0.5 * d) ** 2 * (
        r_out - r_in)
    mass = bearing.materials.cage.density_kg_m3 * volume if mass_kg is None else mass_kg
    r2 = r_out**2 + r_in**2
    guide_radius = r_in if bearing.cage.guided_on == "inner" else r_out
    return CageGeometry(r_in, r_out, width, mass, 0.5 * mass * r2,
                        mass * (3.0 * r2 + width**2) / 12.0, guide_radius)


def inner_ring_mass(bearing: Bearing) -> float:
    """Estimated inner-ring mass [kg] (see :class:`ModelOptions`)."""
    g = bearing.geometry
    d, half_pitch = g.ball_diameter_m, 0.5 * g.pitch_diameter_m
    r_land, r_bore = half_pitch - 0.35 * d, half_pitch - 1.25 * d
    return bearing.materials.inner_ring.density_kg_m3 * math.pi * (r_land**2 - r_bore**2) * (
        1.3 * d)


def pocket_is_spherical(bearing: Bearing) -> bool:
    """Ball-riding (pressed-steel) cages have spherical pockets that centre them on the balls;
    ring-guided cages have cylindrical (radially drilled) pockets."""
    return bearing.cage.guided_on == "ball"


def pocket_stiffness(bearing: Bearing) -> float:
    """K of a ball in its pocket, Q = K·δ^1.5 [N/m^1.5] (exact Hertz).

    A cylindrical pocket is a concave cylinder of radius (D + c_p)/2: curvatures 2/D, 2/D for
    the ball, -2/(D + c_p) and 0 for the pocket; a spherical pocket has -2/(D + c_p) in both
    directions.
    """
    d = bearing.geometry.ball_diameter_m
    inv_conformal = 2.0 / d - 2.0 / (d + bearing.cage.pocket_clearance_m)
    inv_straight = inv_conformal if pocket_is_spherical(bearing) else 2.0 / d
    total = inv_conformal + inv_straight
    curv = Curvature(total, (inv_straight - inv_conformal) / total, 1.0 / inv_straight,
                     1.0 / inv_conformal)
    eta = compliance(bearing.materials.ball, bearing.materials.cage)
    return solve_contact(0.0, curv, eta, "exact").load_deflection_constant


def strip_quadrature(strips: int) -> tuple[np.ndarray, np.ndarray]:
    """Strip abscissae ξ_k and load shares w_k for the traction integral across an ellipse.

    Gauss-Legendre nodes on [-1, 1] with weights multiplied by the Hertz load profile 1 - ξ²
    and normalised to sum 1. Where the traction law is linear in the slip (|u| < u_sat) the
    integrand is smooth and the rule converges spectrally; equal-width midpoint strips converge
    only as 1/n² (1.6% in v_y at 11 strips against 41).

    Parameters
    ----------
    strips : int
        Number of strips (0 gives empty arrays: no traction).
    """
    if strips == 0:
        return np.zeros(0), np.zeros(0)
    nodes, weights = np.polynomial.legendre.leggauss(strips)
    shares = weights * (1.0 - nodes**2)
    return nodes, shares / shares.sum()


def strip_moment_series(nodes: np.ndarray, weights: np.ndarray,
                        terms: int = L.STRIP_SERIES_TERMS) -> np.ndarray:
    """The strip rule's cosine and sine moments as power series of φ [-]
    (:data:`simcore.kernels.layout.P_STRIP_SERIES`): C_m = (-1)^m·Σ w_k ξ_k^(2m)/(2m)!, then
    S_m = (-1)^m·Σ w_k ξ_k^(2m+1)/(2m+1)!, ``terms`` each; zeros without strips."""
    out = np.zeros(2 * terms)
    xi = np.asarray(nodes, dtype=np.float64)
    w = np.asarray(weights, dtype=np.float64)
    for m in range(terms):
        sign = -1.0 if m % 2 else 1.0
        out[m] = sign * float(np.sum(w * xi ** (2 * m))) / math.factorial(2 * m)
        out[terms + m] = sign * float(np.sum(w * xi ** (2 * m + 1))) / math.factorial(2 * m + 1)
    return out


def _mean_loaded_angle(load: np.ndarray, angle: np.ndarray, fallback: float) -> float:
    total = float(np.sum(load))
    return float(np.sum(load * angle) / total) if total > 0 else fallback


def ring_and_rotor_mass(bearing: Bearing, options: ModelOptions) -> float:
    """The inner ring's mass with the rotor it carries [kg] (see :class:`ModelOptions`)."""
    ring = (inner_ring_mass(bearing) if options.inner_ring_mass_kg is None
            else options.inner_ring_mass_kg)
    return ring + bearing.rotor.mass_kg


def start_radial_load_n(bearing: Bearing, operating: OperatingPoint,
                        options: ModelOptions) -> float:
    """The radial load the quasi-static start solves for [N]: the operating point's, plus the
    weight of the inner ring and its rotor when gravity is on (the balls' and the cage's
    weights, a few N, are left to the dynamics to settle)."""
    return operating.radial_load_n + ring_and_rotor_mass(bearing, options) * options.gravity_m_s2


def solve_start(bearing: Bearing, operating: OperatingPoint,
                options: ModelOptions) -> QuasiStaticResult:
    """The Jones-Harris solution every run of this operating point starts from."""
    return solve_quasistatic(bearing, operating.speed_rpm, operating.axial_load_n,
                             start_radial_load_n(bearing, operating, options),
                             race_control=options.race_control)


def check_quasistatic(quasistatic: QuasiStaticResult, bearing: Bearing,
                      operating: OperatingPoint, options: ModelOptions) -> QuasiStaticResult:
    """``quasistatic`` if it solves this operating point with these options, else InputError.

    A solution handed on from an earlier stage (pit placement) must be the one the dynamic
    model starts from; a mismatch would start every body from another equilibrium.
    """
    got = (quasistatic.speed_rpm, quasistatic.axial_load_n, quasistatic.radial_load_n,
           quasistatic.race_control, quasistatic.azimuth_rad.shape[0])
    want = (operating.speed_rpm, operating.axial_load_n,
            start_radial_load_n(bearing, operating, options), options.race_control,
            bearing.geometry.balls)
    if got != want:
        raise InputError(f"quasistatic: solved for (speed_rpm, axial_load_n, radial_load_n, "
                         f"race_control, balls) = {got}, not {want}")
    return quasistatic


def drag_knot_count(bearing: Bearing, options: ModelOptions, duration_s: float) -> int:
    """Knots per ball of the random drag over ``duration_s`` of simulated time (0 without)."""
    if not options.lubricant or bearing.lubricant is None or options.drag_fluctuation == 0.0:
        return 0
    return int(math.ceil(max(duration_s, 0.0) / options.drag_correlation_s)) + 2


def ball_diameters(bearing: Bearing, options: ModelOptions) -> np.ndarray:
    """Each ball's diameter [m]: uniform within the grade's lot variation V_DwL about the
    nominal D (``options.ball_grade``), or all nominal."""
    g = bearing.geometry
    d = np.full(g.balls, g.ball_diameter_m)
    if options.ball_grade is None:
        return d
    spread = BALL_GRADES_LOT_VARIATION_M[options.ball_grade]
    rng = np.random.default_rng(np.random.SeedSequence(options.seed,
                                                       spawn_key=(SCATTER_STREAM,)))
    return d + spread * (rng.random(g.balls) - 0.5)


def _lubricant_params(bearing: Bearing, options: ModelOptions, duration_s: float,
                      p: np.ndarray) -> None:
    """The lubricant block (docs/model.md §3.4) and the per-ball tail of the parameters."""
    g = bearing.geometry
    z, strips = g.balls, options.strips
    base = L.ball_offset(z, strips)
    diameters = ball_diameters(bearing, options)
    p[L.P_BALL_TAIL] = base
    p[base:base + z] = diameters
    p[base + z:base + 2 * z] = g.inner_groove_factor * g.ball_diameter_m / diameters
    p[base + 2 * z:base + 3 * z] = g.outer_groove_factor * g.ball_diameter_m / diameters
    lub = bearing.lubricant if options.lubricant else None
    if lub is None:
        return
    x = lub.cavity_oil_fraction
    p[L.P_LUBRICATED] = 1.0
    p[L.P_OIL_VISCOSITY] = lub.dynamic_viscosity_pa_s
    p[L.P_PRESSURE_VISCOSITY] = lub.pressure_viscosity_per_pa
    p[L.P_DRAG_DENSITY] = x * lub.density_kg_m3 + (1.0 - x) * AIR_DENSITY_KG_M3
    p[L.P_DRAG_VISCOSITY] = x * lub.dynamic_viscosity_pa_s + (1.0 - x) * AIR_VISCOSITY_PA_S
    p[L.P_LAND_WIDTH] = (0.3 * g.ball_diameter_m if options.guide_land_width_m is None
                         else options.guide_land_width_m)
    p[L.P_LAND_ECCENTRICITY_MAX] = LAND_ECCENTRICITY_MAX
    if pocket_is_spherical(bearing):
        # The ball-pocket film (docs/model.md §3.4): the pocket holds the cavity's mixture.
        r_ball = 0.5 * g.ball_diameter_m
        half_clearance = 0.5 * bearing.cage.pocket_clearance_m
        p[L.P_POCKET_FILM] = 1.0
        p[L.P_POCKET_FILM_RADIUS] = r_ball * (r_ball + half_clearance) / half_clearance
        p[L.P_POCKET_FILM_FLOOR] = POCKET_GAP_FLOOR_RATIO * half_clearance
        p[L.P_POCKET_FILM_VISCOSITY] = p[L.P_DRAG_VISCOSITY]
    p[L.P_DRAG_STEP] = options.drag_correlation_s
    knots = drag_knot_count(bearing, options, duration_s)
    if knots:
        p[L.P_DRAG_FLUCTUATION] = options.drag_fluctuation
        p[L.P_DRAG_KNOTS] = knots
        rng = np.random.default_rng(np.random.SeedSequence(options.seed,
                                                           spawn_key=(DRAG_STREAM,)))
        start = L.drag_knot_offset(z, strips)
        p[start:start + z * knots] = rng.standard_normal(z * knots)


def build_parameters(bearing: Bearing, operating: OperatingPoint, options: ModelOptions,
                     fs_hz: float, quasistatic: QuasiStaticResult,
                     ball_defect: BallDefect | None = None,
                     race_spall: RaceSpall | None = None,
                     duration_s: float = 0.0,
                     channels: Sequence[int] = L.ALL_CHANNELS,
                     speed_profile: SpeedProfile | None = None,
                     settle_s: float = 0.0) -> np.ndarray:
    """Pack the parameter vector of the dynamic model.

    The Hertz constants K use, per race, the load-weighted mean contact angle of the
    quasi-static solution: K varies with α only through γ = D·cos α/d_m (0.1% per degree
    here), and holding it fixed keeps the normal force conservative (the energy invariant).

    Parameters
    ----------
    bearing : Bearing
    operating : OperatingPoint
    options : ModelOptions
    fs_hz : float
        Output sample rate [Hz]; sets the anti-alias filter's passband edge (0.4·fs).
    quasistatic : QuasiStaticResult
        The Jones-Harris solution of this operating point (:func:`check_quasistatic`).
    ball_defect : BallDefect, optional
    race_spall : RaceSpall, optional
    duration_s : float
        Simulated time the random drag's knots must cover [s] (beyond it they repeat).
    channels : sequence of int
        The recorded housing channels (``CHANNEL_*`` ids, distinct), the only ones that get
        anti-alias filter states (:func:`initial_state` sizes the state from them); all six by
        default.
    speed_profile : SpeedProfile, optional
        The inner ring's speed Ω(t); constant at ``operating.speed_rpm`` by default. It must
        start at ``operating.speed_rpm`` (:func:`check_speed_profile`).
    settle_s : float
        Where the profile's time starts (τ = t - settle_s, the record's start) [s]; the ramp
        runs over the record, ``duration_s - settle_s``.

    Returns
    -------
    ndarray of float64
    """
    g = bearing.geometry
    profile = check_speed_profile(speed_profile, operating)
    samples = len(profile.times_s) if profile.kind == "samples" else 0
    knots = drag_knot_count(bearing, options, duration_s)
    p = np.zeros(L.param_size(g.balls, options.strips, knots, samples))
    d = g.ball_diameter_m
    (gi_x, gi_r), (go_x, go_r) = g.groove_centre_loci()
    alpha_i = _mean_loaded_angle(quasistatic.load_inner_n, quasistatic.alpha_inner_rad,
                                 g.contact_angle_rad)
    alpha_o = _mean_loaded_angle(quasistatic.load_outer_n, quasistatic.alpha_outer_rad,
                                 g.contact_angle_rad)
    p[L.P_BALLS] = g.balls
    p[L.P_BALL_DIAMETER] = d
    p[L.P_PITCH_DIAMETER] = g.pitch_diameter_m
    p[L.P_INNER_GROOVE_FACTOR] = g.inner_groove_factor
    p[L.P_OUTER_GROOVE_FACTOR] = g.outer_groove_factor
    p[L.P_BALL_MASS] = bearing.ball_mass_kg
    p[L.P_BALL_INERTIA] = bearing.ball_inertia_kg_m2
    p[L.P_INNER_GROOVE_CENTRE_AXIAL] = gi_x
    p[L.P_INNER_GROOVE_CENTRE_RADIUS] = gi_r
    p[L.P_OUTER_GROOVE_CENTRE_AXIAL] = go_x
    p[L.P_OUTER_GROOVE_CENTRE_RADIUS] = go_r
    p[L.P_INNER_STIFFNESS] = float(load_deflection_constant(bearing, "inner", alpha_i))
    p[L.P_OUTER_STIFFNESS] = float(load_deflection_constant(bearing, "outer", alpha_o))
    p[L.P_INNER_COMPLIANCE] = compliance(bearing.materials.ball, bearing.materials.inner_ring)
    p[L.P_OUTER_COMPLIANCE] = compliance(bearing.materials.ball, bearing.materials.outer_ring)
    p[L.P_RACE_DAMPING] = options.race_damping_s_m
    p[L.P_STRIPS] = options.strips
    p[L.P_TRACTION_LAW] = TRACTION_LAWS[options.traction_law]
    p[L.P_TRACTION_COEFFICIENTS] = options.traction_max
    p[L.P_TRACTION_COEFFICIENTS + 1] = options.traction_saturation_speed_m_s
    p[L.P_SHAFT_SPEED] = operating.shaft_speed_rad_s
    _speed_params(profile, settle_s, duration_s - settle_s,
                  L.speed_sample_offset(g.balls, options.strips, knots), p)
    p[L.P_AXIAL_LOAD] = operating.axial_load_n
    p[L.P_RADIAL_LOAD] = operating.radial_load_n
    p[L.P_RING_MASS] = ring_and_rotor_mass(bearing, options)
    p[L.P_GRAVITY] = options.gravity_m_s2
    p[L.P_ROTOR_DAMPING] = bearing.rotor.damping_n_s_m
    p[L.P_HOUSING_MASS] = bearing.housing.mass_kg
    p[L.P_HOUSING_STIFFNESS] = bearing.housing.stiffness_n_m
    p[L.P_HOUSING_DAMPING] = bearing.housing.damping_n_s_m
    cage = cage_geometry(bearing, options.cage_mass_kg)
    p[L.P_CAGE_MASS] = cage.mass_kg
    p[L.P_CAGE_INERTIA_AXIAL] = cage.inertia_axial_kg_m2
    p[L.P_CAGE_INERTIA_DIAMETRAL] = cage.inertia_diametral_kg_m2
    p[L.P_POCKET_CLEARANCE] = bearing.cage.pocket_clearance_m
    p[L.P_POCKET_SHAPE] = L.POCKET_SPHERICAL if pocket_is_spherical(bearing) else (
        L.POCKET_CYLINDRICAL)
    p[L.P_POCKET_RADIUS] = 0.5 * g.pitch_diameter_m
    p[L.P_POCKET_STIFFNESS] = pocket_stiffness(bearing)
    p[L.P_POCKET_DAMPING] = options.pocket_damping_s_m
    p[L.P_POCKET_FRICTION] = options.pocket_friction
    p[L.P_FRICTION_REG_SPEED] = options.friction_regularisation_m_s
    p[L.P_GUIDE] = GUIDE_CODES[bearing.cage.guided_on]
    p[L.P_GUIDE_CLEARANCE] = bearing.cage.guide_clearance_m
    # Land contact: a line contact ~0.3·D long, linear stiffness (π/4)·E'·L.
    e_prime = 1.0 / compliance(bearing.materials.cage, bearing.materials.outer_ring)
    k_guide = 0.25 * math.pi * e_prime * 0.3 * d
    p[L.P_GUIDE_STIFFNESS] = k_guide
    p[L.P_GUIDE_DAMPING] = 2.0 * options.guide_damping_ratio * math.sqrt(k_guide * cage.mass_kg)
    p[L.P_GUIDE_FRICTION] = options.guide_friction
    p[L.P_GUIDE_RADIUS] = cage.guide_radius_m
    set_filter_parameters(p, fs_hz, channels)
    p[L.P_PIT_BALL] = -1.0
    p[L.P_SPALL:L.P_SPALL + L.SPALL_SIZE] = _spall_params(bearing, race_spall)
    if ball_defect is not None:
        _pit_params(bearing, ball_defect, p)
    z = g.balls
    p[L.P_POCKET_AZIMUTH:L.P_POCKET_AZIMUTH + z] = quasistatic.azimuth_rad
    p[L.P_POCKET_AZIMUTH + z:L.P_POCKET_AZIMUTH + 2 * z] = np.cos(quasistatic.azimuth_rad)
    p[L.P_POCKET_AZIMUTH + 2 * z:L.P_POCKET_AZIMUTH + 3 * z] = np.sin(quasistatic.azimuth_rad)
    nodes, weights = strip_quadrature(options.strips)
    base = L.N_SCALAR_PARAMS + 3 * z
    p[base:base + options.strips] = nodes
    p[base + options.strips:base + 2 * options.strips] = weights
    p[L.P_STRIP_SERIES:L.P_STRIP_SERIES + 2 * L.STRIP_SERIES_TERMS] = strip_moment_series(
        nodes, weights)
    _lubricant_params(bearing, options, duration_s, p)
    return p


def _speed_params(profile: SpeedProfile, start_s: float, record_s: float, tail: int,
                  p: np.ndarray) -> None:
    """The P_SPEED_* slots (and a sampled profile's tail at ``tail``); P_SHAFT_SPEED holds the
    profile's speed at τ <= 0 already."""
    p[L.P_SPEED_PROFILE] = SPEED_PROFILE_CODES[profile.kind]
    p[L.P_SPEED_START_TIME] = start_s
    p[L.P_SPEED_TAIL] = tail
    if profile.kind == "ramp":
        if not record_s > 0.0:
            raise InputError(f"speed_profile: a ramp runs over the record, which must be longer "
                             f"than 0 s (got {record_s!r})")
        p[L.P_SPEED_END] = rpm_to_rad_s(profile.end_rpm)
        p[L.P_SPEED_DURATION] = record_s
    elif profile.kind == "sine":
        p[L.P_SPEED_AMPLITUDE] = rpm_to_rad_s(profile.amplitude_rpm)
        p[L.P_SPEED_FREQUENCY] = profile.frequency_hz
    elif profile.kind == "samples":
        n = len(profile.times_s)
        p[L.P_SPEED_SAMPLES] = n
        p[tail:tail + n] = profile.times_s
        p[tail + n:tail + 2 * n] = rpm_to_rad_s(np.asarray(profile.speeds_rpm))


def _pit_params(bearing: Bearing, defect: BallDefect, p: np.ndarray) -> None:
    g = bearing.geometry
    if not (isinstance(defect.ball, int) and 0 <= defect.ball < g.balls):
        raise InputError(f"ball defect ball: must be an index in [0, {g.balls - 1}] "
                         f"(got {defect.ball!r})")
    if not (0.0 < defect.diameter_m < g.ball_diameter_m):
        raise InputError(f"ball defect diameter_m: must be in (0, D = {g.ball_diameter_m}) "
                         f"(got {defect.diameter_m!r})")
    direction = np.asarray(defect.direction, dtype=float)
    norm = float(np.linalg.norm(direction))
    if direction.shape != (3,) or not np.isfinite(norm) or norm == 0.0:
        raise InputError(f"ball defect direction: must be a non-zero 3-vector "
                         f"(got {defect.direction!r})")
    p[L.P_PIT_BALL] = defect.ball
    pit = np.zeros(L.PIT_SIZE)
    pit[L.PIT_ACTIVE] = 1.0
    pit[L.PIT_DIRECTION:L.PIT_DIRECTION + 3] = direction / norm
    pit[L.PIT_HALF_ANGLE] = math.asin(defect.diameter_m / g.ball_diameter_m)
    pit[L.PIT_RIM_POINTS] = defect.rim_points
    p[L.P_PIT:L.P_PIT + L.PIT_SIZE] = pit


def _spall_params(bearing: Bearing, spall: RaceSpall | None) -> np.ndarray:
    out = np.zeros(L.SPALL_SIZE)
    out[L.SPALL_RACE] = -1.0
    if spall is None:
        return out
    g = bearing.geometry
    a0 = g.contact_angle_rad
    half_d = 0.5 * g.ball_diameter_m
    inner = spall.race == "inner"
    track_radius = 0.5 * g.pitch_diameter_m + (-1.0 if inner else 1.0) * half_d * math.cos(a0)
    f = g.inner_groove_factor if inner else g.outer_groove_factor
    out[L.SPALL_RACE] = L.RACE_INNER if inner else L.RACE_OUTER
    out[L.SPALL_AZIMUTH] = math.radians(spall.azimuth_deg)
    out[L.SPALL_HALF_ANGLE] = 0.5 * spall.length_m / track_radius
    out[L.SPALL_HALF_WIDTH_ANGLE] = 0.5 * spall.width_m / (f * g.ball_diameter_m)
    out[L.SPALL_DEPTH] = spall.depth_m
    # Nominal contact direction, ball centre -> contact, in the azimuthal plane.
    sign = -1.0 if inner else 1.0
    out[L.SPALL_NOMINAL_X] = sign * math.sin(a0)
    out[L.SPALL_NOMINAL_R] = sign * math.cos(a0)
    out[L.SPALL_TRACK_RADIUS] = track_radius
    out[L.SPALL_MARGIN_ANGLE] = half_d / track_radius
    reach = out[L.SPALL_HALF_ANGLE] + out[L.SPALL_MARGIN_ANGLE] + SPALL_REACH_WIDENING
    out[L.SPALL_REACH_COS] = math.cos(reach) if reach < math.pi else -2.0
    followed = reach + SPALL_LOG_MARGIN
    out[L.SPALL_LOG_COS] = math.cos(followed) if followed < math.pi else -2.0
    return out


def initial_state(bearing: Bearing, operating: OperatingPoint, params: np.ndarray,
                  quasistatic: QuasiStaticResult,
                  ball_defect: BallDefect | None = None) -> np.ndarray:
    """State at t = 0 from the quasi-static solution and the race-control kinematics.

    Balls sit at their quasi-static positions, orbit with the cage (the load-weighted mean of
    the balls' ω_m) and spin at their own ω_R about an axis at β to the bearing axis; the
    housing sits at its static deflection under the radial load, and every body is shifted with
    it; the cage is centred and turns at the mean orbital speed; the filters of the channels
    that ``params`` records start at rest at their inputs' initial values.
    """
    g = bearing.geometry
    z = g.balls
    channels = filtered_channels(params)
    y = np.zeros(L.state_size(z, len(channels)))
    shift_z = -quasistatic.radial_load_n / bearing.housing.stiffness_n_m
    u = quasistatic.ring_displacement_m
    y[L.S_RING_POS:L.S_RING_POS + 3] = [u[0], u[1], u[2] + shift_z]
    y[L.S_HOUSING_POS + 1] = shift_z
    kin = quasistatic.kinematics
    weight = quasistatic.load_inner_n + quasistatic.load_outer_n
    omega_cage = float(np.sum(weight * kin.orbital_speed_rad_s) / np.sum(weight))
    y[L.S_CAGE_POS:L.S_CAGE_POS + 3] = [float(np.mean(quasistatic.ball_axial_m)), 0.0, shift_z]
    y[L.S_CAGE_QUAT] = 1.0
    y[L.S_CAGE_OMEGA] = omega_cage
    for j in range(z):
        psi = quasistatic.azimuth_rad[j]
        e_r = np.array([0.0, -math.sin(psi), math.cos(psi)])
        e_t = np.array([0.0, -math.cos(psi), -math.sin(psi)])  # e_x × e_r
        o = L.S_BALLS + L.BALL_STRIDE * j
        pos = quasistatic.ball_axial_m[j] * np.array([1.0, 0.0, 0.0]) + (
            quasistatic.ball_radial_m[j] * e_r)
        y[o + L.B_POS:o + L.B_POS + 3] = pos + np.array([0.0, 0.0, shift_z])
        y[o + L.B_VEL:o + L.B_VEL + 3] = omega_cage * quasistatic.ball_radial_m[j] * e_t
        if ball_defect is not None and ball_defect.ball == j:
            y[o + L.B_QUAT:o + L.B_QUAT + 4] = unit_attitude(ball_defect.attitude)
        else:
            y[o + L.B_QUAT] = 1.0
        beta = kin.attitude_angle_rad[j]
        spin = kin.spin_speed_rad_s[j]
        # In the orbiting frame the ball spins backwards about an axis tilted by β outwards.
        omega = np.array([omega_cage - spin * math.cos(beta), 0.0, 0.0]) + (
            spin * math.sin(beta) * e_r)
        y[o + L.B_OMEGA:o + L.B_OMEGA + 3] = omega
    # Filters at rest at their inputs' initial values: the housing sits at z = shift_z.
    for slot, ch in enumerate(channels):
        set_at_rest(y, z, slot, shift_z if ch == L.CHANNEL_Z_DISP else 0.0)
    return y


def state_tolerances(bearing: Bearing, scale: float = 1.0,
                     channels: Sequence[int] = L.ALL_CHANNELS) -> np.ndarray:
    """Absolute tolerances per state component, sized to each quantity's physics [state units].

    Positions to 1e-10 m (contact approaches are 1e-6 to 1e-5 m), velocities to 1e-6 m/s,
    angular velocities to 1e-4 rad/s, quaternions to 1e-9, filter states to a fraction of their
    channel's typical level. ``scale`` multiplies them all (with rtol, for convergence studies).
    ``channels`` are the filtered channels in slot order, as given to :func:`build_parameters`.
    """
    z = bearing.geometry.balls
    atol = np.empty(L.state_size(z, len(channels)))
    atol[L.S_RING_POS:L.S_RING_POS + 3] = 1e-10
    atol[L.S_RING_VEL:L.S_RING_VEL + 3] = 1e-6
    atol[L.S_HOUSING_POS:L.S_HOUSING_POS + 2] = 1e-11
    atol[L.S_HOUSING_VEL:L.S_HOUSING_VEL + 2] = 1e-7
    atol[L.S_CAGE_POS:L.S_CAGE_POS + 3] = 1e-10
    atol[L.S_CAGE_VEL:L.S_CAGE_VEL + 3] = 1e-6
    atol[L.S_CAGE_QUAT:L.S_CAGE_QUAT + 4] = 1e-9
    atol[L.S_CAGE_OMEGA:L.S_CAGE_OMEGA + 3] = 1e-4
    atol[L.S_RING_ANGLE] = 1e-9
    channel_atol = {L.CHANNEL_Y_DISP: 1e-11, L.CHANNEL_Z_DISP: 1e-11, L.CHANNEL_Y_VEL: 1e-7,
                    L.CHANNEL_Z_VEL: 1e-7, L.CHANNEL_Y_ACCEL: 1e-4, L.CHANNEL_Z_ACCEL: 1e-4}
    for slot, ch in enumerate(channels):
        base = L.filter_offset(z, slot)
        atol[base:base + L.FILTER_ORDER] = channel_atol[ch]
    for j in range(z):
        o = L.S_BALLS + L.BALL_STRIDE * j
        atol[o + L.B_POS:o + L.B_POS + 3] = 1e-10
        atol[o + L.B_VEL:o + L.B_VEL + 3] = 1e-6
        atol[o + L.B_QUAT:o + L.B_QUAT + 4] = 1e-9
        atol[o + L.B_OMEGA:o + L.B_OMEGA + 3] = 1e-4
    return atol * scale
