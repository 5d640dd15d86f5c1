"""What the optimiser must reach, against closed forms and the base design (issue 14)."""

import dataclasses

import numpy as np
import pytest

import wiperrs
from wiperrs.contact.solve import _solver

pytestmark = pytest.mark.filterwarnings("ignore::wiperrs.errors.ValidityWarning")


@pytest.fixture(scope="module")
def reference() -> wiperrs.Design:
    return wiperrs.Design.paper_chain()


def _uniform_reaction_gap(design: wiperrs.Design) -> np.ndarray:
    """The discrete closed form, by a direct linear solve independent of the optimiser and
    of the adjoint: in full contact the nodal forces are affine in the pre-curvature,
    ``N = A kappa + b``, so central differences give ``A`` exactly (to round-off); the
    minimum-norm ``kappa`` with ``N`` the uniform reaction ``F w_i / L`` and its initial gap
    (unique, while ``kappa`` is unique only up to two end-localised patterns whose nodal
    heights are a line)."""
    blade = design.blade
    solver = _solver(blade, design.attachment)
    kind, screen = design.screen.resolve(blade.n_nodes)
    kappa0 = blade.precurvature_array().copy()

    def forces(kappa: np.ndarray) -> np.ndarray:
        out = solver.solve(precurvature=kappa, screen_kind=kind, screen=screen,
                           load=design.load)
        assert out[4].all(), "the linearisation needs full contact"
        return np.asarray(out[0])

    n, h = blade.n_nodes, 1e-3
    b = forces(kappa0)
    a = np.empty((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        a[:, j] = (forces(kappa0 + e) - forces(kappa0 - e)) / (2 * h)
    w = np.full(n, blade.ds)
    w[[0, -1]] *= 0.5
    target = design.load * w / blade.length
    kappa = kappa0 + np.linalg.lstsq(a, target - b, rcond=1e-12)[0]
    return np.asarray(solver.solve(precurvature=kappa, screen_kind=kind, screen=screen,
                                   load=design.load)[3])


def test_uniform_pressure_per_element_from_a_flat_blade_is_the_closed_form(
        reference: wiperrs.Design) -> None:
    flat = dataclasses.replace(reference, blade=reference.blade.with_(precurvature=0.0))
    best = wiperrs.optimise_blade(flat, objective="uniform-pressure", knots="element",
                                  progress=False, tolerance=1e-16)
    assert best.converged, best.message
    assert best.before.in_contact[0].sum() < 200  # the flat start lifts off at both ends
    p = best.after.pressure[0]
    uniform = reference.load / reference.blade.length
    assert np.max(np.abs(p / uniform - 1.0)) <= 1e-6
    gap = best.after.initial_gap[0]
    closed = _uniform_reaction_gap(best.design)
    assert np.max(np.abs(gap - closed)) <= 1e-6 * np.max(np.abs(closed))
    # Against the continuous rule kappa_s + M/EI: the discretisation's O(ds^2) away from the
    # connector's ends (where the element EI is length-weighted) and the blade's ends.
    rule = wiperrs.design_precurvature(
        length=0.65, n_nodes=308, ei=reference.blade.ei, load=reference.load,
        screen_curvature=0.1, connector_length=0.06, connector_stiffness_factor=20.0)
    s = reference.blade.s
    away = (np.abs(np.abs(s - 0.325) - 0.03) > 0.01) & (s > 0.01) & (s < 0.64)
    found = best.blade.precurvature_array()
    assert np.max(np.abs(found - rule)[away]) <= 2e-3 * np.max(np.abs(rule))


@pytest.mark.parametrize("curvature", [0.05, 0.3])
def test_a_12_knot_spline_reaches_uniform_pressure_within_2_percent(
        reference: wiperrs.Design, curvature: float) -> None:
    # Off the reference's design screen (on it, the reference presses uniformly already).
    base = dataclasses.replace(reference, screen=wiperrs.Screen.arc(curvature))
    best = wiperrs.optimise_blade(base, objective="uniform-pressure", progress=False)
    assert best.converged and best.objective <= 0.02
    assert best.objective < best.objective_before[0]
    p = best.after.pressure[0]
    assert np.std(p) / np.mean(p) == pytest.approx(best.objective, rel=1e-9)


def test_uniform_friction_within_1_percent_needs_the_attachment_to_move(
        reference: wiperrs.Design) -> None:
    mu = reference.friction.mu(reference.omega * reference.blade.radius)
    fixed = wiperrs.optimise_blade(reference, progress=False)
    moved = wiperrs.optimise_blade(reference, vary=("precurvature", "attachment"),
                                   progress=False)
    assert moved.converged and moved.objective <= 0.01
    q = mu * moved.after.pressure[0]
    assert np.std(q) / np.mean(q) == pytest.approx(moved.objective, rel=1e-9)
    # Uniform friction asks p ~ 1/mu, whose centroid the moment balance puts at the
    # attachment point: with it held at mid-length, no pre-curvature can reach 1 %.
    s = reference.blade.s
    centroid = float(np.sum(s / mu) / np.sum(1.0 / mu)) / reference.blade.length
    assert moved.design.attachment == pytest.approx(centroid, abs=2e-3)
    assert fixed.converged and fixed.objective > 0.02
    # The reference presses uniformly at its design point: with the attachment held the
    # 12-knot space holds nothing better than it, and the base is what comes back.
    assert fixed.objective == fixed.objective_before[0] and "returning the base" in \
        fixed.message


def test_the_reference_presses_uniformly_on_its_design_screen(
        reference: wiperrs.Design) -> None:
    c = wiperrs.solve_contact(reference.blade, reference.screen, reference.load,
                              reference.attachment)
    assert np.max(np.abs(c.pressure / (reference.load / reference.blade.length) - 1)) <= 1e-5


def test_three_screens_worst_case_never_worse_on_any(reference: wiperrs.Design) -> None:
    best = wiperrs.optimise_blade(reference, screens=[0.2, 0.5, 0.8], progress=False)
    assert best.converged, best.message
    assert np.all(best.objective_after <= best.objective_before * (1 + 1e-8))
    assert best.objective < best.objective_before.max()
    table = best.table()
    assert list(table["case"]) == ["curvature 0.2 1/m", "curvature 0.5 1/m",
                                   "curvature 0.8 1/m"]
    np.testing.assert_allclose(table["improvement"],
                               best.objective_before - best.objective_after)


def test_through_the_arc_of_the_reference_surface(reference: wiperrs.Design) -> None:
    pattern = wiperrs.WipePattern(arc=np.radians(90.0), cycles_per_minute=45.0)
    best = wiperrs.optimise_blade(reference, surface=wiperrs.Surface.reference(),
                                  pattern=pattern, progress=False)
    assert len(best.cases) == 40
    assert np.all(best.objective_after <= best.objective_before * (1 + 1e-8))
    assert best.objective < best.objective_before.max()
    # The speeds are the pattern's at each angle, all on the outward stroke, none zero.
    assert np.all(best.omega > 0) and best.omega.max() <= 0.5 * pattern.arc * 2 * np.pi \
        * pattern.frequency * (1 + 1e-12)


def test_the_optimum_round_trips_through_toml(reference: wiperrs.Design, tmp_path) -> None:
    base = dataclasses.replace(reference, screen=wiperrs.Screen.arc(0.3))
    best = wiperrs.optimise_blade(base, vary=("precurvature", "ei"), knots=8,
                                  max_iterations=30, progress=False)
    assert best.blade.ei_profiled
    path = best.design.to_toml(tmp_path / "best.toml")
    again = wiperrs.Design.from_toml(path)
    assert again == best.design
    c = wiperrs.solve_contact(again.blade, again.screen, again.load, again.attachment)
    np.testing.assert_array_equal(c.force, best.after.force[0])


def test_min_growth_lowers_the_largest_growth_rate(reference: wiperrs.Design) -> None:
    slow = dataclasses.replace(reference, omega=1.0)  # unstable at 1 rad/s
    best = wiperrs.optimise_blade(slow, objective="min-growth", max_iterations=40,
                                  progress=False)
    before = wiperrs.chatter.analyse(slow, modes=6).max_growth_rate
    after = wiperrs.chatter.analyse(best.design, modes=6).max_growth_rate
    assert after < before
    assert best.objective == pytest.approx(after, rel=1e-9)


def test_a_stopped_optimiser_says_so_and_keeps_its_best_point(
        reference: wiperrs.Design) -> None:
    best = wiperrs.optimise_blade(reference, screens=[0.2, 0.5, 0.8], max_iterations=2,
                                  progress=False)
    assert not best.converged
    assert "Iteration limit" in best.message and "best feasible point" in best.message
    assert np.all(best.objective_after <= best.objective_before * (1 + 1e-8))
    assert "NOT converged" in repr(best)


def test_the_plot(reference: wiperrs.Design, tmp_path) -> None:
    best = wiperrs.optimise_blade(reference, screens=[0.2, 0.5, 0.8], vary=(
        "precurvature", "ei"), max_iterations=20, progress=False)
    fig = best.plot(tmp_path / "opt.png")
    assert (tmp_path / "opt.png").stat().st_size > 10_000
    assert len(fig.axes) >= 4
