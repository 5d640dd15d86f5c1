"""The validity envelope: results beyond the linear lip or the Winkler lip carry warnings."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import wiperrs
from wiperrs import ValidityWarning, reference, validity


def _run(omega: float, t_end: float = 1.0) -> wiperrs.Simulation:
    d = wiperrs.Design.paper_chain()
    c = wiperrs.solve_contact(d.blade, d.screen, d.load, d.attachment)
    return wiperrs.simulate(c.force, d.blade.radius, omega, t_end, lip=d.lip,
                            friction=d.friction, dt=1e-4, sample_rate=2000.0)


def test_the_reference_run_stays_inside_the_linear_lip() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error", ValidityWarning)
        sim = _run(reference.OMEGA)
    assert sim.warnings == ()
    assert np.abs(sim.x).max() < reference.LIP_FLIP_TRAVEL


def test_a_stick_slip_run_is_returned_with_its_warnings() -> None:
    # Slow wiping puts the heel on the steep falling branch: a growing heel vibration.
    with pytest.warns(ValidityWarning, match="simulate: lip travel") as caught:
        sim = _run(0.5, t_end=2.0)
    assert len(caught) == 1
    assert any("flips over" in w for w in sim.warnings)
    travel, col = validity.lip_travel(sim.x)
    assert travel > reference.LIP_FLIP_TRAVEL and sim.nodes[col] < sim.n_nodes // 2


def test_slip_reversal_is_measured_per_node() -> None:
    slip = np.ones((100, 3))
    slip[:5, 1] = -0.1  # node 1 slides backwards 5 % of the time
    frac, col = validity.slip_reversal(slip)
    assert (frac, col) == (0.05, 1)
    msgs = validity.dynamics_warnings(np.zeros((100, 3)), slip, np.array([0, 7, 9]))
    assert len(msgs) == 1 and "node 7" in msgs[0] and "5 %" in msgs[0]


def test_a_crushed_lip_and_a_blade_on_a_point_warn() -> None:
    blade = wiperrs.Blade.reference()
    with pytest.warns(ValidityWarning, match="lip is crushed"):
        c = wiperrs.solve_contact(blade, wiperrs.Screen.arc(0.1), 400.0)
    assert c.compression.max() > reference.LIP_HEIGHT and c.warnings
    msgs = validity.contact_warnings(np.zeros(308), np.zeros(308), np.arange(308) < 3, 0.65)
    assert len(msgs) == 1 and "only 3 node(s)" in msgs[0]
    msgs = validity.contact_warnings(np.zeros(308), np.full(308, 0.4), np.ones(308, bool), 0.65)
    assert len(msgs) == 1 and "backbone deflection" in msgs[0]


def _flat_messages(x: np.ndarray, slip: np.ndarray, nodes: np.ndarray) -> tuple[str, ...]:
    """The messages as the whole-history functions find them (flat argmax: first sample in
    row order)."""
    out = []
    travel, col = validity.lip_travel(x)
    if travel > reference.LIP_FLIP_TRAVEL:
        out.append(validity._travel_message(travel, int(nodes[col])))
    frac, col = validity.slip_reversal(slip)
    if frac > reference.SLIP_REVERSAL_LIMIT:
        out.append(validity._reversal_message(frac, int(nodes[col])))
    return tuple(out)


@pytest.mark.parametrize("seed", range(6))
def test_the_envelope_in_pieces_equals_the_whole_history(seed: int) -> None:
    # Quantised values make ties (equal largest travel at several nodes and samples): the
    # node named is still the first in row order, whatever the pieces.
    rng = np.random.default_rng(seed)
    rows = int(rng.integers(1, 3000))
    x = np.round(rng.normal(0.0, 1e-3, (rows, 5)), 4)
    slip = np.round(rng.normal(0.5, 1.0, (rows, 5)), 1)
    nodes = np.array([0, 3, 9, 17, 40])
    env = validity.LipEnvelope(5)
    cuts = np.sort(rng.integers(0, rows, int(rng.integers(0, 6))))
    for a, b in zip([0, *cuts], [*cuts, rows], strict=True):
        env.update(x[a:b], slip[a:b])
        env = validity.LipEnvelope.from_state(env.state(), 5)  # as a checkpoint keeps it
    assert env.messages(nodes) == _flat_messages(x, slip, nodes)
    assert validity.dynamics_warnings(x, slip, nodes) == _flat_messages(x, slip, nodes)
