"""How a body follows an applied sinusoidal motion (seed 5.2.6, Figs 5.8-5.9: the rock on the
shaking table). Pure: arrays in, numbers out."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .spectra import amplitude_spectrum, spectral_peak

__all__ = ["Following", "following"]


@dataclass(frozen=True)
class Following:
    """A response y(t) to the motion A sin(2 pi f t): its amplitude and phase at f by least
    squares, their ratio to the applied ones, and where its spectrum peaks."""

    amplitude: float  # of the response at f, in y's unit
    amplitude_ratio: float  # response / applied amplitude
    phase_lag_deg: float  # response behind the applied motion
    peak_frequency_Hz: float  # the response's spectral peak (detrended, Hann, scalloping-corrected)
    frequency_resolution_Hz: float  # one bin: 1 / the record's duration
    residual_rms: float  # what the fitted sine, offset and drift leave, in y's unit

    def as_dict(self) -> dict:
        return asdict(self)


def following(time, y, amplitude: float, frequency: float) -> Following:
    """Fit y = c + d t + a sin(w t) + b cos(w t), w = 2 pi `frequency` (the offset is the body's
    rest position, the drift a slow creep): the response's amplitude is sqrt(a^2 + b^2) and its
    lag atan2(-b, a). The spectral peak is searched above half the frequency (the drift's low
    bins are not the response)."""
    t, y = np.asarray(time, dtype=float), np.asarray(y, dtype=float)
    if t.ndim != 1 or t.shape != y.shape or t.size < 8:
        raise ValueError("time and y must be 1-D, equally long, at least 8 samples")
    if not (amplitude > 0 and frequency > 0):
        raise ValueError("amplitude and frequency must be positive")
    w = 2 * np.pi * frequency
    design = np.column_stack([np.ones_like(t), t - t[0], np.sin(w * t), np.cos(w * t)])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    a, b = coef[2], coef[3]
    resp = float(np.hypot(a, b))
    spectrum = amplitude_spectrum(t, y)
    peak = spectral_peak(spectrum, f_min_Hz=0.5 * frequency)
    duration = (t[-1] - t[0]) * t.size / (t.size - 1)
    return Following(resp, resp / amplitude, float(np.degrees(np.arctan2(-b, a))), peak.frequency_Hz,
                     1.0 / duration, float(np.sqrt(np.mean((y - design @ coef) ** 2))))
