"""Metrics (motor-plant's, in Rust) against signals whose metrics are known
in closed form, and Run.metrics against numpy on the recorded arrays."""

from __future__ import annotations

import math

import numpy as np
import pytest

import smc

T = 0.1418


def grid(h: float, t_end: float) -> np.ndarray:
    return np.arange(round(t_end / h) + 1) * h


def test_first_order_step() -> None:
    t = grid(1e-5, 12 * T)
    y = 1000.0 * (1.0 - np.exp(-t / T))
    assert smc.rise_time(t, y, 0.0, 1000.0) == pytest.approx(T * math.log(9.0), abs=1e-6)
    assert smc.settling_time(t, y, 0.0, 1000.0) == pytest.approx(T * math.log(50.0), abs=1e-6)
    assert smc.settling_time(t, y, 0.0, 1000.0, band=0.05) == pytest.approx(T * math.log(20.0), abs=1e-6)
    assert smc.overshoot(y, 0.0, 1000.0) == 0.0


def test_second_order_overshoot() -> None:
    z, wn = 0.3, 50.0
    wd = wn * math.sqrt(1 - z * z)
    t = grid(1e-5, 1.0)
    y = 1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z / math.sqrt(1 - z * z) * np.sin(wd * t))
    expected = 100 * math.exp(-z * math.pi / math.sqrt(1 - z * z))
    assert smc.overshoot(y, 0.0, 1.0) == pytest.approx(expected, rel=1e-6)


def test_error_integrals_of_an_exponential() -> None:
    t = grid(1e-5, 40 * T)
    e = np.exp(-t / T)
    assert smc.iae(t, e) == pytest.approx(T, rel=1e-6)
    assert smc.iae(t, -e) == pytest.approx(T, rel=1e-6)
    assert smc.ise(t, e) == pytest.approx(T / 2, rel=1e-6)
    assert smc.itae(t, e) == pytest.approx(T * T, rel=1e-6)


def test_effort_and_chattering() -> None:
    u = np.where(np.arange(101) % 2 == 0, 2.0, -2.0)
    assert smc.total_variation(u) == pytest.approx(2 * 2.0 * 100)
    t = grid(1e-3, 0.1)
    assert smc.control_energy(t, np.full(t.size, 3.0)) == pytest.approx(9.0 * 0.1)


def test_reaching_and_steady_state_and_recovery() -> None:
    t = grid(1e-5, 1.0)
    s = np.exp(-t / T)
    assert smc.reaching_time(t, s, 0.01) == pytest.approx(T * math.log(100.0), abs=2e-5)
    t = grid(1e-3, 1.0)
    r = np.full(t.size, 1000.0)
    y = np.where(t < 0.5, 0.0, 990.0)
    assert smc.steady_state_error(t, r, y, 0.2) == pytest.approx(10.0)
    a, td, band = 50.0, 0.3, 1.0
    t = grid(1e-5, 2.0)
    y = np.where(t < td, 1500.0, 1500.0 - a * np.exp(-(t - td) / T))
    rec = smc.disturbance_recovery(t, y, 1500.0, td, band_rpm=band)
    assert rec["peak_deviation"] == pytest.approx(a, rel=1e-9)
    assert rec["recovery_time"] == pytest.approx(T * math.log(a / band), abs=1e-6)


def test_lists_and_integer_arrays_are_accepted() -> None:
    assert smc.total_variation([0, 1, 0]) == 2.0
    assert smc.iae(np.arange(3), np.array([1, 1, 1])) == 2.0


def test_run_metrics_match_numpy_on_the_recorded_arrays() -> None:
    res = smc.simulate(smc.Prrl2Smc(), smc.Scenario(duration=0.3))
    m = res.metrics()
    assert list(m) == [*smc.METRIC_NAMES, *smc.CHATTERING_NAMES]
    t, r, y, u = res.t, res.r, res.y_true, res.u
    e = r - y
    trap = lambda f: float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(t)))  # noqa: E731
    assert m["iae"] == pytest.approx(trap(np.abs(e)), rel=1e-12)
    assert m["ise"] == pytest.approx(trap(e * e), rel=1e-12)
    assert m["itae"] == pytest.approx(trap((t - t[0]) * np.abs(e)), rel=1e-12)
    assert m["total_variation"] == pytest.approx(float(np.sum(np.abs(np.diff(u)))), rel=1e-12)
    ua = res.u_applied
    assert m["control_energy"] == pytest.approx(float(np.sum(ua[:-1] ** 2 * np.diff(t))), rel=1e-12)
    assert m["max_abs_u"] == float(np.max(np.abs(u)))
    assert m["final_speed"] == y[-1]
    assert m["rise_time"] == smc.rise_time(t, y, y[0], r[-1])
    assert m["settling_time"] == smc.settling_time(t, y, y[0], r[-1], 0.02)
    assert m["overshoot"] == smc.overshoot(y, y[0], r[-1])
    # The paper's qualitative claims with the designed gains.
    assert m["overshoot"] < 1.0 and m["settling_time"] < 0.1
    # the chattering metrics over the last 40 % of the run
    k0 = len(t) - int(0.4 * len(t))
    w = slice(k0, None)
    assert m["std_u"] == pytest.approx(float(np.std(u[w])), rel=1e-9, abs=1e-15)
    assert m["rms_s"] == pytest.approx(float(np.sqrt(np.mean(res.s[w] ** 2))), rel=1e-9)
    tv = float(np.sum(np.abs(np.diff(u[w]))))
    assert m["chattering_index"] == pytest.approx(tv / (t[-1] - t[k0]), rel=1e-12)


def test_each_metric_function_is_named_as_its_key() -> None:
    # one name per metric: a step metric of `metrics()` is the function of
    # its name on the run's arrays, bit for bit
    res = smc.simulate(smc.Prrl2Smc(), smc.Scenario(duration=0.3))
    m = res.metrics()
    t, r, y = res.t, res.r, res.y_true
    args = {
        "rise_time": (t, y, y[0], r[-1]),
        "settling_time": (t, y, y[0], r[-1], 0.02),
        "overshoot": (y, y[0], r[-1]),
        "steady_state_error": (t, r, y, 0.1 * (t[-1] - t[0])),
        "iae": (t, r - y),
        "ise": (t, r - y),
        "itae": (t, r - y),
        "total_variation": (res.u,),
        "control_energy": (t, res.u_applied),
        "reaching_time": (t, res.s, 0.01),
    }
    assert list(args) == smc.METRIC_NAMES[: len(args)]
    for name, a in args.items():
        assert name in smc.__all__, name
        got = getattr(smc, name)(*a)
        assert got == m[name] or (math.isnan(got) and math.isnan(m[name])), name


def test_chattering_metrics_of_a_known_command() -> None:
    # a 200 Hz sine of amplitude 0.5 V on 3 V, whole periods in the window
    t = np.arange(0, 1.0, 1e-4)
    u = 3.0 + 0.5 * np.sin(2 * np.pi * 200.0 * t)
    m = smc.chattering_metrics(t, u, window_fraction=0.5)
    assert list(m) == list(smc.CHATTERING_NAMES)
    assert m["std_u"] == pytest.approx(0.5 / math.sqrt(2), rel=1e-9)
    assert m["rms_above_cutoff"] == pytest.approx(0.5 / math.sqrt(2), rel=1e-6)
    assert m["chattering_frequency"] == pytest.approx(200.0, rel=1e-6)
    # total variation per second of a sine: 4 A f, times cos(pi / N) when
    # its N = 50 samples a period fall symmetrically about the peaks
    assert m["chattering_index"] == pytest.approx(4 * 0.5 * 200.0 * math.cos(math.pi / 50), rel=1e-3)
    assert math.isnan(m["rms_s"])  # no s given
    # below the cutoff: nothing counts as chattering
    slow = smc.chattering_metrics(t, 3.0 + 0.5 * np.sin(2 * np.pi * 10.0 * t))
    assert slow["rms_above_cutoff"] < 1e-9
    with pytest.raises(ValueError, match="window_fraction"):
        smc.chattering_metrics(t, u, window_fraction=1.5)
    with pytest.raises(ValueError, match="cutoff_hz"):
        smc.chattering_metrics(t, u, cutoff_hz=-1.0)
    with pytest.raises(ValueError, match="`u`"):
        smc.chattering_metrics(t, u[:-1])


def test_a_metric_that_does_not_apply_is_nan() -> None:
    res = smc.simulate(
        smc.Prrl2Smc(), smc.Scenario(reference=smc.ConstantReference(0.0), duration=0.05)
    )
    m = res.metrics()
    assert math.isnan(m["rise_time"]) and math.isnan(m["overshoot"])
    assert m["iae"] == 0.0


def test_chattering_metrics_refuses_what_total_variation_refuses() -> None:
    # the inputs every metric function refuses, naming the parameter:
    # a non-finite sample, a time base that is not uniform, too few samples
    t = np.arange(0, 0.1, 1e-4)
    u = 3.0 + 0.5 * np.sin(2 * np.pi * 200.0 * t)
    bad = u.copy()
    bad[-10] = np.nan
    with pytest.raises(ValueError, match="`u`"):
        smc.total_variation(bad)
    with pytest.raises(ValueError, match="`u`.*finite"):
        smc.chattering_metrics(t, bad)
    early = u.copy()
    early[0] = np.inf  # outside the steady window, still not a valid record
    with pytest.raises(ValueError, match="`u`.*finite"):
        smc.chattering_metrics(t, early)
    with pytest.raises(ValueError, match="`t`.*finite"):
        smc.chattering_metrics(np.where(t > 0.09, np.nan, t), u)
    with pytest.raises(ValueError, match="`s`.*finite"):
        smc.chattering_metrics(t, u, np.full(t.size, np.nan))
    skew = t.copy()
    skew[-100:] += 3e-5
    with pytest.raises(ValueError, match="`t`.*uniform"):
        smc.chattering_metrics(skew, u)
    for n in (2, 3):
        with pytest.raises(ValueError, match="window_fraction.*2 samples"):
            smc.chattering_metrics(t[:n], u[:n])
    with pytest.raises(ValueError, match="cutoff_hz"):
        smc.chattering_metrics(t, u, cutoff_hz=6000.0)  # above Nyquist (5 kHz)
    # what does not apply stays NaN: a constant command has no frequency
    m = smc.chattering_metrics(t, np.full(t.size, 2.0))
    assert math.isnan(m["chattering_frequency"]) and m["std_u"] == 0.0


def test_a_direct_metric_call_is_nan_where_run_metrics_are() -> None:
    # a run too short to settle: metrics() reports NaN, and so do the
    # functions on the same arrays; bad input still raises
    res = smc.simulate(smc.Prrl2Smc(), smc.Scenario(duration=0.01))
    m = res.metrics()
    t, y, r, s = res.t, res.y_true, res.r, res.s
    assert math.isnan(m["settling_time"]) and math.isnan(m["rise_time"])
    assert math.isnan(smc.settling_time(t, y, y[0], r[-1]))
    assert math.isnan(smc.rise_time(t, y, y[0], r[-1]))
    assert math.isnan(m["reaching_time"])
    assert math.isnan(smc.reaching_time(t, s, 0.01))
    with pytest.raises(ValueError, match="band"):
        smc.settling_time(t, y, y[0], r[-1], band=0.0)
    with pytest.raises(ValueError, match="`y`"):
        smc.settling_time(t, y[:-1], y[0], r[-1])


def test_linear_detrend_matches_numpy() -> None:
    """`detrend="linear"`: the spectral metrics of the signal less its
    least-squares line, as numpy computes it independently; a drift alone
    leaves nothing above the cutoff."""
    import numpy as np

    t = np.arange(4000) * 1e-4
    u = 1.5 + 0.2 * t + 3e-3 * np.sin(2 * np.pi * 173.0 * t) + 1e-3 * np.sin(2 * np.pi * 20.0 * t)
    got = smc.chattering_metrics(t, u, window_fraction=1.0, cutoff_hz=50.0, detrend="linear")
    y = u - np.polyval(np.polyfit(t, u, 1), t)
    spectrum = np.fft.fft(y)
    f = np.abs(np.fft.fftfreq(len(y), 1e-4))
    want = np.sqrt(np.sum(np.abs(spectrum[f > 50.0]) ** 2)) / len(y)
    assert got["rms_above_cutoff"] == pytest.approx(want, rel=1e-9)
    ramp = smc.chattering_metrics(t, 1.0 + 0.5 * t, window_fraction=1.0, detrend="linear")
    assert ramp["rms_above_cutoff"] < 1e-14
    assert smc.chattering_metrics(t, 1.0 + 0.5 * t, window_fraction=1.0)["rms_above_cutoff"] > 1e-3
    with pytest.raises(ValueError, match="detrend"):
        smc.chattering_metrics(t, u, detrend="quadratic")
