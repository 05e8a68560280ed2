"""Ride and validation metrics: RMS and peak, ISO 2631-1 Wk weighting and VDV, step-response
frequency and damping, transmissibility, measured-versus-simulated statistics, energy per cycle.

Pure functions on numpy arrays, SI units throughout (m, s, N, J, Hz). Every function refuses empty,
mismatched or non-finite input with a ``ValueError`` that names the argument. scipy is imported
inside the functions that need it.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from cosim.common.checks import finite_array, number, positive

# ISO 2631-1:1997 Table A.2, weighting Wk (vertical, z-axis): corner frequencies [Hz] and quality factors.
WK_F1, WK_F2 = 0.4, 100.0  # band limiting: high-pass and low-pass, 2nd-order Butterworth (Q = 1/sqrt 2)
WK_F3, WK_F4, WK_Q4 = 12.5, 12.5, 0.63  # acceleration-velocity transition
WK_F5, WK_Q5, WK_F6, WK_Q6 = 2.37, 0.91, 3.35, 0.91  # upward step
WK_MIN_FS = 250.0  # [Hz] lowest sample rate wk_filter accepts (2.5 x the 100 Hz band limit)


# --------------------------------------------------------------------------------------------------
# RMS and peak
# --------------------------------------------------------------------------------------------------

def rms(x) -> float:
    """Root mean square ``sqrt(mean(x^2))`` over all elements of ``x``, in the unit of ``x``."""
    arr = finite_array("rms", "x", x)
    return float(np.sqrt(np.mean(arr * arr)))


def peak(x) -> float:
    """Peak value ``max |x|`` over all elements of ``x``, in the unit of ``x``."""
    arr = finite_array("peak", "x", x)
    return float(np.max(np.abs(arr)))


# --------------------------------------------------------------------------------------------------
# ISO 2631-1 Wk weighting, weighted RMS, VDV
# --------------------------------------------------------------------------------------------------

def _wk_sections(w):
    """The four analog sections of Wk as (numerator, denominator) in descending powers of s.

    ``w(f)`` maps a corner frequency [Hz] to the angular frequency [rad/s] used in the section
    (``2 pi f`` for the analog filter, a prewarped value for the digital one). The upward step's
    gain ``(w5 / w6)^2`` is taken from the nominal corner frequencies either way, so the digital
    filter keeps the analog DC gain of that section exactly.
    """
    q = 1.0 / math.sqrt(2.0)
    w1, w2, w3, w4, w5, w6 = (w(f) for f in (WK_F1, WK_F2, WK_F3, WK_F4, WK_F5, WK_F6))
    gain_step = (WK_F5 / WK_F6) ** 2
    return (
        ([1.0, 0.0, 0.0], [1.0, w1 / q, w1 * w1]),  # Hh = s^2 / (s^2 + w1 s / Q1 + w1^2)
        ([0.0, 0.0, w2 * w2], [1.0, w2 / q, w2 * w2]),  # Hl = w2^2 / (s^2 + w2 s / Q2 + w2^2)
        ([0.0, 1.0 / w3, 1.0], [1.0 / (w4 * w4), 1.0 / (WK_Q4 * w4), 1.0]),  # Ht
        ([gain_step / (w5 * w5), gain_step / (WK_Q5 * w5), gain_step],
         [1.0 / (w6 * w6), 1.0 / (WK_Q6 * w6), 1.0]),  # Hs
    )


def wk_analog_response(f):
    """Complex frequency response ``Wk(j 2 pi f) = Hh Hl Ht Hs`` of the ISO 2631-1 weighting Wk.

    ``f`` [Hz], scalar or array (negative values give the conjugate). Source: ISO 2631-1:1997
    Annex A (same forms in ISO 8041), with s = j 2 pi f and w_i = 2 pi f_i:

    - band limiting: ``Hh = s^2 / (s^2 + w1 s / Q1 + w1^2)``, ``Hl = w2^2 / (s^2 + w2 s / Q2 + w2^2)``,
      f1 = 0.4 Hz, f2 = 100 Hz, Q1 = Q2 = 1/sqrt 2;
    - acceleration-velocity transition: ``Ht = (1 + s / w3) / (1 + s / (Q4 w4) + s^2 / w4^2)``,
      f3 = f4 = 12.5 Hz, Q4 = 0.63;
    - upward step: ``Hs = (1 + s / (Q5 w5) + s^2 / w5^2) / (1 + s / (Q6 w6) + s^2 / w6^2) (w5 / w6)^2``,
      f5 = 2.37 Hz, Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91 (gain (w5/w6)^2 = 0.50 below the step, 1 above).

    Dimensionless (weighted acceleration per acceleration). |Wk| = 0.482 at 1 Hz, 1.054 at 6.3 Hz.
    The standard's Table 3 lists |Wk| at the *nominal* one-third-octave frequencies (0.5, 0.63,
    0.8, 1, ... Hz): evaluate at those to reproduce it (at the exact 10^(n/10) frequencies the
    values differ by up to 2.5 %).
    """
    arr = np.asarray(f, dtype=float)
    s = 2j * np.pi * arr
    out = np.ones_like(s)
    for num, den in _wk_sections(lambda fc: 2.0 * math.pi * fc):
        out = out * (np.polyval(num, s) / np.polyval(den, s))
    return out[()] if out.ndim == 0 else out


def wk_filter(fs: float):
    """Digital Wk weighting at sample rate ``fs`` [Hz] as second-order sections (``scipy.signal.sosfilt``).

    Each of the four analog sections of :func:`wk_analog_response` is mapped by the bilinear
    transform with its corner frequencies prewarped, ``w = 2 fs tan(pi f / fs)``, so each section is
    exact at its own corners and the gains at DC are kept. The remaining error is the frequency
    compression near Nyquist: at fs = 1000 Hz |Wk| is within 0.25 % of the analog response up to
    31.5 Hz, -0.5 % at 50 Hz, -1.4 % at 80 Hz, -3.3 % at 100 Hz; at fs = 250 Hz within 0.4 % up to
    16 Hz but -4 % at 31.5 Hz and -26 % at 80 Hz. At fs = 1000 Hz the phase leads the analog one by
    0.5 mrad at 1 Hz, 5 mrad at 10 Hz and 14 mrad from 31.5 to 80 Hz. ``fs < 250`` Hz is refused: the 100 Hz band
    limit would fall at or beyond Nyquist. Returns an array of shape (4, 6).
    """
    from scipy import signal  # noqa: PLC0415 - keep the module import light

    fs = float(fs)
    if not (math.isfinite(fs) and fs >= WK_MIN_FS):
        raise ValueError(f"wk_filter: fs = {number(fs)} Hz; the Wk weighting needs fs >= {WK_MIN_FS:g} Hz "
                         f"(its band limit is {WK_F2:g} Hz)")
    sos = np.empty((4, 6))
    for row, (num, den) in enumerate(_wk_sections(lambda fc: 2.0 * fs * math.tan(math.pi * fc / fs))):
        bz, az = signal.bilinear(num, den, fs)
        bz = np.concatenate([np.zeros(3 - len(bz)), bz])
        az = np.concatenate([np.zeros(3 - len(az)), az])
        sos[row, :3], sos[row, 3:] = bz / az[0], az / az[0]
    return sos


def wk_weighted(a, fs: float) -> np.ndarray:
    """Wk-weighted acceleration history a_w [m/s^2] of the body acceleration ``a`` [m/s^2] sampled at ``fs`` [Hz].

    Causal filtering from rest (``scipy.signal.sosfilt`` with :func:`wk_filter`), as a measuring
    instrument started at the first sample: the start-up transient is part of the result. The
    0.4 Hz high-pass removes a constant offset only after a transient of a few seconds, so remove
    gravity or a static offset from ``a`` first.
    """
    from scipy import signal  # noqa: PLC0415

    arr = finite_array("wk_weighted", "a", a, ndim=1)
    return signal.sosfilt(wk_filter(fs), arr)


def weighted_rms(a, fs: float, weighting: bool = True) -> float:
    """Frequency-weighted RMS acceleration ``a_w = sqrt(mean(a_w(t)^2))`` [m/s^2] (ISO 2631-1 eq. 1).

    ``a`` is the vertical body acceleration [m/s^2] sampled at ``fs`` [Hz]; Wk-weighted by
    :func:`wk_weighted` (see there for the start-up transient) unless ``weighting=False``.
    """
    if weighting:
        return rms(wk_weighted(a, fs))
    positive("weighted_rms", "fs", fs)
    return rms(finite_array("weighted_rms", "a", a, ndim=1))


def vdv(a, fs: float, weighting: bool = True) -> float:
    """Vibration dose value ``VDV = (integral a_w(t)^4 dt)^(1/4)`` [m/s^1.75] (ISO 2631-1 eq. 7).

    ``a`` [m/s^2] sampled at ``fs`` [Hz]; the integral is the rectangle sum ``sum(a_w^4) / fs``
    over the whole record. Wk-weighted by :func:`wk_weighted` unless ``weighting=False``
    (then the unweighted dose of ``a`` itself).
    """
    fs_ = positive("vdv", "fs", fs)
    aw = wk_weighted(a, fs_) if weighting else finite_array("vdv", "a", a, ndim=1)
    return float((np.sum(aw ** 4) / fs_) ** 0.25)


# --------------------------------------------------------------------------------------------------
# Step response
# --------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class StepResponse:
    """Frequency, damping and size of a step response (see :func:`step_response_frequency`).

    Frequencies and damping ratio are NaN when the response has fewer than two extrema.
    """

    damped_frequency_Hz: float  # f_d = w_d / (2 pi)
    natural_frequency_Hz: float  # f_n = f_d / sqrt(1 - zeta^2)
    damping_ratio: float  # zeta
    final_value: float  # y_inf, in the unit of y
    overshoot: float  # peak excursion beyond y_inf in the step's direction / |y_inf - y_0| (0.25 = 25 %)
    initial_value: float  # y_0, the level before the step
    extrema: int  # extrema after the step that stand out of the noise (see step_response_frequency)
    settling_time: float  # [s] after t_step until y stays within 2 % of |y_inf - y_0| of y_inf; NaN if never
    fitted: bool  # True when frequency and damping come from the curve fit, False if from extrema or NaN


def _noise_sigma(y: np.ndarray) -> float:
    """Standard deviation of white noise on a smooth, finely sampled signal, from its 2nd differences."""
    if len(y) < 5:
        return 0.0
    d2 = np.diff(y, 2)
    return float(1.4826 * np.median(np.abs(d2 - np.median(d2))) / math.sqrt(6.0))


def step_response_frequency(t, y, t_step: float | None = None) -> StepResponse:
    """Damped and natural frequency, damping ratio, final value and overshoot of a step response.

    ``t`` [s] increasing, ``y`` the response (any unit); ``t_step`` [s] the time of the step
    (None: ``t[0]``, the record starts with the step). The initial value y_0 is the mean of y
    before ``t_step`` (``y[0]`` if there is no sample before it); only samples at ``t >= t_step``
    are analysed.

    Extrema are the maxima and minima of y after the step whose prominence exceeds both 1 % of
    the step size and 10 times the noise level (estimated from the second differences). With two
    or more, the half-period and the log decrement between them start a ``scipy.optimize.curve_fit``
    of ``y = y_inf + exp(-sigma tau) (a cos(w_d tau) + b sin(w_d tau))`` (= A exp(-zeta w_n tau)
    cos(w_d tau + phi)) over the samples from the first extremum on, tau the time since it; then
    ``zeta = sigma / sqrt(sigma^2 + w_d^2)``, ``f_n = w_d / (2 pi sqrt(1 - zeta^2))``. If the fit
    fails, the extrema estimates are returned with ``fitted=False``.

    With fewer than two extrema (overdamped, or settling at once) frequencies and damping are NaN;
    the final value is then the mean of the last 10 % of the record (assumed settled), and the
    overshoot is still reported.
    """
    from scipy.signal import find_peaks  # noqa: PLC0415 - heavy: loads with the first step fit

    ta, ya, y0 = _step_record(t, y, t_step)
    t_step = float(ta[0]) if t_step is None else t_step
    tail = ya[-max(3, len(ya) // 10):]
    y_inf = float(np.mean(tail))
    step = y_inf - y0
    if step == 0.0 or abs(step) <= 10.0 * _noise_sigma(ya):
        raise ValueError(f"step_response_frequency: no step in y (final {number(y_inf)} against initial {number(y0)})")
    threshold = max(0.01 * abs(step), 10.0 * _noise_sigma(ya))
    maxima, _ = find_peaks(ya, prominence=threshold)
    minima, _ = find_peaks(-ya, prominence=threshold)
    ext = np.sort(np.concatenate([maxima, minima]))
    fd = zeta = math.nan
    fitted = False
    if len(ext) >= 2:
        fd, zeta, fitted, y_fit = _fit_damped_oscillation(ta, ya, ext, y_inf)
        if fitted:
            y_inf, step = y_fit, y_fit - y0
    fn = fd / math.sqrt(1.0 - zeta * zeta) if math.isfinite(zeta) and zeta < 1.0 else math.nan
    direction = math.copysign(1.0, step)
    overshoot = max(0.0, float(np.max(direction * (ya - y_inf)))) / abs(step)
    settling = _settling_time(ta, ya, y_inf, step, t_step)
    return StepResponse(fd, fn, zeta, y_inf, overshoot, y0, int(len(ext)), settling, fitted)


def _step_record(t, y, t_step: float | None) -> tuple[np.ndarray, np.ndarray, float]:
    """The samples at ``t >= t_step`` and the initial value (the mean before the step)."""
    func = "step_response_frequency"
    t = finite_array(func, "t", t, min_size=8, ndim=1)
    y = finite_array(func, "y", y, min_size=8, ndim=1)
    if t.shape != y.shape:
        raise ValueError(f"{func}: t and y differ in length ({len(t)} and {len(y)})")
    if np.any(np.diff(t) <= 0.0):
        raise ValueError(f"{func}: t must increase strictly")
    if t_step is None:
        t_step = float(t[0])
    elif not (math.isfinite(t_step) and t[0] <= t_step < t[-1]):
        raise ValueError(f"{func}: t_step = {number(t_step)} s lies outside the record "
                         f"[{number(t[0])}, {number(t[-1])}) s")
    before = t < t_step
    y0 = float(np.mean(y[before])) if before.any() else float(y[0])
    ta, ya = t[~before], y[~before]
    if len(ta) < 8:
        raise ValueError(f"{func}: only {len(ta)} samples after t_step = {number(t_step)} s, needs at least 8")
    return ta, ya, y0


def _fit_damped_oscillation(ta, ya, ext, y_inf: float) -> tuple[float, float, bool, float]:
    """``(f_d, zeta, fitted, y_inf)`` from the extrema, refined by a damped-cosine fit where it converges."""
    from scipy import optimize  # noqa: PLC0415 - heavy: loads with the first step fit

    half_period = float(np.mean(np.diff(ta[ext])))
    wd0 = math.pi / half_period
    amp = np.abs(ya[ext] - y_inf)
    ratios = amp[:-1] / amp[1:]
    ratios = ratios[ratios > 1.0]
    delta = float(np.mean(np.log(ratios))) if len(ratios) else 0.05  # log decrement per half cycle
    zeta0 = delta / math.sqrt(math.pi ** 2 + delta ** 2)
    sigma0 = zeta0 * wd0 / math.sqrt(1.0 - zeta0 ** 2)
    tau = ta[ext[0]:] - ta[ext[0]]
    yf = ya[ext[0]:]

    def model(tt, c, a, b, sigma, wd):
        e = np.exp(-sigma * tt)
        return c + e * (a * np.cos(wd * tt) + b * np.sin(wd * tt))

    e0 = np.exp(-sigma0 * tau)
    basis = np.column_stack([np.ones_like(tau), e0 * np.cos(wd0 * tau), e0 * np.sin(wd0 * tau)])
    c0, a0, b0 = np.linalg.lstsq(basis, yf, rcond=None)[0]
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optimize.OptimizeWarning)  # the covariance is not used
            p, _ = optimize.curve_fit(model, tau, yf, p0=[c0, a0, b0, sigma0, wd0],
                                      bounds=([-np.inf, -np.inf, -np.inf, 0.0, 0.2 * wd0],
                                              [np.inf, np.inf, np.inf, 10.0 * wd0, 5.0 * wd0]))
    except (RuntimeError, ValueError):  # no convergence, or a start outside the bounds
        p = None
    if p is not None and np.all(np.isfinite(p)):
        c, sigma, wd = float(p[0]), float(p[3]), float(p[4])
        return wd / (2.0 * math.pi), sigma / math.hypot(sigma, wd), True, c
    return wd0 / (2.0 * math.pi), zeta0, False, y_inf


def _settling_time(ta, ya, y_inf: float, step: float, t_step: float) -> float:
    """Time from the step until y stays within 2 % of the step of its final value (NaN: never)."""
    outside = np.flatnonzero(np.abs(ya - y_inf) > 0.02 * abs(step))
    if len(outside) == 0:
        return 0.0
    if outside[-1] == len(ya) - 1:
        return math.nan
    return float(ta[outside[-1] + 1] - t_step)


# --------------------------------------------------------------------------------------------------
# Transmissibility
# --------------------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Transmissibility:
    """Estimated frequency response output/input (see :func:`transmissibility`)."""

    frequency_Hz: np.ndarray  # [Hz]
    H1: np.ndarray  # complex, Pxy / Pxx: output per input
    magnitude: np.ndarray  # |H1|
    coherence: np.ndarray  # |Pxy|^2 / (Pxx Pyy), 0..1

    @property
    def phase(self) -> np.ndarray:
        """Phase of H1 [rad], (-pi, pi]; negative when the output lags the input."""
        return np.angle(self.H1)


def transmissibility(t_or_fs, x_in, x_out, nperseg: int | None = None) -> Transmissibility:
    """H1 estimate of the frequency response from ``x_in`` to ``x_out`` (Welch averaging).

    ``t_or_fs`` is the sample rate [Hz] or a uniformly spaced time vector [s]. ``H1 = Pxy / Pxx``
    with ``Pxy = scipy.signal.csd(x_in, x_out)``, which averages ``conj(X_in) X_out``; so H1 is
    ``X_out / X_in`` (for a road input and body output, the transmissibility; phase negative when
    the output lags). H1 is unbiased by noise on the output, which lowers the coherence
    ``|Pxy|^2 / (Pxx Pyy)`` instead. Hann windows, 50 % overlap, constant detrend; ``nperseg``
    defaults to the largest power of two not above a quarter of the record (at least 7 averages).
    """
    from scipy import signal  # noqa: PLC0415

    func = "transmissibility"
    u = finite_array(func, "x_in", x_in, min_size=32, ndim=1)
    v = finite_array(func, "x_out", x_out, min_size=32, ndim=1)
    if u.shape != v.shape:
        raise ValueError(f"{func}: x_in and x_out differ in length ({len(u)} and {len(v)})")
    if np.ndim(t_or_fs) == 0:
        fs = positive(func, "t_or_fs", np.asarray(t_or_fs).item())  # a 0-d array too
    else:
        t = finite_array(func, "t_or_fs", t_or_fs, min_size=2, ndim=1)
        if t.shape != u.shape:
            raise ValueError(f"{func}: the time vector has {len(t)} samples, x_in {len(u)}")
        dt = np.diff(t)
        if np.any(dt <= 0.0) or np.ptp(dt) > 1e-6 * float(np.mean(dt)):
            raise ValueError(f"{func}: the time vector must be uniformly increasing (steps {number(dt.min())} to "
                             f"{number(dt.max())} s)")
        fs = 1.0 / float(np.mean(dt))
    n = len(u)
    if nperseg is None:
        nperseg = 2 ** int(math.floor(math.log2(n / 4)))
    if not (isinstance(nperseg, (int, np.integer)) and 8 <= nperseg <= n):
        raise ValueError(f"{func}: nperseg = {number(nperseg)} must be an integer in [8, {n}]")
    kw = dict(fs=fs, window="hann", nperseg=int(nperseg), noverlap=int(nperseg) // 2, detrend="constant")
    f, pxx = signal.welch(u, **kw)
    _, pyy = signal.welch(v, **kw)
    _, pxy = signal.csd(u, v, **kw)
    with np.errstate(divide="ignore", invalid="ignore"):
        h1 = pxy / pxx
        coh = np.abs(pxy) ** 2 / (pxx * pyy)
    return Transmissibility(f, h1, np.abs(h1), coh)


# --------------------------------------------------------------------------------------------------
# Measured versus simulated
# --------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Comparison:
    """Statistics of a simulated signal against a measured one (see :func:`compare`); all dimensionless."""

    rms_ratio: float  # rms(sim) / rms(meas)
    nrmse: float  # rms(sim - meas) / rms(meas)
    correlation: float  # Pearson r; NaN if either signal is constant
    peak_error: float  # (peak(sim) - peak(meas)) / peak(meas)
    mean_error: float  # mean(sim - meas) / rms(meas)


def compare(measured, simulated) -> Comparison:
    """Compare ``simulated`` with ``measured``, sample by sample (equal-length 1-D arrays, same unit).

    All errors are normalised by the measured signal's RMS (peak error by its peak), not by its
    range or standard deviation: ``nrmse = rms(sim - meas) / rms(meas)``, so sim = 1.1 meas gives
    0.1. Remove offsets first if the RMS should be that of the fluctuation only. Refuses
    different lengths, fewer than 2 samples, non-finite values and a measured signal of zero RMS.
    """
    func = "compare"
    m = finite_array(func, "measured", measured, min_size=2, ndim=1)
    s = finite_array(func, "simulated", simulated, min_size=2, ndim=1)
    if m.shape != s.shape:
        raise ValueError(f"{func}: measured and simulated differ in length ({len(m)} and {len(s)})")
    rms_m = rms(m)
    if rms_m == 0.0:
        raise ValueError(f"{func}: measured has zero RMS; the normalised errors are undefined")
    sm, ss = float(np.std(m)), float(np.std(s))
    if sm == 0.0 or ss == 0.0:
        r = math.nan
    else:
        r = float(np.mean((m - m.mean()) * (s - s.mean())) / (sm * ss))
    return Comparison(rms(s) / rms_m, rms(s - m) / rms_m, r, (peak(s) - peak(m)) / peak(m),
                      float(np.mean(s - m)) / rms_m)


# --------------------------------------------------------------------------------------------------
# Energy per cycle
# --------------------------------------------------------------------------------------------------

def energy_per_cycle(x, F, cycles: float | None = None) -> float:
    """Energy dissipated per cycle ``E = -(closed integral F dx) / n_cycles`` [J] of a force-displacement loop.

    ``x`` [m] the strut extension, ``F`` [N] the force with which the strut pushes its ends apart,
    sampled together over the loop(s). Sign: a damper ``F = -c dx/dt`` gives E > 0, a spring or
    gas spring (F a single-valued function of x) gives E = 0. The loop integral is the trapezoid
    sum closed by the segment from the last sample back to the first. ``cycles`` None: counted as
    the larger of the numbers of maxima and of minima of x (prominence above half its range) inside
    the record, which is exact for records of whole cycles; give ``cycles`` otherwise.
    """
    from scipy.signal import find_peaks  # noqa: PLC0415

    func = "energy_per_cycle"
    xa = finite_array(func, "x", x, min_size=3, ndim=1)
    fa = finite_array(func, "F", F, min_size=3, ndim=1)
    if xa.shape != fa.shape:
        raise ValueError(f"{func}: x and F differ in length ({len(xa)} and {len(fa)})")
    if cycles is None:
        prominence = 0.5 * float(np.ptp(xa))
        if prominence == 0.0:
            raise ValueError(f"{func}: x is constant, so there is no cycle to count")
        n_max = len(find_peaks(xa, prominence=prominence)[0])
        n_min = len(find_peaks(-xa, prominence=prominence)[0])
        n = max(n_max, n_min)
        if n == 0:
            raise ValueError(f"{func}: no full cycle found in x; pass cycles explicitly")
    else:
        n = positive(func, "cycles", cycles)
    xc, fc = np.append(xa, xa[0]), np.append(fa, fa[0])
    work = float(np.sum(0.5 * (fc[1:] + fc[:-1]) * np.diff(xc)))  # closed integral F dx
    return -work / n


def ride_height(t, x, window: float = 2.0) -> tuple[float, float]:
    """The ride height at the end of a run and its change: the mean strut extension over the last
    ``window`` seconds (or the whole run, if shorter), and that less the extension at the start [m]."""
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    if t.size < 2:
        raise ValueError(f"ride_height: {t.size} samples, needs at least 2")
    end = float(np.mean(x[t >= t[-1] - window]))
    return end, end - float(x[0])
