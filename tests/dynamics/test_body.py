"""The blade in motion from Python: wiperrs.Body's validation and reference values, its modes
against closed forms, simulate(body=...) against SciPy's DOP853 on the issue's equations
assembled here independently, and the design file's [body] table."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import wiperrs as w
from wiperrs import reference
from wiperrs.errors import InputError

BETA_L = (4.7300408, 7.8532046, 10.9956078, 14.1371655)


def test_the_reference_body_is_the_reference_module_s() -> None:
    b = w.Body.reference()
    assert (b.mass, b.bending_stiffness, b.damping) == (
        reference.BODY_MASS, reference.BODY_BENDING_STIFFNESS, reference.BODY_DAMPING)
    assert (b.support_stiffness, b.support_damping, b.arm_mass) == (
        reference.ARM_STIFFNESS, reference.ARM_DAMPING, reference.ARM_EFFECTIVE_MASS)
    # E t b^3 / 12 of the 10 x 1.1 mm rail on its edge: 19 N m^2.
    assert b.bending_stiffness == pytest.approx(206e9 * 1.1e-3 * 0.010**3 / 12, rel=1e-12)


@pytest.mark.parametrize(("field", "value", "match"), [
    ("mass", -1.0, "mass"), ("mass", math.nan, "mass"),
    ("bending_stiffness", -1.0, "bending_stiffness"),
    ("support_stiffness", math.inf, "support_stiffness"),
    ("arm_mass", -0.1, "arm_mass"), ("mode_cutoff", 0.5, "mode_cutoff"),
])
def test_bad_values_name_the_field_and_its_range(field: str, value: float, match: str) -> None:
    values = {"mass": 0.14, "bending_stiffness": 19.0, field: value}
    with pytest.raises(InputError, match=match) as err:
        w.Body(**values)
    assert isinstance(err.value, ValueError) and "allowed" in str(err.value)


def _free(bending: float = 19.0, support: float = 0.0) -> w.Body:
    return w.Body(mass=0.14, bending_stiffness=bending, support_stiffness=support,
                  mode_cutoff=math.inf)


def test_a_free_body_has_the_free_free_beam_s_frequencies() -> None:
    blade = w.Blade.reference()
    lip = w.Lip(mass=1e-6, stiffness=1e4, damping=0.0)
    f = _free().mode_frequencies(blade, 0.5, lip=lip, count=6)
    assert f[0] < 1e-3 and f[1] < 1e-3  # translation and rotation
    exact = [b**2 * math.sqrt(19.0 / 0.14) / (2 * math.pi * blade.length**2) for b in BETA_L]
    np.testing.assert_allclose(f[2:], exact, rtol=1e-3)


def test_a_rigid_body_translates_on_the_arm_at_sqrt_k_over_m() -> None:
    blade = w.Blade.reference()
    lip = w.Lip(mass=2.6e-3, stiffness=1e4, damping=0.0)
    body = w.Body(mass=0.14, bending_stiffness=1e7, support_stiffness=1.4e4, arm_mass=0.07,
                  mode_cutoff=math.inf)
    f = body.mode_frequencies(blade, 0.5, lip=lip, count=2)
    # The lip's nodes are ds long each: its mass is m_l (L + ds) on the body.
    m = 0.14 * blade.length + 2.6e-3 * (blade.length + blade.ds) + 0.07
    translation = math.sqrt(1.4e4 / m) / (2 * math.pi)
    assert min(abs(f / translation - 1.0)) < 1e-4, (f, translation)


# --- simulate(body=...) against SciPy on the issue's equations, assembled here -------------

N, DS = 9, 0.65 / 8
RADIUS = 0.12 + DS * np.arange(N)
SUPPORT = (0.25, 0.40)
LIP = w.Lip(mass=2.6e-3, stiffness=1e4, damping=0.51, coupling_stiffness=0.34,
            coupling_damping=1.7e-5)
BODY = w.Body(mass=0.14, bending_stiffness=19.0, damping=3.5, support_stiffness=1.4e4,
              support_damping=4.7, arm_mass=0.074, mode_cutoff=math.inf)
FORCE = np.full(N, 10.0 / (N - 1))
FORCE[[0, -1]] *= 0.5
OMEGA, T_END, FS = 4.0, 0.05, 2000.0


def _shares() -> np.ndarray:
    """The share of the connector each body node's cell covers."""
    s = DS * np.arange(N)
    lo = np.maximum(np.maximum(s - DS / 2, 0.0), SUPPORT[0])
    hi = np.minimum(np.minimum(s + DS / 2, s[-1]), SUPPORT[1])
    return np.maximum(hi - lo, 0.0) / (SUPPORT[1] - SUPPORT[0])


def _matrices() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, C, K of (x, y): the lip's nodes ds long, the body's trapezoid weights (half cells
    at the free ends), bending as B/ds^3 D^T D over the interior curvatures."""
    wb = np.full(N, DS)
    wb[[0, -1]] /= 2
    a = _shares()
    lap = np.diag(np.r_[1.0, np.full(N - 2, 2.0), 1.0]) - np.eye(N, k=1) - np.eye(N, k=-1)
    d2 = np.zeros((N - 2, N))
    for i in range(N - 2):
        d2[i, i:i + 3] = (1.0, -2.0, 1.0)
    tie_k, tie_c = np.eye(N) * LIP.stiffness * DS, np.eye(N) * LIP.damping * DS
    m = np.diag(np.r_[np.full(N, LIP.mass * DS), BODY.mass * wb + BODY.arm_mass * a])
    k = np.block([[LIP.coupling_stiffness / DS * lap + tie_k, -tie_k],
                  [-tie_k, BODY.bending_stiffness / DS**3 * d2.T @ d2
                   + np.diag(BODY.support_stiffness * a) + tie_k]])
    c = np.block([[LIP.coupling_damping / DS * lap + tie_c, -tie_c],
                  [-tie_c, np.diag(BODY.damping * wb + BODY.support_damping * a) + tie_c]])
    return m, c, k


def _scipy() -> tuple[np.ndarray, np.ndarray]:
    m, c, k = _matrices()
    inv_m = 1.0 / np.diag(m)
    g1, g2, g3, g4, g5, g6 = reference.MAKKAR

    def rhs(_t: float, z: np.ndarray) -> np.ndarray:
        q, v = z[:2 * N], z[2 * N:]
        u = OMEGA * RADIUS - v[:N]
        mu = g1 * (np.tanh(g2 * u) - np.tanh(g3 * u)) + g4 * np.tanh(g5 * u) + g6 * u
        f = -k @ q - c @ v
        f[:N] += mu * FORCE
        return np.concatenate([v, inv_m * f])

    t = np.arange(round(T_END * FS) + 1) / FS
    sol = solve_ivp(rhs, (0.0, T_END), np.zeros(4 * N), method="DOP853", rtol=1e-12,
                    atol=1e-15, t_eval=t)
    assert sol.success
    return sol.y[:N].T, sol.y[N:2 * N].T


@pytest.mark.parametrize("method", ["rk4", "dopri5"])
def test_the_blade_in_motion_matches_scipy_on_the_equations_of_the_issue(method: str) -> None:
    x, y = _scipy()
    sim = w.simulate(FORCE, RADIUS, OMEGA, T_END, lip=LIP, friction=w.Stribeck.reference(),
                     body=BODY, support=SUPPORT, dt=2e-6, sample_rate=FS, method=method,
                     rtol=1e-10, atol=1e-14)
    assert sim.body_x is not None and sim.body_x.shape == sim.x.shape == x.shape
    scale = np.abs(x).max()
    assert scale > 1e-5  # the friction moves it
    np.testing.assert_allclose(sim.x, x, rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(sim.body_x, y, rtol=0, atol=1e-6 * np.abs(y).max())


def test_a_body_needs_its_support_and_none_is_the_chain_bit_for_bit() -> None:
    kw = {"lip": LIP, "friction": w.Stribeck.reference(), "dt": 2e-6, "sample_rate": FS}
    with pytest.raises(InputError, match="support"):
        w.simulate(FORCE, RADIUS, OMEGA, 0.01, body=BODY, **kw)  # type: ignore[arg-type]
    plain = w.simulate(FORCE, RADIUS, OMEGA, 0.01, **kw)  # type: ignore[arg-type]
    none = w.simulate(FORCE, RADIUS, OMEGA, 0.01, body=None, **kw)  # type: ignore[arg-type]
    assert plain.body_x is None and np.array_equal(plain.x, none.x)


def test_the_design_file_keeps_the_body(tmp_path: object) -> None:
    from pathlib import Path

    design = w.Design.reference()
    path = design.to_toml(Path(str(tmp_path)) / "d.toml")
    again = w.Design.from_toml(path)
    assert again.body == design.body and again == design
    chain = w.Design.paper_chain()
    assert w.Design.from_toml(chain.to_toml(Path(str(tmp_path)) / "c.toml")).body is None
    assert design.replace("body.bending_stiffness", 30.0).body.bending_stiffness == 30.0  # type: ignore[union-attr]


@pytest.mark.filterwarnings("ignore::wiperrs.ValidityWarning")
def test_body_on_the_design_calls_replaces_the_design_s_own() -> None:
    small = w.Design.paper_chain().with_overrides({"blade.n_nodes": 24, "t_end": 0.02})
    moving = dataclasses.replace(small, body=BODY, lip=LIP, dt=2e-6, sample_rate=FS)
    # body= is the design with that body, bit for bit; None is the paper's chain.
    a = w.run(dataclasses.replace(moving, body=None)).simulation
    b = w.run(moving, body=None).simulation
    assert b.body_x is None and np.array_equal(a.x, b.x)
    c = w.run(dataclasses.replace(moving, body=None), body=BODY).simulation
    assert np.array_equal(c.x, w.run(moving).simulation.x)
    s1 = w.chatter.analyse(small, body=BODY, modes=2)
    s2 = w.chatter.analyse(dataclasses.replace(small, body=BODY), modes=2)
    assert np.array_equal(s1.growth_rate, s2.growth_rate)
    with pytest.raises(InputError, match="body must be"):
        w.chatter.analyse(small, body="steel")  # type: ignore[arg-type]
