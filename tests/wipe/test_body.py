"""simulate_wipe with a body (the blade in motion): the two-layer wipe against SciPy on a small
blade, the store and resume bit for bit with the body's modal state, the design's body used,
and the refusals that name what is wrong."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from wiperrs import (
    Blade,
    Body,
    Design,
    Lip,
    Stribeck,
    Surface,
    WipePattern,
    WipeProgress,
    WipeRun,
    cases,
    contact_through_arc,
    simulate_wipe,
)
from wiperrs.errors import InputError, StabilityError

# The paper's chain through the reversals leaves the linear lip (its heel travels 1.25 mm,
# past the 1 mm flip travel, and the slip runs against the conveyor for ~2 % of the time as
# the lip flips): simulate_wipe rightly warns of it. Here only that run-level warning is
# expected; tests/wipe/test_validity.py checks it, and any other warning still fails.
pytestmark = pytest.mark.filterwarnings("ignore:simulate_wipe:wiperrs.errors.ValidityWarning")

#: A fast wipe (two cycles a second): a short run passes reversals.
PATTERN = WipePattern(math.radians(90.0), 120.0)
SURFACE = Surface.reference()
BLADE = Blade.reference().with_(n_nodes=13, precurvature=0.9)
#: Every body mode kept: the wipe's modal body is then the nodal two-layer model exactly.
BODY = replace(Body.reference(), mode_cutoff=math.inf)
#: The light lip tip on the body needs steps of 5e-6 s through the reversals.
PIECES: dict[str, Any] = {"blade": BLADE, "lip": Lip.reference(), "body": BODY, "dt": 5e-6,
                          "sample_rate": 2000.0, "progress": False, "spectrum": 64}
DURATION = 0.6


def _shares(blade: Blade, start: float, end: float) -> np.ndarray:
    """The fraction of the connector ``[start, end]`` each node's cell covers."""
    s, ds = blade.s, blade.ds
    lo = np.maximum(np.maximum(s - ds / 2, 0.0), start)
    hi = np.minimum(np.minimum(s + ds / 2, blade.length), end)
    return np.maximum(hi - lo, 0.0) / (end - start)


def _two_layer_rhs(blade: Blade, lip: Lip, body: Body, support: tuple[float, float],
                   arc: Any, pattern: WipePattern, law: Any) -> Any:
    """The issue's two-layer equations on the nodes, built here from the contract: lip tip
    ``x`` on nodes ``ds`` long (the paper chain's), body ``y`` on its cells ``w_i`` (``ds``,
    ``ds/2`` at the free ends) bending by
    ``B D^T D / ds^3``, the arm over the connector (``K_a``, ``C_a``, ``m_a`` by share)."""
    n, ds = blade.n_nodes, blade.ds
    w = np.full(n, ds)
    w[[0, -1]] = ds / 2
    a = _shares(blade, *support)
    lap = 2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)
    lap[0, 0] = lap[-1, -1] = 1.0
    d2 = np.zeros((n - 2, n))
    for i in range(n - 2):
        d2[i, i:i + 3] = [1.0, -2.0, 1.0]
    bend = body.bending_stiffness / ds**3 * d2.T @ d2
    m_l, m_b = lip.mass * ds, body.mass * w + body.arm_mass * a
    c_b, k_a = body.damping * w + body.support_damping * a, body.support_stiffness * a
    kc, cc = lip.coupling_stiffness / ds * lap, lip.coupling_damping / ds * lap

    angles, forces, r = np.asarray(arc.theta), np.asarray(arc.force), blade.radius
    mu = law._spec().mu  # the law's own values (law.mu without its input checks)

    def force_at(theta: float) -> np.ndarray:
        # N_i(theta), linear between the table's angles (as arc.force_at, without its checks).
        j = int(np.clip(np.searchsorted(angles, theta) - 1, 0, angles.size - 2))
        f = np.clip((theta - angles[j]) / (angles[j + 1] - angles[j]), 0.0, 1.0)
        out: np.ndarray = forces[j] + f * (forces[j + 1] - forces[j])
        return out

    def rhs(t: float, u: np.ndarray) -> np.ndarray:
        x, y, vx, vy = u[:n], u[n:2 * n], u[2 * n:3 * n], u[3 * n:]
        tie = lip.stiffness * ds * (x - y) + lip.damping * ds * (vx - vy)
        friction = mu(pattern.omega(t) * r - vx) * force_at(pattern.theta(t))
        ax = (friction - tie - kc @ x - cc @ vx) / m_l
        ay = (tie - bend @ y - k_a * y - c_b * vy) / m_b
        return np.concatenate([vx, vy, ax, ay])

    return rhs


def test_the_two_layer_wipe_converges_to_scipy_on_a_small_blade() -> None:
    # Through the outer reversal (0.25 s). RK4 at 5e-6 s sits near the lip tip's stiff
    # friction rate there (8.6e-5 of the peak, measured); halving dt gains fourth order.
    law = Stribeck.reference()
    arc = contact_through_arc(BLADE, SURFACE, PATTERN, cases.NOMINAL_LOAD, n_angles=61)
    runs = [simulate_wipe(None, SURFACE, PATTERN, 0.3, friction=law, n_angles=61,
                          **{**PIECES, "spectrum": False, "dt": dt}) for dt in (2.5e-6, 1.25e-6)]
    run = runs[-1]
    assert run.body_x is not None and run.body_x.shape == run.x.shape == (601, 13)
    support = Design.reference().with_overrides({"blade": BLADE}).support()
    assert run.config["support"] == list(support)
    rhs = _two_layer_rhs(BLADE, Lip.reference(), BODY, support, arc, PATTERN, law)
    sol = solve_ivp(rhs, (0.0, run.t[-1]), np.zeros(4 * 13), method="DOP853", t_eval=run.t,
                    rtol=1e-11, atol=1e-15, max_step=2e-4)
    assert sol.success
    for layer, got in (("lip", "x"), ("body", "body_x")):
        want = sol.y[:13].T if layer == "lip" else sol.y[13:26].T
        scale = np.abs(want).max()
        assert scale > 1e-6
        errors = [np.abs(getattr(r, got) - want).max() / scale for r in runs]
        assert errors[1] < 2e-6 and errors[1] < errors[0] / 8.0, (layer, errors)
    # The lip tip travels on the body: the body moves with it but less.
    travel = np.abs(run.x - run.body_x).max()
    assert 0.0 < travel < np.abs(run.x).max()


def _arrays(run: WipeRun) -> dict[str, np.ndarray]:
    out = {n: np.asarray(getattr(run, n)) for n in ("t", "x", "v", "body_x", "body_v")}
    assert run.spectrum is not None and run.strokes is not None
    out["psd"] = run.spectrum.psd
    out["strokes.p2p"] = np.asarray(run.strokes.p2p)
    return out


def _assert_identical(a: WipeRun, b: WipeRun) -> None:
    aa, bb = _arrays(a), _arrays(b)
    for name in aa:
        assert aa[name].shape == bb[name].shape, name
        assert np.array_equal(aa[name], bb[name]), name


@pytest.fixture(scope="module")
def whole(tmp_path_factory: pytest.TempPathFactory) -> WipeRun:
    path = tmp_path_factory.mktemp("body") / "run.wipe"
    return simulate_wipe(None, SURFACE, PATTERN, DURATION, store=path, chunk=0.1,
                         velocity=True, **PIECES)


def test_the_store_holds_the_body_and_matches_memory(whole: WipeRun) -> None:
    assert whole.complete and whole.body_x is not None and whole.body_v is not None
    assert whole.body_x.shape == whole.x.shape == (1201, 13)
    mem = simulate_wipe(None, SURFACE, PATTERN, DURATION, chunk=0.17, velocity=True, **PIECES)
    _assert_identical(whole, mem)
    assert np.all(np.asarray(whole.body_x)[0] == 0.0)
    assert np.abs(np.asarray(mem.body_x)).max() > 1e-7
    again = WipeRun.open(whole.store)  # type: ignore[arg-type]
    np.testing.assert_array_equal(again.body_x[::7, 3], np.asarray(mem.body_x)[::7, 3])
    ds = again.to_xarray()
    assert ds["body_x"].attrs["units"] == "m" and ds["body_v"].dims == ("time", "node")
    np.testing.assert_array_equal(ds["body_x"].values, np.asarray(mem.body_x))


def test_an_interrupted_body_run_resumes_bit_for_bit(tmp_path: Path, whole: WipeRun) -> None:
    path = tmp_path / "cut.wipe"
    seen: list[WipeProgress] = []

    def stop(p: WipeProgress) -> None:
        seen.append(p)
        if len(seen) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        simulate_wipe(None, SURFACE, PATTERN, DURATION, store=path, chunk=0.1, velocity=True,
                      **{**PIECES, "progress": stop})
    part = WipeRun.open(path)
    assert not part.complete and part.samples == 401
    np.testing.assert_array_equal(np.asarray(part.body_x), np.asarray(whole.body_x)[:401])
    # The resume starts from the saved modal state: the rest equals the uninterrupted run.
    done = simulate_wipe(None, SURFACE, PATTERN, DURATION, store=path, chunk=0.1,
                         velocity=True, resume=True, **PIECES)
    _assert_identical(done, whole)


def test_a_body_store_is_not_resumed_as_another_run(tmp_path: Path) -> None:
    path = tmp_path / "b.wipe"
    simulate_wipe(None, SURFACE, PATTERN, 0.1, store=path, chunk=0.05, **PIECES)
    chain = {**PIECES, "body": None, "lip": Lip.paper_chain()}
    with pytest.raises(InputError, match=r"different run: .*body"):
        simulate_wipe(None, SURFACE, PATTERN, 0.2, store=path, chunk=0.05, resume=True,
                      **chain)
    stiffer = replace(BODY, support_stiffness=2.0 * BODY.support_stiffness)
    with pytest.raises(InputError, match="different run: body"):
        simulate_wipe(None, SURFACE, PATTERN, 0.2, store=path, chunk=0.05, resume=True,
                      **{**PIECES, "body": stiffer})


def test_the_design_body_is_used_and_keywords_win() -> None:
    design = Design.reference().with_overrides({"blade": BLADE})
    assert design.body is not None
    opts = {"progress": False, "spectrum": False, "stroke_stats": False,
            "sample_rate": 2000.0, "dt": 5e-6}
    by_design = simulate_wipe(design, SURFACE, PATTERN, 0.05, **opts)
    assert by_design.body_x is not None and by_design.config["body"]["mass"] == design.body.mass
    by_keywords = simulate_wipe(None, SURFACE, PATTERN, 0.05, blade=BLADE, lip=design.lip,
                                body=design.body, friction=design.friction, load=design.load,
                                attachment=design.attachment, **opts)
    np.testing.assert_array_equal(by_design.x, by_keywords.x)
    np.testing.assert_array_equal(by_design.body_x, by_keywords.body_x)
    # The paper's chain has no body samples, and its config no body key (stores as before).
    chain = simulate_wipe(Design.paper_chain().with_overrides({"blade": BLADE}), SURFACE,
                          PATTERN, 0.05, **opts)
    assert chain.body_x is None and "body" not in chain.config


def test_body_refusals_are_named() -> None:
    with pytest.raises(InputError, match=r"body must be a wiperrs\.Body"):
        simulate_wipe(None, SURFACE, PATTERN, 0.05, **{**PIECES, "body": "steel"})
    with pytest.raises(InputError, match="connector_length = 0"):
        simulate_wipe(None, SURFACE, PATTERN, 0.05,
                      **{**PIECES, "blade": BLADE.with_(connector_length=0.0)})
    # Twice the reference's step is beyond the lip tip's limit at the reversals.
    with pytest.raises(StabilityError, match=r"dt = 0\.00001 s is beyond"):
        simulate_wipe(dataclasses.replace(Design.reference().with_overrides({"blade": BLADE}),
                                          dt=1e-5), SURFACE, PATTERN, 0.05, progress=False)
    assert simulate_wipe(None, SURFACE, PATTERN, 0.01, blade=BLADE, body=BODY,
                         progress=False).dt == 5e-6
