"""Independent references for the study tests: Table 1 typed in, the closed form
(13)-(15) of the paper solved by brentq."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from flexarm.description import ArmDescription, FlexibleLink, Joint, TipPayload

# Table 1 of the paper, typed in here (independent of the shipped preset).
L1, L2, M1, M2, EI = 0.589, 0.575, 0.165, 0.161, 5.434
MH2, JH1, JH2, MP = 0.347, 0.0001486, 0.00041, 0.113


def table1_arm() -> ArmDescription:
    return ArmDescription(
        links=(
            FlexibleLink(length=L1, linear_density=M1 / L1, flexural_rigidity=EI),
            FlexibleLink(length=L2, linear_density=M2 / L2, flexural_rigidity=EI),
        ),
        joints=(
            Joint(stiffness=150.0, hub_inertia=JH1),
            Joint(stiffness=150.0, hub_mass=MH2, hub_inertia=JH2),
        ),
        payload=TipPayload(mass=MP),
    )


def closed_form(beta, sigma, rho, EI, M, J, MD, l):
    """Delta_1 + Delta_2 / sigma of the paper's (13)-(15), with the erratum of
    MODEL.md (M J beta^4 / rho^2 in (15)); sigma = inf gives Delta_1."""
    bl = beta * l
    s, c, sh, ch = math.sin(bl), math.cos(bl), math.sinh(bl), math.cosh(bl)
    d1 = (
        1
        + c * ch
        - beta * M / rho * (s * ch - c * sh)
        - beta**3 * J / rho * (s * ch + c * sh)
        + beta**4 * M * J / rho**2 * (1 - c * ch)
        - MD**2 * beta**4 / rho**2 * (1 - c * ch)
        - 2 * MD * beta**2 / rho * s * sh
    )
    if math.isinf(sigma):
        return d1
    d2 = (
        EI
        * beta
        * (
            c * sh
            - s * ch
            - 2 * M * beta / rho * s * sh
            - 2 * J * beta**3 / rho * c * ch
            - M * J * beta**4 / rho**2 * (c * sh - s * ch)
            - 2 * MD * beta**2 / rho * (c * sh + s * ch)
            - MD**2 * beta**4 / rho**2 * (s * ch - c * sh)
        )
    )
    return d1 + d2 / sigma


def closed_form_frequencies(sigma, rho, EI, M, J, MD, l, n=2):
    """First n roots [Hz] by a sign-change scan and brentq (dense enough for
    Omega < 12, where the first two roots of these links lie)."""
    grid = np.linspace(1e-4, 12.0, 6001) / l
    vals = [closed_form(b, sigma, rho, EI, M, J, MD, l) for b in grid]
    roots = []
    for a in range(len(grid) - 1):
        if vals[a] * vals[a + 1] < 0:
            roots.append(
                brentq(
                    closed_form,
                    grid[a],
                    grid[a + 1],
                    xtol=1e-14,
                    args=(sigma, rho, EI, M, J, MD, l),
                )
            )
        if len(roots) == n:
            break
    return np.array([b**2 * math.sqrt(EI / rho) / (2 * math.pi) for b in roots])


def table1_reference(sigma):
    """f11 f12 f21 f22 [Hz] from the closed form with the paper's tip loads:
    M_L1 = m2 + m_h2 + m_p, J_L1 = J_o2 + J_h2 + J_p + m_p l2^2,
    MD_1 = m2 d2 + m_p l2 (d2 = l2/2, stretched arm), M_L2 = m_p, J_L2 = J_p = 0."""
    rho1, rho2 = M1 / L1, M2 / L2
    ML1 = M2 + MH2 + MP
    JL1 = rho2 * L2**3 / 3 + JH2 + MP * L2**2
    MD1 = M2 * L2 / 2 + MP * L2
    f1 = closed_form_frequencies(sigma, rho1, EI, ML1, JL1, MD1, L1)
    f2 = closed_form_frequencies(sigma, rho2, EI, MP, 0.0, 0.0, L2)
    return np.concatenate([f1, f2])


@pytest.fixture(scope="session")
def table1():
    """The Table 1 arm, typed in from the paper."""
    return table1_arm()


@pytest.fixture(scope="session")
def reference_frequencies():
    """f11 f12 f21 f22 [Hz] of the Table 1 arm at a stiffness, by the closed form."""
    return table1_reference


@pytest.fixture(scope="session")
def closed_form_roots():
    """First roots [Hz] of (13) for one link: (sigma, rho, EI, M, J, MD, l, n)."""
    return closed_form_frequencies
