"""Identification of a raw step log (idle part, noise) with the input
signal or the step time, least-squares refinement and fit quality."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import smc

K, TD, T = 0.125, 0.004, 0.06  # krpm/V, s, s: 125 rpm/V, 4 ms, 60 ms


def raw_log(idle: float = 0.020, noise: float = 5.0, seed: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = np.arange(0.0, 0.6, 1e-3)  # 1 kHz
    u = np.where(t >= idle - 1e-12, 24.0, 0.0)
    a = t - idle - TD
    y = np.where(a > 0, 1000.0 * K * 24.0 * (1.0 - np.exp(-np.maximum(a, 0.0) / T)), 0.0)
    y = y + noise * np.random.default_rng(seed).standard_normal(t.size)
    return t, y, u


def within(ident: smc.Identification, tol: float) -> None:
    f = ident.fopdt
    assert f.k == pytest.approx(K, rel=tol)
    assert f.td == pytest.approx(TD, rel=tol)
    assert f.t == pytest.approx(T, rel=tol)


def test_raw_log_with_the_input_signal_within_five_percent() -> None:
    t, y, u = raw_log()
    ident = smc.identify_step(t, y, u=u)
    within(ident, 0.05)
    assert ident.t_step == pytest.approx(0.020)
    assert ident.step == pytest.approx(24.0)
    assert ident.rms == pytest.approx(5.0, rel=0.15)
    assert ident.r2 > 0.999 and not ident.poor
    assert ident.samples == t.size - 20
    same = smc.identify_step_response(t, y, 24.0, t_step=0.020)
    assert same.fopdt == ident.fopdt


def test_idle_part_taken_for_dead_time_warns() -> None:
    t, y, _ = raw_log()
    with pytest.warns(UserWarning, match="t_step"):
        ident = smc.identify_step(t, y, 24.0)
    assert ident.fopdt.td > 0.015  # what the user got, now with a warning


def test_many_noise_draws_stay_within_five_percent() -> None:
    worst = 0.0
    for seed in range(20):
        t, y, u = raw_log(seed=seed)
        f = smc.identify_step(t, y, u=u).fopdt
        worst = max(worst, abs(f.k / K - 1), abs(f.td / TD - 1), abs(f.t / T - 1))
    assert worst < 0.05, worst


def test_poor_fit_warns() -> None:
    t = np.arange(0.0, 2.0, 1e-3)
    z, w = 0.2, 30.0
    wd = w * np.sqrt(1 - z * z)
    y = 1000.0 * (1 - np.exp(-z * w * t) * (np.cos(wd * t) + z * w / wd * np.sin(wd * t)))
    with pytest.warns(UserWarning, match="poor fit"):
        ident = smc.identify_step(t, y, 1.0, t_step=0.0)
    assert ident.poor and ident.r2 < 0.99


def test_clean_log_does_not_warn() -> None:
    t, y, u = raw_log(noise=0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ident = smc.identify_step(t, y, u=u)
    within(ident, 1e-3)


def test_identification_errors_name_the_parameter() -> None:
    t, y, u = raw_log()
    with pytest.raises(ValueError, match="`u`"):
        smc.identify_step(t, y, u=u[:-1])
    with pytest.raises(ValueError, match="not both"):
        smc.identify_step(t, y, 24.0, u=u)
    with pytest.raises(TypeError, match="step"):
        smc.identify_step(t, y)
    with pytest.raises(ValueError, match="t_step"):
        smc.identify_step(t, y, u=u, t_step=0.02)
    with pytest.raises(ValueError, match="`u`"):
        smc.identify_step(t, y, u=np.zeros(t.size))
