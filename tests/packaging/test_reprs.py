"""Result objects summarise themselves (shapes, key figures, units), as xarray and pandas do."""

from __future__ import annotations

import pytest

import wiperrs

# Short runs chosen for their outputs' shapes: the lip model's validity is not the subject.
pytestmark = pytest.mark.filterwarnings("ignore::wiperrs.errors.ValidityWarning")

#: A repr is a few lines, never the arrays (a 308-node result used to print ~30-45 kB).
MAX_REPR = 2000


@pytest.fixture(scope="module")
def result() -> wiperrs.RunResult:
    design = wiperrs.Design.paper_chain().replace("t_end", 0.05)
    return wiperrs.run(design, energy=True)


def test_contact_repr_has_the_key_figures(result: wiperrs.RunResult) -> None:
    c, b = result.contact, result.design.blade
    text = repr(c)
    assert len(text) < MAX_REPR
    assert text.startswith(f"<wiperrs.Contact: {b.n_nodes} nodes on {b.length:.4g} m, load "
                           f"{c.load:.4g} N")
    assert f"heel {c.heel_force:.4g}" in text and f"tip {c.tip_force:.4g}" in text
    assert "pressure (N/m)" in text
    # Each number says what it is: region sums, a nodal maximum, point pressures.
    assert f"regions' force (N)  heel {c.heel_force:.4g}, middle {c.centre_force:.4g}, tip " \
           f"{c.tip_force:.4g} (each on 10 % of the length)" in text
    peak = int(c.force.argmax())
    assert f"nodal force (N)     largest {c.force[peak]:.4g} at node {peak}, total " \
           f"{c.force.sum():.4g}" in text
    assert f"pressure (N/m)      heel {c.heel_pressure:.4g}, centre {c.centre_pressure:.4g}, " \
           f"tip {c.tip_pressure:.4g}; " in text
    n_in = int(c.in_contact.sum())
    assert f"{n_in} of {b.n_nodes} nodes ({100 * n_in / b.n_nodes:.0f} %)" in text
    assert f"curvature {result.design.screen.curvature:.4g} 1/m" in text


def test_contact_set_repr(result: wiperrs.RunResult) -> None:
    screens = [wiperrs.Screen.arc(k) for k in (0.2, 0.5, 0.8)]
    many = wiperrs.solve_contact_many(result.design.blade, screens, 15.0)
    text = repr(many)
    assert len(text) < MAX_REPR
    assert text.startswith(f"<wiperrs.ContactSet: 3 screens × {many.blade.n_nodes} nodes")
    lo, hi = many.force[:, 0].min(), many.force[:, 0].max()
    assert f"heel node's force (N)    {lo:.4g} to {hi:.4g}" in text


def test_simulation_and_energy_reprs(result: wiperrs.RunResult) -> None:
    sim = result.simulation
    n_t, n = sim.t.size, sim.n_nodes
    text = repr(sim)
    assert len(text) < MAX_REPR
    assert text.startswith(f"<wiperrs.Simulation: rk4, {n_t} samples × {n} nodes, t = 0 to "
                           f"{sim.t[-1]:.4g} s at {sim.sample_rate:.4g} Hz>")
    assert "x (m)" in text and "v (m/s)" in text and f"all {n}" in text
    assert f"{sim.steps} accepted (dt {sim.dt:.4g} s)" in text
    assert "residual max" in text
    assert sim.energy is not None
    energy = repr(sim.energy)
    assert energy.startswith(f"<wiperrs.EnergyBalance: {n_t} samples, J>")
    assert f"{sim.energy.friction_work[-1]:.4g} at the end" in energy


def test_simulation_repr_of_a_subset_and_dopri5(result: wiperrs.RunResult) -> None:
    d = result.design
    omega = ([0.0, 0.02], [0.0, 1.0])
    sim = wiperrs.simulate(result.contact.force, d.blade.radius, omega, 0.02, lip=d.lip,
                           friction=d.friction, dt=d.dt, sample_rate=d.sample_rate,
                           method="dopri5", record=[0, 10, -1])
    text = repr(sim)
    assert f"3 of {sim.n_nodes}: 0, 10, {sim.n_nodes - 1}" in text
    assert "rejected (rtol 1e-06, atol 1e-09)" in text
    assert "not integrated" in text


def test_run_result_repr_nests_its_parts(result: wiperrs.RunResult) -> None:
    text = repr(result)
    assert len(text) < 2 * MAX_REPR
    d = result.design
    first = text.splitlines()[0]
    assert first == (f"<wiperrs.RunResult: load {d.load:.4g} N at attachment "
                     f"{d.attachment:.4g}, screen curvature {d.screen.curvature:.4g} 1/m, "
                     f"omega {d.omega:.4g} rad/s, 0.05 s>")
    assert "\n  <wiperrs.Contact:" in text and "\n  <wiperrs.Simulation:" in text


def test_spectrum_and_peak_summaries_are_short_and_name_their_units(
        result: wiperrs.RunResult) -> None:
    sim = result.simulation
    spec = wiperrs.analysis.spectrum(sim.x, sample_rate=sim.sample_rate)
    text = repr(spec)
    assert len(text) < 400 and "[" not in text  # no array
    assert text.startswith(f"<wiperrs.analysis.Spectrum: {spec.frequency.size} bins × "
                           f"{spec.nodes} nodes>")
    peaks = spec.peaks(n=3)
    assert f"largest peaks   {', '.join(f'{p.frequency:.4g} Hz' for p in peaks)}" in text
    assert f"resolution {spec.resolution:.4g}" in text
    p = peaks[0]
    assert repr(p) == (f"<wiperrs.analysis.Peak: {p.frequency:.4g} Hz, amplitude "
                       f"{p.amplitude:.4g}, prominence {p.prominence:.4g}, bin {p.index}>")
    html = spec._repr_html_()
    assert html.count("<tr>") == 2 + 1 + len(peaks) and f"<td>{p.frequency:.4g}</td>" in html


def test_a_body_is_summarised_with_units_not_its_dataclass_repr() -> None:
    design = wiperrs.Design.reference().replace("t_end", 0.002)
    text = repr(wiperrs.run(design).simulation)
    b = design.body
    assert b is not None and "Body(" not in text
    assert (f"body              mass {b.mass:.4g} kg/m, bending {b.bending_stiffness:.4g} N m², "
            f"damping {b.damping:.4g} N s/m²; arm {b.support_stiffness:.4g} N/m") in text
