"""Amplitude spectra, Welch PSD and peaks (seed 4.3, Figures 4.6-4.8, 4.11) on synthetic tones with noise."""

import numpy as np
import pytest

from dempipe.analysis import spectra

FS_HZ = 2000.0  # sample rate
DURATION_S = 2.0  # record length: 0.5 Hz bins


def record(tones, noise_std=0.05, mean=3.0, slope=0.1, seed=0):
    """t (s) and a sum of sines (frequency_Hz, amplitude, phase) on a mean and a drift, with white noise."""
    t = np.arange(int(FS_HZ * DURATION_S)) / FS_HZ
    y = mean + slope * t + noise_std * np.random.default_rng(seed).standard_normal(t.size)
    for f, a, phase in tones:
        y = y + a * np.sin(2 * np.pi * f * t + phase)
    return t, y


@pytest.mark.parametrize("f0", [45.0, 45.1, 45.25, 45.4])  # on a bin, and 0.2, 0.5, 0.8 bins off
def test_45_hz_sine_frequency_within_a_bin_and_amplitude_within_2_percent(f0):
    t, y = record([(f0, 0.8, 0.3)])
    spec = spectra.amplitude_spectrum(t, y)
    assert spec.resolution_Hz == pytest.approx(0.5)
    peak = spectra.spectral_peak(spec)
    assert abs(peak.frequency_Hz - f0) <= spec.resolution_Hz
    assert abs(peak.bin_frequency_Hz - f0) <= spec.resolution_Hz
    assert peak.amplitude == pytest.approx(0.8, rel=0.02)


def test_hann_coherent_gain_on_a_bin_and_scalloping_off_it():
    # On a bin the Hann spectrum reads A once divided by its coherent gain 0.5; half a bin off, the
    # raw bin reads A * |W(1/2)| / |W(0)| = 8 / (3 pi) = 0.849 A (-1.42 dB), which the peak corrects.
    t, y = record([(45.0, 1.0, 0.0)], noise_std=0.0, slope=0.0)
    spec = spectra.amplitude_spectrum(t, y, detrend="constant")  # a line fit would take a little of the sine
    assert spec.coherent_gain == pytest.approx(0.5, rel=1e-12)
    k = int(np.argmax(spec.amplitude))
    assert spec.frequency_Hz[k] == pytest.approx(45.0) and spec.amplitude[k] == pytest.approx(1.0, rel=1e-9)
    t, y = record([(45.25, 1.0, 0.0)], noise_std=0.0, mean=0.0, slope=0.0)
    peak = spectra.spectral_peak(spectra.amplitude_spectrum(t, y, detrend="none"))
    assert peak.bin_amplitude == pytest.approx(8 / (3 * np.pi), rel=0.01)
    assert peak.amplitude == pytest.approx(1.0, rel=0.005)
    assert peak.frequency_Hz == pytest.approx(45.25, abs=0.005)


def test_flattop_bins_read_the_amplitude_without_correction():
    t, y = record([(45.25, 0.8, 1.0)])
    peak = spectra.spectral_peak(spectra.amplitude_spectrum(t, y, window="flattop"))
    assert peak.bin_amplitude == pytest.approx(0.8, rel=0.02)


def test_two_tones_resolved():
    # 45 and 48 Hz (6 bins apart), amplitudes 1.0 and 0.4: two separate maxima with a deep dip between.
    t, y = record([(45.0, 1.0, 0.0), (48.2, 0.4, 2.0)])
    spec = spectra.amplitude_spectrum(t, y)
    peaks = spectra.spectral_peaks(spec, 2)
    assert len(peaks) == 2
    np.testing.assert_allclose(peaks["frequency_Hz"], [45.0, 48.2], atol=spec.resolution_Hz)
    np.testing.assert_allclose(peaks["amplitude"], [1.0, 0.4], rtol=0.03)
    between = (spec.frequency_Hz > 45.0) & (spec.frequency_Hz < 48.2)
    assert spec.amplitude[between].min() < 0.1 * 0.4
    # A band picks the smaller one.
    assert spectra.spectral_peak(spec, f_min_Hz=46.5).frequency_Hz == pytest.approx(48.2, abs=0.5)


def test_detrend_removes_mean_and_drift():
    t, y = record([(45.0, 0.8, 0.3)], mean=50.0, slope=20.0)
    spec = spectra.amplitude_spectrum(t, y)
    assert spec.amplitude[:5].max() < 0.05  # no leakage of a 50 + 20 t ramp into the low bins
    raw = spectra.amplitude_spectrum(t, y, detrend="none")
    assert raw.amplitude[0] > 10.0


def test_welch_psd_level_and_parseval():
    # White noise of std s sampled at fs has a one-sided density 2 s^2 / fs; the PSD integrates to the
    # variance: A^2 / 2 for the sine plus s^2 for the noise.
    s, a = 0.3, 0.8
    t, y = record([(45.0, a, 0.3)], noise_std=s, slope=0.0)
    psd = spectra.power_spectral_density(t, y)
    df = psd.frequency_Hz[1] - psd.frequency_Hz[0]
    assert np.sum(psd.psd) * df == pytest.approx(a**2 / 2 + s**2, rel=0.05)
    away = (psd.frequency_Hz > 100) & (psd.frequency_Hz < 900)
    assert np.mean(psd.psd[away]) == pytest.approx(2 * s**2 / FS_HZ, rel=0.05)
    assert psd.frequency_Hz[np.argmax(psd.psd)] == pytest.approx(45.0, abs=df)
    short = spectra.power_spectral_density(t, y, segment_duration_s=0.25)
    assert short.segment_samples == 500


def test_uneven_sampling_is_refused_or_resampled():
    t, y = record([(45.0, 0.8, 0.3)])
    t_bad = t.copy()
    t_bad[1000:] += 0.5 / FS_HZ  # one step half as long again: a joined or variable-step output
    with pytest.raises(ValueError, match="not uniformly sampled.*resample=True"):
        spectra.amplitude_spectrum(t_bad, y)
    spec = spectra.amplitude_spectrum(t_bad, y, resample=True)
    assert spec.resampled
    assert spectra.spectral_peak(spec).frequency_Hz == pytest.approx(45.0, abs=spec.resolution_Hz)
    # A time going back is refused too.
    with pytest.raises(ValueError, match="not uniformly sampled"):
        spectra.amplitude_spectrum(t[::-1], y)


def test_a_step_printed_twice_keeps_its_last_sample():
    # fix print under `run N every M` writes each chunk's last step again after the chunk's command.
    t, y = record([(45.0, 0.8, 0.3)])
    t_rep, y_rep = np.insert(t, 11, t[10]), np.insert(y, 11, 99.0)  # second print of t[10], new value
    y_kept, dt, resampled = spectra.uniform_series(t_rep, y_rep)
    assert y_kept.size == t.size and y_kept[10] == 99.0 and not resampled
    assert dt == pytest.approx(1 / FS_HZ)


def test_bad_input_errors_name_the_value():
    t, y = record([(45.0, 0.8, 0.3)])
    with pytest.raises(ValueError, match="differ in length"):
        spectra.amplitude_spectrum(t, y[:-1])
    with pytest.raises(ValueError, match="detrend = 'quadratic'; allowed: linear, constant, none"):
        spectra.amplitude_spectrum(t, y, detrend="quadratic")
    with pytest.raises(ValueError, match="window = 'nope'"):
        spectra.amplitude_spectrum(t, y, window="nope")
    with pytest.raises(ValueError, match="segment_duration_s"):
        spectra.power_spectral_density(t, y, segment_duration_s=10.0)
    with pytest.raises(ValueError, match="NaN"):
        spectra.amplitude_spectrum(t, np.where(t > 1, np.nan, y))
