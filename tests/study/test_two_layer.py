"""The blade in motion's part of the study: its recipe is the reference's, its variants each
change one value, measured frequencies are assigned to the nearest part of the structure, and
every design's speed steps share one stable RK4 step."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import wiperrs
from wiperrs import reference
from wiperrs.errors import InputError
from wiperrs.study.dynamics import STEP_SERIES, study_step, uniform_load
from wiperrs.study.two_layer import (
    TwoLayerRecipe,
    TwoLayerStudy,
    two_layer_neighbourhood,
)
from wiperrs.study.two_layer_report import attribute


def test_the_recipe_is_the_reference_design() -> None:
    design = TwoLayerRecipe().design(t_end=1.0)
    ref = wiperrs.Design.reference()
    assert design.body == ref.body and design.lip == ref.lip
    assert design.blade == ref.blade and design.friction == ref.friction
    assert (design.dt, design.sample_rate) == (ref.dt, ref.sample_rate)


def test_each_variant_changes_one_value_to_an_end_of_its_range() -> None:
    base = dataclasses.asdict(TwoLayerRecipe())
    variants = two_layer_neighbourhood()
    assert len(variants) == 22 and len({v.name for v in variants}) == 22
    for v in variants:
        changed = {k for k, x in dataclasses.asdict(v.recipe).items() if x != base[k]}
        assert len(changed) == 1, v.name


def _study(modes: list[float], lip: float) -> TwoLayerStudy:
    return TwoLayerStudy(dynamics=None, findings=[],  # type: ignore[arg-type]
                         mode_frequencies=np.array(modes), mode_shapes=np.zeros((0, 0)),
                         lip_frequency=lip)


def test_a_measured_peak_is_assigned_to_the_nearest_free_mode_within_ten_percent() -> None:
    st = _study([5.6, 40.4, 84.4, 258.8], 312.0)
    assert attribute(41.0, st, 0.5) == "body mode 2 (40.4 Hz)"
    assert attribute(300.0, st, 0.5).startswith("the lip tip")
    assert attribute(150.0, st, 0.5).startswith("no free mode")
    # Within two resolutions of a low mode counts even beyond 10 %.
    assert attribute(7.0, st, 1.0) == "body mode 1 (5.6 Hz)"


def test_a_design_keeps_its_step_when_every_case_is_stable_at_it() -> None:
    chain = wiperrs.Design.paper_chain()
    force = uniform_load(chain)
    jobs = {"uniform": (force, chain.blade.radius, None)}
    assert study_step(chain, jobs) == chain.dt


def test_a_stiffer_case_moves_every_run_to_the_next_stable_step_of_the_series() -> None:
    design = wiperrs.Design.reference()
    force = 3.0 * uniform_load(design)  # three times the load: a steeper friction rate
    jobs = {"heavy": (force, design.blade.radius, None)}
    limit = wiperrs.stable_dt(force, design.blade.radius, lip=design.lip,
                              friction=design.friction, body=design.body,
                              support=design.support())
    step = study_step(design, jobs)
    assert limit < design.dt and step <= limit and step in STEP_SERIES
    assert STEP_SERIES[STEP_SERIES.index(step) - 1] > limit


def test_no_step_of_the_series_is_an_error_naming_the_limit() -> None:
    design = wiperrs.Design.reference()
    force = 1e4 * uniform_load(design)
    with pytest.raises(InputError, match="RK4 step below"):
        study_step(design, {"absurd": (force, design.blade.radius, None)})


def test_the_reference_lip_tip_frequency_is_its_own() -> None:
    lip = wiperrs.Lip.reference()
    f = np.sqrt(reference.LIP_TIP_STIFFNESS / reference.LIP_TIP_MASS) / (2 * np.pi)
    assert lip.node_frequency == pytest.approx(f, rel=1e-12)
