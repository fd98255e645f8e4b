"""Spectra of cutter series: amplitude spectrum, Welch PSD, spectral peaks (seed 4.3, Figures 4.6-4.8, 4.11).

The seed reads the oscillation of the cutter while it cuts from the spectra
of its vertical velocity vy (Figure 4.6), of the force components Fy and Fx
on its front face (4.7, 4.8) and of its vertical position y (4.11), and uses
the *peak amplitude* of the vy spectrum as a factor of Eq. (4.3).  So the
amplitude spectrum here is scaled in the unit of the series: a sine of
amplitude A (m/s, N/m, m) reads A at its frequency.

Scaling.  The series is detrended (a straight line removed by default: the
cutter sinks and the forces carry a mean, neither is an oscillation) and
multiplied by a window w (Hann by default, the DFT-even/periodic form).  A
window lowers a tone's DFT peak by its coherent gain CG = mean(w) (0.5 for
Hann), so the one-sided amplitude is 2 |X_k| / sum(w) = 2 |X_k| / (N CG)
(the 0 Hz and Nyquist bins are not doubled).  A tone between two bins reads
lower (scalloping: up to 15 % for Hann); :func:`spectral_peaks` corrects
that from the window's own transform, see there.

Sampling.  The series must be uniformly sampled (a ``fix print`` every N
steps at a fixed time step is).  A series whose time step varies (an output
under ``fix dt/reset``, or pieces joined) is refused with an error unless
``resample=True``, which interpolates it linearly onto an even grid at the
median time step (linear interpolation slightly damps the highest
frequencies; the result records ``resampled=True``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import fft, optimize, signal

__all__ = [
    "Spectrum",
    "PowerSpectralDensity",
    "uniform_series",
    "amplitude_spectrum",
    "power_spectral_density",
    "spectral_peaks",
    "spectral_peak",
    "SpectralPeak",
]

# Time steps within this fraction of their median count as uniform: fix print writes
# the time with ~15 significant digits, so real jitter is far below it.
UNIFORM_RTOL = 1e-3
DETRENDS = ("linear", "constant", "none")


@dataclass(frozen=True, eq=False)  # holds arrays: compare fields, not objects
class Spectrum:
    """One-sided amplitude spectrum: ``amplitude[k]`` (unit of the series) at ``frequency_Hz[k]``."""

    frequency_Hz: np.ndarray
    amplitude: np.ndarray
    sample_interval_s: float
    n_samples: int
    window: str
    coherent_gain: float  # mean of the window; the amplitude is already divided by it
    detrend: str
    resampled: bool
    window_values: np.ndarray  # the window itself, for the scalloping correction of peaks

    @property
    def resolution_Hz(self) -> float:
        """Bin spacing 1 / (N dt), Hz."""
        return 1.0 / (self.n_samples * self.sample_interval_s)

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame({"frequency_Hz": self.frequency_Hz, "amplitude": self.amplitude})


@dataclass(frozen=True, eq=False)  # holds arrays: compare fields, not objects
class PowerSpectralDensity:
    """Welch one-sided PSD: ``psd[k]`` (unit of the series squared per Hz) at ``frequency_Hz[k]``."""

    frequency_Hz: np.ndarray
    psd: np.ndarray
    sample_interval_s: float
    segment_samples: int
    window: str
    detrend: str
    resampled: bool

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame({"frequency_Hz": self.frequency_Hz, "psd": self.psd})


@dataclass(frozen=True)
class SpectralPeak:
    """A spectral peak: scalloping-corrected ``frequency_Hz`` and ``amplitude``, and the raw bin's."""

    frequency_Hz: float
    amplitude: float
    bin_frequency_Hz: float
    bin_amplitude: float


def uniform_series(t, y, *, resample: bool = False, rtol: float = UNIFORM_RTOL):
    """(y, dt, resampled): the samples of a uniformly sampled series and its time step, s.

    A time repeated in a row keeps only its last sample: ``run N every M``
    makes ``fix print`` write each chunk's boundary step twice, the second
    time after the chunk's command (cleaning's ``delete_atoms``) with the
    forces recomputed, which is the state the run goes on from.
    Raises ValueError when ``t`` and ``y`` differ in length, hold fewer than 8
    samples or non-finite values, or (unless ``resample``) when ``t`` does not
    then increase in steps within ``rtol`` of their median.  With ``resample``
    the samples are sorted by time (repeats again keeping the last), and ``y``
    is interpolated linearly onto an even grid at the median step.
    """
    t = np.asarray(t, dtype=float).ravel()
    y = np.asarray(y, dtype=float).ravel()
    if t.shape != y.shape:
        raise ValueError(f"time and series differ in length: {t.size} and {y.size} samples")
    if t.size < 8:
        raise ValueError(f"series has {t.size} samples; a spectrum needs at least 8")
    if not (np.isfinite(t).all() and np.isfinite(y).all()):
        raise ValueError("time or series holds NaN or inf")
    keep = np.append(t[1:] != t[:-1], True)  # the last of each run of equal times
    t, y = t[keep], y[keep]
    dt = np.diff(t)
    step = float(np.median(dt))
    if step > 0 and np.all(np.abs(dt - step) <= rtol * step):
        return y, step, False
    if not resample:
        where = int(np.argmax(np.abs(dt - step)))
        raise ValueError(
            f"time is not uniformly sampled: step {dt[where]:.6g} s at sample {where + 1} "
            f"(median {step:.6g} s; steps range {dt.min():.6g} to {dt.max():.6g} s); allowed: "
            f"steps within {rtol:g} of the median. Pass resample=True to interpolate onto an even grid"
        )
    order = np.argsort(t, kind="stable")
    t, y = t[order], y[order]
    last = np.append(np.diff(t) > 0, True)  # keep the last sample of each repeated time
    t, y = t[last], y[last]
    if t.size < 8:
        raise ValueError(f"series has {t.size} distinct times; a spectrum needs at least 8")
    step = float(np.median(np.diff(t)))
    grid = t[0] + step * np.arange(int(np.floor((t[-1] - t[0]) / step + 1e-9)) + 1)
    return np.interp(grid, t, y), step, True


def _prepared(y, detrend: str):
    if detrend not in DETRENDS:
        raise ValueError(f"detrend = {detrend!r}; allowed: {', '.join(DETRENDS)}")
    return y if detrend == "none" else signal.detrend(y, type=detrend)


def amplitude_spectrum(
    t, y, *, window: str = "hann", detrend: str = "linear", resample: bool = False
) -> Spectrum:
    """One-sided amplitude spectrum of a uniformly sampled series (seed 4.3, Figures 4.6-4.8, 4.11).

    ``t`` in s, ``y`` in any unit.  Detrended (``"linear"``, ``"constant"`` or
    ``"none"``), multiplied by ``window`` (any name ``scipy.signal.get_window``
    takes, periodic form; ``"hann"`` default, ``"flattop"`` for amplitudes
    without scalloping, ``"boxcar"`` for none) and scaled by 2 / (N CG), CG =
    mean(window), so a sine of amplitude A at a bin frequency reads A.  See
    :func:`uniform_series` for the sampling check and ``resample``.
    """
    y, dt, resampled = uniform_series(t, y, resample=resample)
    try:
        w = signal.get_window(window, y.size, fftbins=True)
    except ValueError as err:
        raise ValueError(f"window = {window!r}: {err}") from err
    spectrum = fft.rfft(_prepared(y, detrend) * w)
    amplitude = np.abs(spectrum) / w.sum()
    amplitude[1 : (y.size + 1) // 2] *= 2.0  # one-sided; 0 Hz and (even N) Nyquist appear once
    return Spectrum(
        frequency_Hz=fft.rfftfreq(y.size, dt),
        amplitude=amplitude,
        sample_interval_s=dt,
        n_samples=int(y.size),
        window=str(window),
        coherent_gain=float(w.mean()),
        detrend=detrend,
        resampled=resampled,
        window_values=w,
    )


def power_spectral_density(
    t,
    y,
    *,
    segment_duration_s: float | None = None,
    window: str = "hann",
    detrend: str = "linear",
    resample: bool = False,
) -> PowerSpectralDensity:
    """Welch power spectral density (``scipy.signal.welch``, one-sided, density scaling), unit^2/Hz.

    Segments of ``segment_duration_s`` (default: a quarter of the record, so
    7 segments at the 50 % overlap used) are detrended, windowed and averaged:
    a smoother, lower-resolution companion of :func:`amplitude_spectrum` whose
    integral over frequency is the mean variance of the detrended segments
    (the variance of the whole series for a stationary one; a drift slower
    than a segment is removed segment by segment and does not appear).
    """
    y, dt, resampled = uniform_series(t, y, resample=resample)
    if detrend not in DETRENDS:
        raise ValueError(f"detrend = {detrend!r}; allowed: {', '.join(DETRENDS)}")
    if segment_duration_s is None:
        nperseg = max(8, y.size // 4)
    else:
        nperseg = int(round(segment_duration_s / dt))
        if not 8 <= nperseg <= y.size:
            raise ValueError(
                f"segment_duration_s = {segment_duration_s:g} s is {nperseg} samples; allowed: "
                f"8 to {y.size} samples ({8 * dt:.6g} to {y.size * dt:.6g} s)"
            )
    freq, psd = signal.welch(
        y, fs=1.0 / dt, window=window, nperseg=nperseg, noverlap=nperseg // 2,
        detrend=False if detrend == "none" else detrend, scaling="density",
    )
    return PowerSpectralDensity(freq, psd, dt, nperseg, str(window), detrend, resampled)


def _window_response(w: np.ndarray, offset_bins: float) -> float:
    """|W(offset)|: magnitude of the window's transform ``offset_bins`` bins from its centre."""
    n = np.arange(w.size)
    return float(np.abs(np.dot(w, np.exp(-2j * np.pi * offset_bins * n / w.size))))


def _corrected(w: np.ndarray, k: int, amplitude: np.ndarray, df: float):
    """(frequency, amplitude) of a tone whose peak bin is k, from the ratio to its larger neighbour.

    A tone delta bins (0 <= delta <= 1/2) from bin k towards bin k+s gives
    bins in the ratio |W(1 - delta)| / |W(delta)|; solving that for delta and
    dividing the bin by |W(delta)| / |W(0)| undoes the scalloping.  Exact for
    one tone (leakage of other tones and of the negative frequency neglected).
    """
    left = amplitude[k - 1] if k > 0 else 0.0
    right = amplitude[k + 1] if k + 1 < amplitude.size else 0.0
    s, neighbour = (1, right) if right >= left else (-1, left)
    ratio = neighbour / amplitude[k] if amplitude[k] > 0 else 0.0
    w0 = _window_response(w, 0.0)

    def mismatch(delta):
        return _window_response(w, 1.0 - delta) / _window_response(w, delta) - ratio

    if mismatch(0.0) >= 0.0:  # neighbour no larger than an on-bin tone gives
        delta = 0.0
    elif mismatch(0.5) <= 0.0:
        delta = 0.5
    else:
        delta = optimize.brentq(mismatch, 0.0, 0.5, xtol=1e-6)
    return (k + s * delta) * df, amplitude[k] * w0 / _window_response(w, delta)


def spectral_peaks(
    spectrum: Spectrum, n: int = 1, *, f_min_Hz: float | None = None, f_max_Hz: float | None = None
) -> pd.DataFrame:
    """The ``n`` largest local maxima of an amplitude spectrum, largest first (seed 4.3's peak amplitudes).

    Columns: ``frequency_Hz`` and ``amplitude`` corrected for scalloping
    (see :func:`_corrected`; with a Hann window the corrected amplitude of a
    single tone is exact wherever it falls between bins), and the raw
    ``bin_frequency_Hz`` and ``bin_amplitude``.  Only maxima strictly inside
    [f_min_Hz, f_max_Hz] count (0 Hz and the last bin are never maxima).
    Fewer rows than ``n`` if there are fewer maxima.
    """
    if n < 1:
        raise ValueError(f"n = {n}; allowed: >= 1")
    f, a = spectrum.frequency_Hz, spectrum.amplitude
    lo = -np.inf if f_min_Hz is None else float(f_min_Hz)
    hi = np.inf if f_max_Hz is None else float(f_max_Hz)
    if lo >= hi:
        raise ValueError(f"f_min_Hz = {lo:g} is not below f_max_Hz = {hi:g}")
    index, _ = signal.find_peaks(a)
    index = index[(f[index] >= lo) & (f[index] <= hi)]
    index = index[np.argsort(a[index], kind="stable")[::-1][:n]]
    rows = []
    for k in index:
        freq, amp = _corrected(spectrum.window_values, int(k), a, spectrum.resolution_Hz)
        rows.append((freq, amp, f[k], a[k]))
    return pd.DataFrame(rows, columns=["frequency_Hz", "amplitude", "bin_frequency_Hz", "bin_amplitude"])


def spectral_peak(spectrum: Spectrum, *, f_min_Hz: float | None = None, f_max_Hz: float | None = None) -> SpectralPeak:
    """The largest peak of :func:`spectral_peaks`; raises ValueError if the band holds none."""
    peaks = spectral_peaks(spectrum, 1, f_min_Hz=f_min_Hz, f_max_Hz=f_max_Hz)
    if peaks.empty:
        raise ValueError(f"no spectral peak between {f_min_Hz} and {f_max_Hz} Hz")
    return SpectralPeak(*(float(v) for v in peaks.iloc[0]))
