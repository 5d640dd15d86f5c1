"""The optimiser's gradients (core adjoint + the design vector's chain rule) against
fourth-order central differences of the same evaluation, every free value of every block."""

import dataclasses

import numpy as np
import pytest

import wiperrs
from wiperrs.chatter import analyse_forces
from wiperrs.optimise.objectives import Case, check_objective, max_growth
from wiperrs.optimise.problem import Problem, cases, tributary
from wiperrs.optimise.variables import design_vector

pytestmark = pytest.mark.filterwarnings("ignore::wiperrs.errors.ValidityWarning")


def _off_design() -> wiperrs.Design:
    """The reference on a screen it was not designed for: its pressure is uneven there (on
    its design screen it is uniform, every node ties for the smallest compression and the
    smooth minimum is at its most curved, which no difference step resolves to 1e-6)."""
    return dataclasses.replace(wiperrs.Design.paper_chain(), screen=wiperrs.Screen.arc(0.3))


def _problem(design: wiperrs.Design, vary: tuple[str, ...], objective: object,
             knots: int | str = 12, screens: list[float] | None = None) -> Problem:
    vector = design_vector(design.blade, design.load, design.attachment, vary, knots, None)
    goal = check_objective(objective)
    needs = any(n not in ("uniform-pressure", "uniform-friction", "min-growth")
                for n, _, _ in goal.terms)
    return Problem(design, vector, cases(design, screens, None, None), goal, needs)


def _central(f: object, x: np.ndarray, j: int, h: float) -> float:
    def at(t: float) -> float:
        y = x.copy()
        y[j] += t
        return float(f(y))  # type: ignore[operator]
    return (8 * (at(h) - at(-h)) - (at(2 * h) - at(-2 * h))) / (12 * h)


def _check(problem: Problem, what: str, rel: float = 1e-6) -> None:
    x = problem.vector.start.copy()
    e = problem.evaluate(x)
    grad = e.objective_grad[0] if what == "objective" else e.margin_grad[0]
    scale = np.max(np.abs(grad))
    assert scale > 0
    for j in range(x.size):
        h = 1e-2 * problem.vector.typical[j]
        fd = _central(lambda y: getattr(problem.evaluate(y), what)[0], x, j, h)
        # Relative 1e-6, or 1e-8 of the largest component where a component is tiny.
        assert abs(grad[j] - fd) <= 1e-6 * max(abs(fd), 1e-2 * scale), (what, j, grad[j], fd)


@pytest.mark.parametrize("objective", ["uniform-pressure", "uniform-friction", "min-growth"])
def test_every_variable_of_every_objective(objective: str) -> None:
    problem = _problem(_off_design(), ("precurvature", "attachment", "load"), objective)
    _check(problem, "objective")


def test_the_full_contact_margin_through_the_compression() -> None:
    _check(_problem(_off_design(), ("precurvature", "attachment", "load"),
                    "uniform-pressure"), "margin")


def test_an_ei_profile_and_a_weighted_objective() -> None:
    problem = _problem(_off_design(), ("ei",),
                       {"uniform-pressure": 1.0, "uniform-friction": 2.0})
    _check(problem, "objective")
    _check(problem, "margin")


def test_knots_per_element_on_a_screen_the_blade_lifts_off() -> None:
    d = wiperrs.Design.paper_chain()
    d = dataclasses.replace(d, screen=wiperrs.Screen.arc(0.6))
    problem = _problem(d, ("precurvature",), "uniform-pressure", knots="element")
    e = problem.evaluate(problem.vector.start)
    assert e.margin[0] < 0  # lifted off: the margin still has a gradient
    x = problem.vector.start
    for j in (0, 40, 154, 300):
        h = 1e-2 * problem.vector.typical[j]
        fd = _central(lambda y: problem.evaluate(y).margin[0], x, j, h)
        assert abs(e.margin_grad[0][j] - fd) <= 1e-6 * max(abs(fd), 1e-3)


def test_the_growth_rate_sensitivity_against_differences_of_the_forces() -> None:
    d = wiperrs.Design.paper_chain()
    contact = wiperrs.solve_contact(d.blade, d.screen, d.load, d.attachment)
    omega = 1.0  # unstable here: the rightmost mode is a chatter mode
    case = Case(force=contact.force, pressure=contact.pressure,
                tributary=tributary(d.blade.n_nodes, d.blade.ds),
                speed=omega * d.blade.radius, radius=d.blade.radius, omega=omega, lip=d.lip,
                friction=d.friction, contact=None)
    value, grad = max_growth(case)
    assert value == pytest.approx(analyse_forces(contact.force, d.blade.radius, omega,
                                                 lip=d.lip, friction=d.friction,
                                                 modes=6).max_growth_rate, rel=1e-12)
    for i in (0, 100, 200, 307):
        h = 1e-5 * contact.force.mean()

        def at(t: float, i: int = i) -> float:
            f = contact.force.copy()
            f[i] += t
            return float(max_growth(dataclasses.replace(case, force=f))[0])
        fd = (8 * (at(h) - at(-h)) - (at(2 * h) - at(-2 * h))) / (12 * h)
        assert abs(grad[i] - fd) <= 1e-6 * max(abs(fd), 1e-3 * np.max(np.abs(grad)))


def test_a_callable_objective_by_differences_and_by_its_own_gradient() -> None:
    d = wiperrs.Design.paper_chain()

    def heel_share(c: wiperrs.Contact) -> float:
        return float(c.force[:30].sum() / c.force.sum())

    def heel_share_exact(c: wiperrs.Contact) -> tuple[float, np.ndarray]:
        total = c.force.sum()
        g = -np.full(c.force.size, c.force[:30].sum() / total**2)
        g[:30] += 1.0 / total
        return float(c.force[:30].sum() / total), g

    by_diff = _problem(d, ("precurvature",), heel_share).evaluate(
        design_vector(d.blade, d.load, d.attachment, ("precurvature",), 12, None).start)
    exact = _problem(d, ("precurvature",), heel_share_exact)
    ee = exact.evaluate(exact.vector.start)
    np.testing.assert_allclose(by_diff.objective_grad, ee.objective_grad, rtol=1e-5,
                               atol=1e-7 * np.max(np.abs(ee.objective_grad)))
    _check(exact, "objective")
