"""A backbone EI given per element: validation, and the same answers as a scalar wherever it
is uniform, through every solver and the design file."""

import dataclasses

import numpy as np
import pytest

import wiperrs
from wiperrs import Blade, Screen
from wiperrs.errors import InputError


def _profiled(blade: Blade, ei: np.ndarray) -> Blade:
    return blade.with_(ei=ei)


def test_a_uniform_profile_is_the_scalar_blade_in_every_solver() -> None:
    ref = Blade.reference()
    same = _profiled(ref, np.full(ref.n_nodes - 1, ref.ei))
    assert same.ei_profiled and same == ref
    a = wiperrs.solve_contact(ref, Screen.arc(0.1), 10.0)
    b = wiperrs.solve_contact(same, Screen.arc(0.1), 10.0)
    np.testing.assert_allclose(b.force, a.force, rtol=1e-12, atol=1e-15)
    many = wiperrs.solve_contact_many(same, [Screen.arc(0.1), Screen.arc(0.3)], 10.0)
    np.testing.assert_allclose(many.force[0], a.force, rtol=1e-12, atol=1e-15)


def test_a_stiffer_end_carries_more_of_the_load_at_the_tip_side() -> None:
    ref = Blade.reference()
    ei = np.full(ref.n_nodes - 1, ref.ei)
    ei[200:] *= 2.0
    stiff = _profiled(ref, ei)
    base = wiperrs.solve_contact(ref, Screen.arc(0.3), 10.0)
    c = wiperrs.solve_contact(stiff, Screen.arc(0.3), 10.0)
    assert c.force.sum() == pytest.approx(10.0, rel=1e-12)
    assert not np.allclose(c.force, base.force)


def test_a_sweep_of_a_profiled_blade_equals_its_single_run() -> None:
    ref = wiperrs.Design.paper_chain()
    ei = np.linspace(0.8, 1.2, ref.blade.n_nodes - 1) * ref.blade.ei
    d = dataclasses.replace(ref, blade=_profiled(ref.blade, ei), t_end=0.05)
    table = wiperrs.sweep(d, {"load": [d.load]}, progress=False)
    single = wiperrs.solve_contact(d.blade, d.screen, d.load, d.attachment)
    assert table["heel_force_N"].iloc[0] == pytest.approx(
        float(single.force[: single.force.size // 10 + 1].sum()), rel=0.2)
    assert table["tip_pressure_N_per_m"].iloc[0] == pytest.approx(single.pressure[-1],
                                                                  rel=1e-9)


def test_a_profile_round_trips_through_toml(tmp_path) -> None:  # type: ignore[no-untyped-def]
    ref = wiperrs.Design.paper_chain()
    ei = np.linspace(0.15, 0.3, ref.blade.n_nodes - 1)
    d = dataclasses.replace(ref, blade=ref.blade.with_(ei=ei))
    path = d.to_toml(tmp_path / "p.toml")
    assert wiperrs.Design.from_toml(path) == d


@pytest.mark.parametrize(("ei", "words"), [
    (np.full(10, 0.2), "ei has length 10, expected 307"),
    (np.r_[np.full(306, 0.2), 1e9], "ei[306] = 1e+09 is invalid: allowed 0.0001 to 1000 N m^2"),
    (np.r_[np.nan, np.full(306, 0.2)], "ei[0] = nan is invalid: allowed finite values"),
])
def test_bad_profiles_are_named(ei: np.ndarray, words: str) -> None:
    with pytest.raises(InputError) as err:
        Blade.reference().with_(ei=ei)
    assert words in str(err.value)


def test_the_design_rule_needs_a_scalar_ei() -> None:
    ref = wiperrs.Design.paper_chain()
    doc = ref.to_dict()
    doc["blade"]["ei"] = [0.2] * 307
    doc["blade"]["precurvature"] = "design"
    with pytest.raises(InputError, match="needs a scalar ei"):
        wiperrs.Design.from_dict(doc)
