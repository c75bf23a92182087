"""The bearing model run with one integration method against Dormand-Prince at rtol 1e-7:
the check that every method's test file shares (tests/test_rk23.py, tests/test_rosenbrock.py).
"""

from __future__ import annotations

import numpy as np

from simcore.bearing import load_bearing
from simcore.integrator import Status
from simcore.model import OperatingPoint
from simcore.simulate import simulate


def assert_bearing_agrees_with_dormand_prince(method: str, housing_rms_share: float | None):
    """Run the 6205 at 1797 rpm and 400 N for 4 ms from the quasi-static start with ``method``
    at the default tolerance and with Dormand-Prince at rtol 1e-7, and assert that they agree.

    The most loaded ball's inner contact load agrees within 1% of its mean: the tolerance's
    scale on the contact approach, 1e-8 m in about 1e-5 m, gives 0.1%; 1% leaves room for the
    start's transient, where the methods' steps differ most. With ``housing_rms_share`` the
    RMS of the difference of ``housing_z_accel`` (through the anti-alias filter: the output
    most sensitive to the step) must also stay below that share of the signal's RMS.

    Returns
    -------
    SimulationResult
        The run with ``method``, for the caller's own checks.
    """
    bearing = load_bearing("cwru_6205_de")
    op = OperatingPoint(1797.0, 0.0, 400.0)
    kw = dict(duration_s=0.004, settle_s=0.0, fs_hz=12000.0, channels=["housing_z_accel"])
    run = simulate(bearing, op, method=method, **kw)
    reference = simulate(bearing, op, method="dopri5", rtol=1e-7, **kw)
    assert run.status == Status.SUCCESS and run.method == method
    j = max(range(bearing.geometry.balls),
            key=lambda k: np.mean(reference.ball(k, "load_inner_n")))
    a = run.ball(j, "load_inner_n")
    b = reference.ball(j, "load_inner_n")
    assert np.mean(b) > 100.0  # a loaded ball (about 2.2·400 N / 9 at the bottom)
    assert np.max(np.abs(a - b)) < 0.01 * np.mean(b)
    if housing_rms_share is not None:
        ha = run.channel("housing_z_accel")
        hb = reference.channel("housing_z_accel")
        assert np.sqrt(np.mean((ha - hb) ** 2)) < housing_rms_share * np.sqrt(np.mean(hb**2))
    return run
