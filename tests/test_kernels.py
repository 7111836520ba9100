"""Kernels (docs/theory.md §1.1): normalisation, gradient, support."""

import math

import numpy as np
import pytest

from slosh_fmu.errors import ParameterError
from slosh_fmu.sph import kernels


@pytest.mark.parametrize("name", list(kernels.KERNELS))
def test_kernel_integrates_to_one(name):
    # 2D radial integral 2 pi int_0^{kh} r W dr by Simpson's rule on 20001 points:
    # quadrature error ~1e-12, far below the 1e-9 asserted.
    info = kernels.KERNELS[name]
    h = 0.013
    r = np.linspace(0.0, info.support * h, 20001)
    wv = np.array([kernels.w(info.id, ri, h) for ri in r])
    from scipy.integrate import simpson
    assert simpson(2 * math.pi * r * wv, x=r) == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("name", list(kernels.KERNELS))
def test_gradient_is_the_derivative(name):
    # central differences with step 1e-6 h: truncation ~1e-12 relative, round-off ~1e-9.
    info = kernels.KERNELS[name]
    h = 0.02
    for q in np.linspace(0.05, info.support - 0.05, 37):
        r = q * h
        d = 1e-6 * h
        num = (kernels.w(info.id, r + d, h) - kernels.w(info.id, r - d, h)) / (2 * d)
        assert kernels.dwdr(info.id, r, h) == pytest.approx(num, rel=1e-6, abs=1e-6 / h**3)


@pytest.mark.parametrize("name", list(kernels.KERNELS))
def test_compact_support_and_continuity_at_the_edge(name):
    info = kernels.KERNELS[name]
    h = 1.0
    assert kernels.w(info.id, info.support * h, h) == 0.0
    assert kernels.dwdr(info.id, info.support * h * 1.01, h) == 0.0
    # the shifted Gaussian reaches zero at 3h continuously: W(3h - eps) ~ eps
    assert abs(kernels.w(info.id, info.support * h * (1 - 1e-8), h)) < 1e-6


def test_gaussian_matches_the_papers_formula_inside():
    # shifted/renormalised Gaussian differs from exp(-q^2)/(pi h^2) by < 2e-3 relative
    # for q <= 1 (exp(-9) = 1.2e-4 shift, 10 exp(-9) renormalisation).
    h = 0.03
    for q in (0.0, 0.5, 1.0):
        paper = math.exp(-q * q) / (math.pi * h * h)
        assert kernels.w(kernels.GAUSSIAN, q * h, h) == pytest.approx(paper, rel=2e-3)


def test_unknown_kernel_lists_the_valid_names():
    with pytest.raises(ParameterError, match="kernel = 'quintic'.*gaussian"):
        kernels.kernel_info("quintic")


@pytest.mark.parametrize("name", list(kernels.KERNELS))
def test_w_and_f_is_w_and_dwdr_over_r(name):
    # the symmetric loop's division-free form against w and dwdr (round-off)
    info = kernels.KERNELS[name]
    h = 0.013
    for q in np.linspace(0.01, info.support + 0.2, 61):
        r = q * h
        wv, f = kernels.w_and_f(info.id, r, h)
        assert wv == pytest.approx(kernels.w(info.id, r, h), rel=1e-13, abs=1e-300)
        assert f == pytest.approx(kernels.dwdr(info.id, r, h) / r, rel=1e-13, abs=1e-300)
