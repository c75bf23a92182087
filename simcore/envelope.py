"""Envelope analysis of bearing vibration: band-pass, squared envelope, its spectrum, kurtogram.

This is the project's one implementation of the classic bearing-diagnostics chain (Randall &
Antoni, "Rolling element bearing diagnostics — a tutorial", MSSP 25, 2011, Sects. 3-4):

1. choose a frequency band where the fault impacts excite a structural resonance, usually with
   the fast kurtogram (:func:`fast_kurtogram`, :func:`best_band_hz`; Antoni, "Fast computation
   of the kurtogram for the detection of transient faults", MSSP 21, 2007);
2. band-pass the signal to it (:func:`bandpass`);
3. form the squared envelope |x + j·H[x]|² (:func:`squared_envelope`);
4. take its amplitude spectrum (:func:`envelope_spectrum`) and look for lines at the fault
   frequencies (:func:`peak_near`, :func:`line_to_median_ratio`).

Every signal function works along the last axis of a 1-D array (one record) or a 2-D array
(records × samples), except the kurtogram, which analyses one record. Invalid arguments raise
:class:`simcore.errors.InputError` (a :class:`ValueError`) whose message names the argument and
the legal range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import signal as sps

from simcore.errors import InputError

DEFAULT_BANDPASS_ORDER = 4
"""Butterworth prototype order of :func:`bandpass` (the band-pass itself has twice this order,
and the forward-backward pass squares its magnitude response)."""

DEFAULT_TOLERANCE = 0.02
"""Default relative half-width of the search window of :func:`peak_near` [-]: ±2 % covers the
slip of rolling elements (typically 1-2 %) around the kinematic fault frequency."""

DEFAULT_MEDIAN_WIDTH_HZ = 50.0
"""Default full width of the window of :func:`line_to_median_ratio` [Hz]."""

MIN_MEDIAN_BINS = 8
"""Fewest spectral lines the median window of :func:`line_to_median_ratio` may hold [-]."""

BAND_EDGE_MARGIN = 1e-3
"""Margin kept by :func:`best_band_hz` between a band edge and 0 Hz or the Nyquist frequency,
as a fraction of the Nyquist frequency [-] (a Butterworth band-pass needs 0 < low < high <
Nyquist)."""

KURTOGRAM_MIN_SAMPLES_LOG2 = 7
"""Antoni's (2007) rule: ``max_level <= log2(n_samples) - 7``, so that the narrowest band still
holds enough spectral lines (>= 2**6, i.e. 2**7 envelope samples here) for a usable kurtosis
estimate."""

INTERPOLATIONS = ("log", "linear", "hann", "none")


# --------------------------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------------------------


def _as_signal(signal, name: str = "signal", ndims: tuple[int, ...] = (1, 2)) -> np.ndarray:
    """Return ``signal`` as a float64 array after checking its dimensions and finiteness."""
    arr = np.asarray(signal)
    if np.iscomplexobj(arr):
        raise InputError(f"{name}: must be real-valued (got a complex array)")
    try:
        arr = arr.astype(np.float64, copy=False)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: must be a real numeric array (got dtype {arr.dtype})") from exc
    if arr.ndim not in ndims:
        legal = " or ".join(f"{d}-D" for d in ndims)
        shape = "(samples,)" if ndims == (1,) else "(samples,) or (records, samples)"
        raise InputError(f"{name}: must be {legal}, shape {shape} (got {arr.ndim}-D, shape "
                         f"{arr.shape})")
    if arr.shape[-1] < 2:
        raise InputError(f"{name}: needs at least 2 samples along the last axis "
                         f"(got {arr.shape[-1]})")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name}: must be finite (got {np.count_nonzero(~np.isfinite(arr))} "
                         "NaN or infinite values)")
    return arr


def _check_sample_rate(sample_rate_hz) -> float:
    try:
        fs = float(sample_rate_hz)
    except (TypeError, ValueError) as exc:
        raise InputError(f"sample_rate_hz: must be a number > 0 [Hz] (got {sample_rate_hz!r})"
                         ) from exc
    if not (math.isfinite(fs) and fs > 0.0):
        raise InputError(f"sample_rate_hz: must be finite and > 0 [Hz] (got {sample_rate_hz!r})")
    return fs


def _check_band(band_hz, fs: float) -> tuple[float, float]:
    nyquist = 0.5 * fs
    try:
        low, high = (float(v) for v in band_hz)
    except (TypeError, ValueError) as exc:
        raise InputError(f"band_hz: must be a pair (low_hz, high_hz) with 0 < low < high < "
                         f"{nyquist:g} Hz (got {band_hz!r})") from exc
    if not (math.isfinite(low) and math.isfinite(high)
            and 0.0 < low < nyquist and 0.0 < high < nyquist):
        raise InputError(f"band_hz: both edges must lie in (0, {nyquist:g}) Hz, i.e. between 0 "
                         f"and half of sample_rate_hz = {fs:g} Hz (got ({low:g}, {high:g}))")
    if not low < high:
        raise InputError(f"band_hz: low edge must be < high edge, 0 < low < high < {nyquist:g} "
                         f"Hz (got ({low:g}, {high:g}))")
    return low, high


def _check_order(order) -> int:
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or not 1 <= order <= 20:
        raise InputError(f"order: must be an integer in [1, 20] (got {order!r})")
    return int(order)


# --------------------------------------------------------------------------------------------
# band-pass, squared envelope and its spectrum
# --------------------------------------------------------------------------------------------


def bandpass(signal, sample_rate_hz: float, band_hz: tuple[float, float],
             order: int = DEFAULT_BANDPASS_ORDER) -> np.ndarray:
    """Zero-phase Butterworth band-pass along the last axis.

    The filter is designed with ``scipy.signal.butter(order, band_hz, "bandpass",
    output="sos")`` and applied forward and backward with ``scipy.signal.sosfiltfilt``
    (odd-extension padding, scipy's default length), so the result has no phase shift and
    magnitude response |H(f)|² (-6 dB at the band edges).

    Parameters
    ----------
    signal : array_like
        Real signal, shape ``(samples,)`` or ``(records, samples)`` [any unit].
    sample_rate_hz : float
        Sampling rate [Hz].
    band_hz : tuple of float
        Pass band ``(low_hz, high_hz)`` [Hz], with ``0 < low_hz < high_hz < sample_rate_hz/2``.
    order : int, optional
        Butterworth prototype order [-], 1-20 (the band-pass has twice this order).

    Returns
    -------
    numpy.ndarray
        Filtered signal, same shape as ``signal``, float64 [unit of ``signal``].

    Raises
    ------
    InputError
        If ``signal`` is not a finite real 1-D/2-D array, is shorter than the filter's padding,
        or ``sample_rate_hz``, ``band_hz`` or ``order`` is out of range.
    """
    x = _as_signal(signal)
    fs = _check_sample_rate(sample_rate_hz)
    band = _check_band(band_hz, fs)
    order = _check_order(order)
    sos = sps.butter(order, band, btype="bandpass", fs=fs, output="sos")
    # sosfiltfilt's default padding length (scipy.signal._filter_design / _signaltools).
    n_zeros = min(int(np.sum(sos[:, 2] == 0)), int(np.sum(sos[:, 5] == 0)))
    padlen = 3 * (2 * len(sos) + 1 - n_zeros)
    if x.shape[-1] <= padlen:
        raise InputError(f"signal: needs more than {padlen} samples along the last axis for a "
                         f"band-pass of order {order} (got {x.shape[-1]})")
    return sps.sosfiltfilt(sos, x, axis=-1)


def squared_envelope(signal, sample_rate_hz: float,
                     band_hz: tuple[float, float] | None = None,
                     order: int = DEFAULT_BANDPASS_ORDER) -> np.ndarray:
    """Squared envelope |x + j·H[x]|² along the last axis, optionally after a band-pass.

    Parameters
    ----------
    signal : array_like
        Real signal, shape ``(samples,)`` or ``(records, samples)`` [u].
    sample_rate_hz : float
        Sampling rate [Hz].
    band_hz : tuple of float, optional
        If given, first apply :func:`bandpass` with this pass band ``(low_hz, high_hz)`` [Hz].
    order : int, optional
        Butterworth prototype order of the band-pass [-].

    Returns
    -------
    numpy.ndarray
        Squared magnitude of the analytic signal (``scipy.signal.hilbert``), same shape as
        ``signal`` [u²]. For x = A·(1 + m·cos 2πf_m t)·cos 2πf_c t with f_m ≪ f_c it is
        A²·(1 + m·cos 2πf_m t)².
    """
    x = _as_signal(signal)
    fs = _check_sample_rate(sample_rate_hz)
    if band_hz is not None:
        x = bandpass(x, fs, band_hz, order=order)
    analytic = sps.hilbert(x, axis=-1)
    return analytic.real ** 2 + analytic.imag ** 2


def envelope_spectrum(signal, sample_rate_hz: float,
                      band_hz: tuple[float, float] | None = None, *,
                      window: str | tuple = "hann", detrend: bool = True,
                      nfft: int | None = None,
                      order: int = DEFAULT_BANDPASS_ORDER) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum of the squared envelope (Randall & Antoni 2011, Sect. 3.3).

    The squared envelope e(t) (:func:`squared_envelope`) has its mean removed (if ``detrend``),
    is multiplied by the window w[n] and Fourier transformed (zero-padded to ``nfft``).

    Normalisation ("peak amplitude", corrected for the window's coherent gain): ::

        amplitude[k] = c_k · |Σ_n w[n]·e[n]·exp(-2πj·k·n/nfft)| / Σ_n w[n],

    with c_k = 2, except c_k = 1 at 0 Hz and (for even ``nfft``) at the Nyquist frequency. A
    component a·cos(2πf t + φ) of the squared envelope whose frequency falls on a bin therefore
    reads ``a``; between bins the window's scalloping lowers it (Hann: by up to 15 % half-way),
    which :func:`peak_near`'s interpolation largely restores. Example: for the amplitude-
    modulated carrier x = A·(1 + m·cos 2πf_m t)·cos 2πf_c t (f_m ≪ f_c) the squared envelope is
    A²·(1 + m²/2 + 2m·cos 2πf_m t + (m²/2)·cos 4πf_m t), so the line at f_m has amplitude
    2·m·A² and the one at 2f_m has m²·A²/2.

    Parameters
    ----------
    signal : array_like
        Real signal, shape ``(samples,)`` or ``(records, samples)`` [u].
    sample_rate_hz : float
        Sampling rate [Hz].
    band_hz : tuple of float, optional
        Band-pass ``(low_hz, high_hz)`` [Hz] applied before demodulation; ``None`` demodulates
        the full band.
    window : str or tuple, optional
        Window specification for ``scipy.signal.get_window`` (periodic form); ``"boxcar"``
        for none.
    detrend : bool, optional
        Remove the mean of the squared envelope of each record before windowing (otherwise its
        DC line leaks into the lowest bins).
    nfft : int, optional
        FFT length [samples], >= the record length (zero padding); default the record length.
    order : int, optional
        Butterworth prototype order of the band-pass [-].

    Returns
    -------
    frequencies_hz : numpy.ndarray
        Frequencies of the lines, shape ``(nfft//2 + 1,)`` [Hz], spacing
        ``sample_rate_hz/nfft``.
    amplitude : numpy.ndarray
        Line amplitudes, shape ``(nfft//2 + 1,)`` or ``(records, nfft//2 + 1)`` [u²].
    """
    fs = _check_sample_rate(sample_rate_hz)
    env = squared_envelope(signal, fs, band_hz, order=order)
    n = env.shape[-1]
    if nfft is None:
        nfft = n
    if isinstance(nfft, bool) or not isinstance(nfft, int | np.integer) or nfft < n:
        raise InputError(f"nfft: must be an integer >= the record length {n} (got {nfft!r})")
    nfft = int(nfft)
    try:
        w = sps.get_window(window, n, fftbins=True)
    except (TypeError, ValueError) as exc:
        raise InputError(f"window: not a scipy.signal.get_window specification "
                         f"(got {window!r}: {exc})") from exc
    coherent_gain = float(np.sum(w))
    if not coherent_gain > 0.0:
        raise InputError(f"window: must have a positive sum (got {window!r})")
    if detrend:
        env = env - env.mean(axis=-1, keepdims=True)
    spectrum = np.fft.rfft(env * w, n=nfft, axis=-1)
    scale = np.full(spectrum.shape[-1], 2.0 / coherent_gain)
    scale[0] = 1.0 / coherent_gain
    if nfft % 2 == 0:
        scale[-1] = 1.0 / coherent_gain
    amplitude = np.abs(spectrum) * scale
    frequencies_hz = np.fft.rfftfreq(nfft, d=1.0 / fs)
    return frequencies_hz, amplitude


# --------------------------------------------------------------------------------------------
# spectral lines
# --------------------------------------------------------------------------------------------


def _check_spectrum(frequencies_hz, amplitude) -> tuple[np.ndarray, np.ndarray, float]:
    f = np.asarray(frequencies_hz, dtype=np.float64)
    if f.ndim != 1 or f.size < 3:
        raise InputError(f"frequencies_hz: must be 1-D with at least 3 lines "
                         f"(got shape {f.shape})")
    df = f[1] - f[0]
    if not (np.all(np.isfinite(f)) and df > 0.0
            and np.allclose(np.diff(f), df, rtol=1e-9, atol=0.0)):
        raise InputError("frequencies_hz: must be finite, increasing and uniformly spaced "
                         "(as returned by envelope_spectrum)")
    a = _as_signal(amplitude, name="amplitude")
    if a.shape[-1] != f.size:
        raise InputError(f"amplitude: last axis must have len(frequencies_hz) = {f.size} lines "
                         f"(got shape {a.shape})")
    return f, a, float(df)


def _check_target(target_hz, batch_shape: tuple[int, ...]) -> np.ndarray:
    t = np.asarray(target_hz, dtype=np.float64)
    try:
        t = np.broadcast_to(t, batch_shape)
    except ValueError as exc:
        raise InputError(f"target_hz: must be a scalar or one value per record, shape "
                         f"{batch_shape} (got shape {t.shape})") from exc
    if not (np.all(np.isfinite(t)) and np.all(t > 0.0)):
        raise InputError("target_hz: must be finite and > 0 [Hz]")
    return t


def _as_output(value: np.ndarray):
    return float(value) if value.ndim == 0 else value


def _peak(f: np.ndarray, a: np.ndarray, df: float, t: np.ndarray, tolerance: float,
          interpolation: str) -> tuple[np.ndarray, np.ndarray]:
    """Vectorised core of :func:`peak_near`; ``a`` is (..., lines), ``t`` is (...)."""
    n_lines = f.size
    lo = t * (1.0 - tolerance)
    hi = t * (1.0 + tolerance)
    in_window = (f >= lo[..., None]) & (f <= hi[..., None])
    # The line nearest the target always belongs to the window, however small the tolerance.
    nearest = np.clip(np.rint((t - f[0]) / df).astype(np.int64), 0, n_lines - 1)
    np.put_along_axis(in_window, nearest[..., None], True, axis=-1)
    k = np.argmax(np.where(in_window, a, -np.inf), axis=-1)
    y0 = np.take_along_axis(a, k[..., None], axis=-1)[..., 0]
    if interpolation == "none":
        return f[k], y0
    km = np.clip(k - 1, 0, n_lines - 1)
    kp = np.clip(k + 1, 0, n_lines - 1)
    ym = np.take_along_axis(a, km[..., None], axis=-1)[..., 0]
    yp = np.take_along_axis(a, kp[..., None], axis=-1)[..., 0]
    # Interpolate only at an interior local maximum.
    ok = (k > 0) & (k < n_lines - 1) & (y0 >= ym) & (y0 >= yp) & (y0 > 0.0)
    if interpolation == "hann":
        return _hann_interpolation(f[k], y0, ym, yp, ok, df)
    if interpolation == "log":
        tiny = np.finfo(np.float64).tiny
        ym, y0i, yp = (np.log(np.maximum(v, tiny)) for v in (ym, y0, yp))
    else:
        y0i = y0
    curvature = ym - 2.0 * y0i + yp
    ok &= curvature < 0.0  # a parabola opening downwards
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = np.where(ok, 0.5 * (ym - yp) / np.where(ok, curvature, -1.0), 0.0)
    delta = np.clip(delta, -0.5, 0.5)
    y_peak = y0i - 0.25 * (ym - yp) * delta
    if interpolation == "log":
        y_peak = np.exp(y_peak)
    return f[k] + delta * df, np.where(ok, y_peak, y0)


def _hann_interpolation(f0: np.ndarray, y0: np.ndarray, ym: np.ndarray, yp: np.ndarray,
                        ok: np.ndarray, df: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact two-line interpolation for a Hann-windowed isolated line (Grandke 1983).

    With the larger neighbour at ±1 bin and α = its amplitude / the peak's, the line lies at
    δ = ±(2α - 1)/(α + 1) bins, and the Hann kernel |W(δ)| = sinc(δ)/(1 - δ²) gives the
    amplitude y0/|W(δ)|.
    """
    right = yp >= ym
    with np.errstate(divide="ignore", invalid="ignore"):
        alpha = np.where(ok, np.where(right, yp, ym) / np.where(ok, y0, 1.0), 0.0)
    delta = np.where(ok, np.clip((2.0 * alpha - 1.0) / (alpha + 1.0), 0.0, 0.5), 0.0)
    kernel = np.sinc(delta) / (1.0 - delta ** 2)
    return f0 + np.where(right, delta, -delta) * df, y0 / kernel


def peak_near(frequencies_hz, amplitude, target_hz, tolerance: float = DEFAULT_TOLERANCE, *,
              interpolation: str = "log"):
    """Largest spectral line within ±``tolerance`` (relative) of a target frequency.

    The search window is ``[target_hz·(1 - tolerance), target_hz·(1 + tolerance)]`` and always
    includes the line nearest the target. If the largest line in it is a local maximum of the
    spectrum, its neighbours refine the frequency and amplitude below the bin spacing:

    - ``"log"`` (default, any window): parabola through the log amplitudes of the three lines.
      For a Hann-windowed isolated line (measured) the frequency error stays below 0.016 bin
      and the amplitude is high by at most 3.8 % (at ±0.5 bin; 1.5 % at ±0.3 bin), against up
      to 15 % too low without interpolation (scalloping);
    - ``"linear"``: parabola through the amplitudes (cruder, for Hann: up to 0.053 bin, and
      up to 6.6 % too low);
    - ``"hann"``: exact for an isolated line of a Hann-windowed spectrum, the default of
      :func:`envelope_spectrum` (Grandke 1983, see ``_hann_interpolation``); wrong for other
      windows;
    - ``"none"``: the line's own bin frequency and amplitude.

    The interpolated offset is limited to ±0.5 bin.

    Parameters
    ----------
    frequencies_hz : array_like
        Uniformly spaced, increasing frequencies, shape ``(lines,)`` [Hz].
    amplitude : array_like
        Spectrum, shape ``(lines,)`` or ``(records, lines)`` [u].
    target_hz : float or array_like
        Target frequency [Hz], a scalar or one per record, shape ``(records,)``.
    tolerance : float, optional
        Relative half-width of the search window [-], in [0, 1).
    interpolation : {"log", "linear", "hann", "none"}, optional
        Sub-bin interpolation, see above.

    Returns
    -------
    frequency_hz : float or numpy.ndarray
        Frequency of the peak [Hz]; an array of shape ``(records,)`` for 2-D ``amplitude``.
    peak_amplitude : float or numpy.ndarray
        Its amplitude [u], same shape.
    """
    f, a, df = _check_spectrum(frequencies_hz, amplitude)
    t = _check_target(target_hz, a.shape[:-1])
    tolerance = _check_tolerance(tolerance)
    interpolation = _check_interpolation(interpolation)
    freq, amp = _peak(f, a, df, t, tolerance, interpolation)
    return _as_output(freq), _as_output(amp)


def _check_tolerance(tolerance) -> float:
    try:
        tol = float(tolerance)
    except (TypeError, ValueError) as exc:
        raise InputError(f"tolerance: must be a relative half-width in [0, 1) (got "
                         f"{tolerance!r})") from exc
    if not 0.0 <= tol < 1.0:
        raise InputError(f"tolerance: must be a relative half-width in [0, 1) (got {tol:g})")
    return tol


def _check_interpolation(interpolation) -> str:
    if interpolation not in INTERPOLATIONS:
        raise InputError(f"interpolation: must be one of {', '.join(INTERPOLATIONS)} "
                         f"(got {interpolation!r})")
    return interpolation


def line_to_median_ratio(frequencies_hz, amplitude, target_hz,
                         tolerance: float = DEFAULT_TOLERANCE, *,
                         median_width_hz: float = DEFAULT_MEDIAN_WIDTH_HZ,
                         interpolation: str = "log"):
    """Peak near a target frequency divided by the local median level of the spectrum.

    The peak is :func:`peak_near`'s; the local level is the median of all lines within
    ``median_width_hz/2`` of the peak frequency (clipped at the ends of the spectrum). The
    median ignores the few lines of the peak itself and of isolated neighbours (sidebands,
    harmonics) as long as the window spans many lines, so it estimates the noise floor; the
    ratio is ~1-2 for a healthy record and grows with the strength of a fault line.

    For a Gaussian (healthy) signal the lines of the envelope spectrum are approximately
    Rayleigh distributed, so the ratio of the largest of the ~2·tolerance·target/Δf lines in
    the search window to the median exceeds r with probability about
    N_window·exp(-ln 2·r²) (≈ 2e-5 per line at r = 4).

    Parameters
    ----------
    frequencies_hz : array_like
        Uniformly spaced, increasing frequencies, shape ``(lines,)`` [Hz].
    amplitude : array_like
        Spectrum, shape ``(lines,)`` or ``(records, lines)`` [u].
    target_hz : float or array_like
        Target frequency [Hz], a scalar or one per record, shape ``(records,)``.
    tolerance : float, optional
        Relative half-width of the peak search window [-], in [0, 1).
    median_width_hz : float, optional
        Full width of the window of the median, centred on the peak [Hz]; it must hold at
        least :data:`MIN_MEDIAN_BINS` lines.
    interpolation : {"log", "linear", "hann", "none"}, optional
        Peak interpolation, see :func:`peak_near`.

    Returns
    -------
    float or numpy.ndarray
        Line-to-median ratio [-]; an array of shape ``(records,)`` for 2-D ``amplitude``.
    """
    f, a, df = _check_spectrum(frequencies_hz, amplitude)
    t = _check_target(target_hz, a.shape[:-1])
    tolerance = _check_tolerance(tolerance)
    interpolation = _check_interpolation(interpolation)
    try:
        width = float(median_width_hz)
    except (TypeError, ValueError) as exc:
        raise InputError(f"median_width_hz: must be a number > 0 [Hz] (got "
                         f"{median_width_hz!r})") from exc
    if not (math.isfinite(width) and width > 0.0):
        raise InputError(f"median_width_hz: must be finite and > 0 [Hz] (got {width:g})")
    freq, amp = _peak(f, a, df, t, tolerance, interpolation)
    in_window = np.abs(f - freq[..., None]) <= 0.5 * width
    n_in = np.count_nonzero(in_window, axis=-1)
    if np.any(n_in < MIN_MEDIAN_BINS):
        raise InputError(f"median_width_hz: the median window must hold >= {MIN_MEDIAN_BINS} "
                         f"lines, i.e. be wider than ~{MIN_MEDIAN_BINS * df:g} Hz at this "
                         f"resolution of {df:g} Hz (got {width:g} Hz, {int(n_in.min())} lines)")
    median = np.nanmedian(np.where(in_window, a, np.nan), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = amp / median
    return _as_output(np.asarray(ratio))


# --------------------------------------------------------------------------------------------
# fast kurtogram
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Kurtogram:
    """Result of :func:`fast_kurtogram`.

    Attributes
    ----------
    levels : numpy.ndarray
        Decomposition level of each row of ``kurtosis``, shape ``(2·max_level,)`` [-]:
        0, 1, 1.585, 2, 2.585, ..., max_level. Level l has bands of width
        ``sample_rate_hz / 2**(l + 1)``.
    frequencies_hz : numpy.ndarray
        Centres of the columns of ``kurtosis``, shape ``(3·2**max_level,)`` [Hz]: a uniform
        grid of the finest (1/3-level) resolution, ``sample_rate_hz / (6·2**max_level)``.
    kurtosis : numpy.ndarray
        Spectral kurtosis map, shape ``(len(levels), len(frequencies_hz))`` [-]: each band's
        value repeated over the columns it covers.
    level : float
        Level of the band of largest kurtosis [-].
    centre_frequency_hz : float
        Centre frequency of that band [Hz].
    bandwidth_hz : float
        Its width [Hz].
    band_hz : tuple of float
        Its edges ``(low_hz, high_hz)`` [Hz]; the level-0 band is ``(0, sample_rate_hz/2)``,
        which :func:`best_band_hz` clips to legal band-pass edges.
    max_kurtosis : float
        Its kurtosis [-].
    """

    levels: np.ndarray
    frequencies_hz: np.ndarray
    kurtosis: np.ndarray
    level: float
    centre_frequency_hz: float
    bandwidth_hz: float
    band_hz: tuple[float, float]
    max_kurtosis: float


def _max_kurtogram_level(n_samples: int) -> int:
    return int(math.floor(math.log2(n_samples))) - KURTOGRAM_MIN_SAMPLES_LOG2


def fast_kurtogram(signal, sample_rate_hz: float, max_level: int | None = None) -> Kurtogram:
    """Fast kurtogram of one record (Antoni, MSSP 21, 2007): the band of most impulsive envelope.

    Bands follow Antoni's 1/3-binary tree: level k (k = 0, 1, ..., ``max_level``) cuts
    [0, fs/2] into 2**k equal bands and the intermediate level k + log2(3) - 1
    (k = 1, ..., ``max_level`` - 1) into 3·2**(k-1) bands. For each band the spectral kurtosis
    is that of its complex envelope c, K = <|c|⁴> / <|c|²>² - 2 (0 for Gaussian noise,
    Antoni's ``'kurt2'`` option).

    Construction (neither the original quasi-analytic FIR filter bank nor an STFT): the same
    tree is realised in the frequency domain. The record (mean removed) is transformed once with
    an FFT; the complex envelope of a band is the inverse FFT of the spectral lines inside the
    band (a brick-wall analytic filter, shifted to baseband), zero-padded by 2 so that it is
    sampled at twice the band's width, like the original's decimated coefficients. This keeps
    the tree's O(N log N) cost per level and is fully vectorised, and the bands partition the
    spectrum exactly: the original's 16-tap filters overlap their neighbours and leak, and an
    STFT would need a separate, overlapping-window transform per level. The price is the
    sinc-shaped (less compact) time response of a brick-wall filter, which slightly smears
    impacts in the narrowest bands, and circularity (the record wraps around).

    Parameters
    ----------
    signal : array_like
        One real record, shape ``(samples,)`` [u].
    sample_rate_hz : float
        Sampling rate [Hz].
    max_level : int, optional
        Deepest level [-], from 1 to ``floor(log2(samples)) - 7`` (Antoni's limit, so that the
        narrowest band keeps >= 64 spectral lines, 128 envelope samples); default that limit,
        capped at 8.

    Returns
    -------
    Kurtogram
        The map and the band of largest kurtosis (ties go to the coarser level, then to the
        lower frequency).
    """
    x = _as_signal(signal, ndims=(1,))
    fs = _check_sample_rate(sample_rate_hz)
    n = x.size
    limit = _max_kurtogram_level(n)
    if limit < 1:
        raise InputError(f"signal: the kurtogram needs at least "
                         f"{2 ** (KURTOGRAM_MIN_SAMPLES_LOG2 + 1)} samples (got {n})")
    if max_level is None:
        max_level = min(limit, 8)
    if (isinstance(max_level, bool) or not isinstance(max_level, int | np.integer)
            or not 1 <= max_level <= limit):
        raise InputError(f"max_level: must be an integer in [1, {limit}] for {n} samples "
                         f"(floor(log2(samples)) - {KURTOGRAM_MIN_SAMPLES_LOG2}) "
                         f"(got {max_level!r})")
    max_level = int(max_level)
    nyquist = 0.5 * fs
    spectrum = np.fft.rfft(x - x.mean())
    line_hz = np.fft.rfftfreq(n, d=1.0 / fs)

    # Rows: (level, number of bands), in Antoni's order 0, 1, 1.585, 2, ..., max_level.
    rows: list[tuple[float, int]] = [(0.0, 1)]
    for k in range(1, max_level + 1):
        rows.append((float(k), 2 ** k))
        if k < max_level:
            rows.append((k + math.log2(3.0) - 1.0, 3 * 2 ** (k - 1)))
    n_cols = 3 * 2 ** max_level
    kurtosis = np.empty((len(rows), n_cols))
    for i, (_, n_bands) in enumerate(rows):
        kurtosis[i] = np.repeat(_band_kurtosis(spectrum, line_hz, nyquist, n_bands),
                                n_cols // n_bands)

    levels = np.array([r[0] for r in rows])
    level, (low, high), k_max = _select_band(levels, kurtosis, nyquist,
                                             np.ones(len(rows), dtype=bool))
    return Kurtogram(
        levels=levels,
        frequencies_hz=(np.arange(n_cols) + 0.5) * (nyquist / n_cols),
        kurtosis=kurtosis,
        level=level,
        centre_frequency_hz=0.5 * (low + high),
        bandwidth_hz=high - low,
        band_hz=(low, high),
        max_kurtosis=k_max,
    )


def _row_bands(levels: np.ndarray) -> np.ndarray:
    """Number of bands of each level: 2**l, rounded (exactly 3·2**(k-1) at 1/3 levels)."""
    return np.rint(2.0 ** levels).astype(np.int64)


def _select_band(levels: np.ndarray, kurtosis: np.ndarray, nyquist: float,
                 allowed_rows: np.ndarray) -> tuple[float, tuple[float, float], float]:
    """Level, edges [Hz] and kurtosis of the largest entry of the map in the allowed rows.

    ``np.argmax`` returns the first maximum in row-major order, so ties go to the coarser
    level, then to the lower frequency.
    """
    masked = np.where(allowed_rows[:, None], kurtosis, -np.inf)
    i_best, j_best = np.unravel_index(int(np.argmax(masked)), masked.shape)
    n_bands = int(_row_bands(levels)[i_best])
    bandwidth = nyquist / n_bands
    band_index = j_best // (kurtosis.shape[1] // n_bands)
    low = float(band_index * bandwidth)
    return float(levels[i_best]), (low, low + bandwidth), float(kurtosis[i_best, j_best])


def _band_kurtosis(spectrum: np.ndarray, line_hz: np.ndarray, nyquist: float,
                   n_bands: int) -> np.ndarray:
    """Kurtosis of the complex envelope of each of ``n_bands`` equal bands of [0, nyquist].

    Line k belongs to band floor(f_k / bandwidth) (the Nyquist line to the last band), so the
    bands partition the spectrum. Bands are processed together: their lines are gathered into a
    (bands × lines-per-band) array (shorter bands padded with zeros) and inverse transformed at
    once with twofold zero padding.
    """
    bandwidth = nyquist / n_bands
    band_of_line = np.minimum((line_hz / bandwidth).astype(np.int64), n_bands - 1)
    counts = np.bincount(band_of_line, minlength=n_bands)
    starts = np.concatenate(([0], np.cumsum(counts)[:-1]))
    width = int(counts.max())
    gathered = np.zeros((n_bands, width), dtype=complex)
    position = np.arange(line_hz.size) - starts[band_of_line]
    gathered[band_of_line, position] = spectrum
    envelope = np.fft.ifft(gathered, n=2 * width, axis=-1)
    power = envelope.real ** 2 + envelope.imag ** 2
    # |c|² is a trigonometric polynomial of degree < width and |c|⁴ of degree < 2·width, so
    # their means over the 2·width samples equal the continuous-time means over the record:
    # the padding to a common length changes nothing.
    m2 = power.mean(axis=-1)
    m4 = (power ** 2).mean(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = np.where(m2 > 0.0, m4 / np.where(m2 > 0.0, m2, 1.0) ** 2 - 2.0, 0.0)
    return k


def best_band_hz(signal, sample_rate_hz: float, max_level: int | None = None, *,
                 min_bandwidth_hz: float | None = None) -> tuple[float, float]:
    """Band of the fast kurtogram's largest kurtosis, ready for :func:`bandpass`.

    Parameters
    ----------
    signal : array_like
        One real record, shape ``(samples,)`` [u].
    sample_rate_hz : float
        Sampling rate [Hz].
    max_level : int, optional
        Deepest kurtogram level [-], see :func:`fast_kurtogram`.
    min_bandwidth_hz : float, optional
        Ignore bands narrower than this [Hz] (e.g. about three times the highest fault
        frequency of interest, so that the band keeps the envelope's modulation sidebands);
        default no limit. If every band is narrower, only level 0 remains.

    Returns
    -------
    tuple of float
        ``(low_hz, high_hz)`` [Hz], clipped to [m, fs/2 - m] with m = ``BAND_EDGE_MARGIN``·fs/2,
        so that ``0 < low_hz < high_hz < sample_rate_hz/2``.
    """
    kurtogram = fast_kurtogram(signal, sample_rate_hz, max_level)
    nyquist = 0.5 * float(sample_rate_hz)
    low, high = kurtogram.band_hz
    if min_bandwidth_hz is not None:
        try:
            min_bw = float(min_bandwidth_hz)
        except (TypeError, ValueError) as exc:
            raise InputError(f"min_bandwidth_hz: must be a number >= 0 [Hz] (got "
                             f"{min_bandwidth_hz!r})") from exc
        if not (math.isfinite(min_bw) and min_bw >= 0.0):
            raise InputError(f"min_bandwidth_hz: must be finite and >= 0 [Hz] (got {min_bw:g})")
        bandwidths = nyquist / _row_bands(kurtogram.levels)
        allowed = bandwidths >= min_bw * (1.0 - 1e-12)
        allowed[0] = True
        _, (low, high), _ = _select_band(kurtogram.levels, kurtogram.kurtosis, nyquist, allowed)
    margin = BAND_EDGE_MARGIN * nyquist
    return float(max(low, margin)), float(min(high, nyquist - margin))
