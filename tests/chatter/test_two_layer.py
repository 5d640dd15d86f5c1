"""wiperrs.chatter on the two-layer blade (a body carrying the lip) against SciPy's dense
eigensolver of matrices built here from the issue's equations, and the design-based calls
against the force-based one."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.linalg

from wiperrs import Body, Design, InputError, Lip, Stribeck, Surface, WipePattern, chatter
from wiperrs.optimise.objectives import Case, max_growth, support_shares

LIP, BODY, LAW = Lip.reference(), Body.reference(), Stribeck.reference()
SMALL = Design.reference().with_overrides({"blade.n_nodes": 41})


def _matrices(force: np.ndarray, radius: np.ndarray, omega: float, ds: float,
              support: tuple[float, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, C, K of both layers (x block, then y), from the issue's equations: trapezoid node
    weights, the connector's share of each cell, k_c / ds between lip neighbours, the bending
    energy B ds / 2 sum kappa_i^2 with free ends, the friction slope on the lip's damping (by
    a central difference of mu, independent of the core's exact slope)."""
    n = force.size
    w = np.full(n, ds)
    w[0] = w[-1] = 0.5 * ds
    length = ds * (n - 1)
    s = np.arange(n) * ds
    lo = np.maximum(np.maximum(s - ds / 2, 0.0), support[0])
    hi = np.minimum(np.minimum(s + ds / 2, length), support[1])
    a = np.maximum(hi - lo, 0.0) / (support[1] - support[0])
    h = 1e-7
    v = omega * radius
    slope = (np.asarray(LAW.mu(v + h)) - np.asarray(LAW.mu(v - h))) / (2 * h)
    lap = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    lap[0, 0] = lap[-1, -1] = 1.0
    d2 = np.zeros((n - 2, n))
    for i in range(n - 2):
        d2[i, i:i + 3] = (1.0, -2.0, 1.0)
    bend = BODY.bending_stiffness / ds**3 * d2.T @ d2
    # The lip's nodes are the paper chain's, each ds long; the body's are trapezoid cells.
    kl, cl = np.diag(LIP.stiffness * ds * np.ones(n)), np.diag(LIP.damping * ds * np.ones(n))
    m = np.diag(np.concatenate([LIP.mass * ds * np.ones(n), BODY.mass * w + BODY.arm_mass * a]))
    k = np.block([[kl + LIP.coupling_stiffness / ds * lap, -kl],
                  [-kl, bend + np.diag(BODY.support_stiffness * a) + kl]])
    c = np.block([[cl + LIP.coupling_damping / ds * lap + np.diag(slope * force), -cl],
                  [-cl, np.diag(BODY.damping * w + BODY.support_damping * a) + cl]])
    return m, c, k


def _case(n: int, omega: float) -> tuple[np.ndarray, np.ndarray, float, tuple[float, float]]:
    ds = 0.65 / (n - 1)
    force = np.full(n, 15.0 * ds)
    force[0] = force[-1] = 7.5 * ds
    return force, 0.12 + ds * np.arange(n), ds, (0.295, 0.355)


@pytest.mark.parametrize("omega", [1.0, 2.36])
def test_every_eigenvalue_equals_scipy_on_the_issues_matrices(omega: float) -> None:
    force, radius, ds, support = _case(12, omega)
    st = chatter.analyse_forces(force, radius, omega, lip=LIP, friction=LAW, node_length=ds,
                                body=BODY, support=support)
    m, c, k = _matrices(force, radius, omega, ds, support)
    d = m.shape[0]
    minv = np.diag(1.0 / np.diag(m))
    a = np.block([[np.zeros((d, d)), np.eye(d)], [-minv @ k, -minv @ c]])
    ref = scipy.linalg.eigvals(a)
    ref = ref[ref.imag >= 0]
    got = st.growth_rate + 2j * np.pi * st.frequency
    assert st.solver == "dense" and st.complete
    # 4 eigenvalues per node, each pair reported once.
    assert int(np.sum(np.where(st.frequency > 0, 2, 1))) == 4 * 12
    for z in got:
        err = np.min(np.abs(ref - z)) / max(abs(z), 1.0)
        # The slope by differences is good to ~1e-9 relative: so is the comparison.
        assert err < 1e-7, (z, err)
    for z in ref:
        assert np.min(np.abs(got - z)) / max(abs(z), 1.0) < 1e-7
    assert st.body_mode_shapes is not None and st.mode_shapes is not None
    # The shapes are eigenvectors of the QEP (x then y), residual at rounding.
    lam = got[0]
    z = np.concatenate([st.mode_shapes[0], st.body_mode_shapes[0]])
    r = (lam**2 * m + lam * c + k) @ z
    scale = abs(lam) ** 2 * np.abs(m).max() + abs(lam) * np.abs(c).max() + np.abs(k).max()
    assert np.linalg.norm(r) < 1e-9 * scale * np.linalg.norm(z)


def test_a_design_with_a_body_is_the_forces_with_its_body_and_support() -> None:
    from wiperrs import solve_contact

    d = SMALL
    c = solve_contact(d.blade, d.screen, d.load, d.attachment)
    st = chatter.analyse(d, contact=c, modes=4)
    alone = chatter.analyse_forces(c.force, d.blade.radius, d.omega, lip=d.lip,
                                   friction=d.friction, node_length=d.blade.ds, modes=4,
                                   body=d.body, support=d.support())
    np.testing.assert_array_equal(st.growth_rate, alone.growth_rate)
    chain = chatter.analyse_forces(c.force, d.blade.radius, d.omega, lip=d.lip,
                                   friction=d.friction, node_length=d.blade.ds, modes=4)
    assert not np.array_equal(chain.growth_rate, st.growth_rate)


def test_a_body_needs_its_support_and_a_support_its_body() -> None:
    force, radius, ds, support = _case(12, 1.0)
    kw = {"lip": LIP, "friction": LAW, "node_length": ds}
    with pytest.raises(InputError, match="support = None is invalid with a body"):
        chatter.analyse_forces(force, radius, 1.0, body=BODY, **kw)
    with pytest.raises(InputError, match="support is only for an analysis with a body"):
        chatter.analyse_forces(force, radius, 1.0, support=support, **kw)
    with pytest.raises(InputError, match=r"support\[1\]"):
        chatter.analyse_forces(force, radius, 1.0, body=BODY, support=(0.3, 2.0), **kw)
    with pytest.raises(InputError, match=r"body must be a wiperrs\.Body"):
        chatter.analyse_forces(force, radius, 1.0, body="steel", support=support, **kw)


def test_map_onset_and_wipe_take_the_designs_body() -> None:
    df = chatter.map(SMALL, {"omega": [1.0, 2.36]}, modes=2, progress=False)
    for row in df.itertuples():
        alone = chatter.analyse(SMALL.with_overrides({"omega": row.omega}), modes=2)
        assert row.max_growth_rate == alone.max_growth_rate and row.error is None
    assert df["max_growth_rate"].iloc[0] > 0 > df["max_growth_rate"].iloc[1]
    w = chatter.onset(SMALL, "omega", (1.0, 2.36), tol=1e-3)
    assert 1.0 < w < 2.36
    assert abs(chatter.analyse(SMALL.with_overrides({"omega": w}), modes=1)
               .max_growth_rate) < 5.0
    ws = chatter.through_wipe(SMALL, Surface.reference(), WipePattern(math.radians(90.0), 45.0),
                              angles=5, modes=2)
    assert ws.growth_rate.shape == (2, 5, 2) and np.isfinite(ws.growth_rate).all()


def test_the_two_layer_growth_gradient_against_differences_of_the_forces() -> None:
    force, radius, ds, support = _case(20, 1.2)
    w = np.full(force.size, ds)
    w[0] = w[-1] = ds / 2
    case = Case(force=force, pressure=force / w, tributary=w, speed=1.2 * radius,
                radius=radius, omega=1.2, lip=LIP, friction=LAW, contact=None, body=BODY,
                support=support)
    np.testing.assert_allclose(support_shares(20, ds, support).sum(), 1.0, rtol=1e-12)
    value, grad = max_growth(case)
    assert value > 0
    for i in (0, 7, 19):
        h = 1e-5 * force.mean()

        def at(t: float, i: int = i) -> float:
            f = force.copy()
            f[i] += t
            return float(max_growth(dataclasses.replace(case, force=f))[0])
        fd = (8 * (at(h) - at(-h)) - (at(2 * h) - at(-2 * h))) / (12 * h)
        assert abs(grad[i] - fd) <= 1e-5 * max(abs(fd), 1e-3 * np.max(np.abs(grad)))


def test_huge_mode_counts_and_a_tolerance_wider_than_the_bracket_are_named() -> None:
    # Issue 21 (4, 8): these reached int() in the core or returned the bracket's end.
    chain = Design.paper_chain()
    with pytest.raises(InputError, match=r"modes = .* allowed 1 to 1232"):
        chatter.analyse(chain, modes=10**400)
    with pytest.raises(InputError, match=r"modes = .* allowed 1 to 1232"):
        chatter.map(chain, {"omega": [1.0]}, modes=2**63, progress=False)
    with pytest.raises(InputError, match=r"tol = 1e\+308 is invalid"):
        chatter.onset(chain, "omega", (0.5, 3.0), tol=1e308)
