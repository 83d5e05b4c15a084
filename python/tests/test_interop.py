"""Nominal models from transfer functions and identification from arrays."""

from __future__ import annotations

import control
import numpy as np
import pytest

import smc


def test_from_python_control_transfer_function() -> None:
    m = smc.NominalModel.paper()
    tf = control.tf([m.cn], [1.0, m.an, m.bn])
    got = smc.model_from_transfer_function(tf)
    assert (got.an, got.bn, got.cn) == pytest.approx((m.an, m.bn, m.cn), rel=1e-15)
    # The FOPDT with its lag, built as a product in python-control.
    k, td, t = 0.822, 0.009, 0.1418
    tf2 = control.tf([k], [td, 1.0]) * control.tf([1.0], [t, 1.0])
    got = smc.model_from_transfer_function(tf2)
    assert (got.an, got.bn, got.cn) == pytest.approx((m.an, m.bn, m.cn), rel=1e-12)
    # Discrete-time systems are refused.
    with pytest.raises(ValueError, match="continuous"):
        smc.model_from_transfer_function(control.tf([1.0], [1.0, 2.0, 3.0], 0.01))


def test_from_coefficients_normalises_and_converts_units() -> None:
    got = smc.model_from_coefficients([0, 0, 6.0], [2.0, 4.0, 8.0])
    assert (got.an, got.bn, got.cn) == (2.0, 4.0, 3.0)
    got = smc.model_from_coefficients(np.array([644099.7]), (1.0, 118.1633, 783.5762), speed_unit="rpm")
    assert got.cn == pytest.approx(644.0997)
    assert smc.model_from_transfer_function(([1.0], [1.0, 2.0, 3.0])).cn == 1.0
    assert smc.model_from_coefficients(*smc.NominalModel.paper().transfer_function()) == smc.NominalModel(
        *smc.NominalModel.paper().transfer_function()[1][1:], smc.NominalModel.paper().cn
    )


def test_mimo_is_refused() -> None:
    class Fake:
        num = [[[1.0], [2.0]]]
        den = [[[1.0, 2.0, 3.0], [1.0, 2.0, 3.0]]]

    with pytest.raises(ValueError, match="single-input"):
        smc.model_from_transfer_function(Fake())


def test_identification_recovers_an_exact_fopdt() -> None:
    k, td, tau, du = 0.822, 0.009, 0.1418, 6.0
    t = np.arange(0, 2.0, 1e-4)
    y = np.where(t < td, 0.0, 1000.0 * k * du * (1 - np.exp(-(t - td) / tau)))
    ident = smc.identify_step_response(t, y, du)
    assert ident.fopdt.k == pytest.approx(k, rel=1e-3)
    assert ident.fopdt.td == pytest.approx(td, rel=1e-2)
    assert ident.fopdt.t == pytest.approx(tau, rel=1e-3)
    m = smc.NominalModel.paper()
    assert ident.model.bn == pytest.approx(m.bn, rel=2e-2)


def test_identification_of_a_simulated_plant() -> None:
    """Step the FOPDT plant from Python, identify it back."""
    plant = smc.FopdtPlant(h=1e-4)
    t = np.arange(20000) * 1e-4
    y = np.empty_like(t)
    y[0] = plant.output()[0]
    for i in range(1, t.size):
        y[i] = plant.step(6.0, 1e-4)[0]
    ident = smc.identify_step(t, y, 6.0)
    assert ident.fopdt.k == pytest.approx(0.822, rel=2e-3)
    assert ident.fopdt.t == pytest.approx(0.1418, rel=1e-2)
