"""Bad input to the optimiser: clear errors naming the parameter."""

import numpy as np
import pytest

import wiperrs
from wiperrs.errors import InputError

pytestmark = pytest.mark.filterwarnings("ignore::wiperrs.errors.ValidityWarning")


@pytest.mark.parametrize(("kwargs", "words"), [
    ({"vary": ("twist",)}, "unknown variable 'twist'"),
    ({"vary": ()}, "vary = () is invalid"),
    ({"vary": ("load", "load")}, "names a variable twice"),
    ({"objective": "smooth"}, "objective 'smooth' is unknown"),
    ({"objective": {}}, "empty mapping"),
    ({"objective": {"uniform-pressure": -1}}, "weight"),
    ({"screens": []}, "screens = [] is invalid"),
    ({"screens": ["x"]}, "screens[0] = 'x' is invalid"),
    ({"bounds": {"precurvature": (1.0, -1.0)}}, "infeasible"),
    ({"bounds": {"precurvature": (2.0, 3.0)}}, "outside bounds['precurvature']"),
    ({"bounds": {"load": (5.0, 20.0)}}, "'load' is not varied"),
    ({"bounds": {"precurvature": (np.nan, 1.0)}}, "infeasible"),
    ({"knots": 1}, "knots = 1 is invalid"),
    ({"knots": "many"}, "knots = 'many' is invalid"),
    ({"knots": 500}, "at most 308"),
    ({"max_iterations": 0}, "max_iterations"),
    ({"tolerance": 0.0}, "tolerance"),
    ({"surface": wiperrs.Surface.reference()}, "needs both surface"),
])
def test_bad_arguments_are_named(kwargs: dict[str, object], words: str) -> None:
    with pytest.raises(InputError, match=None) as err:
        wiperrs.optimise_blade(wiperrs.Design.paper_chain(), progress=False, **kwargs)
    assert words in str(err.value)


def test_a_callable_returning_nan_is_refused() -> None:
    with pytest.raises(InputError, match="returned nan"):
        wiperrs.optimise_blade(wiperrs.Design.paper_chain(), objective=lambda c: float("nan"),
                               progress=False)


def test_a_callable_returning_a_wrong_gradient_shape_is_refused() -> None:
    with pytest.raises(InputError, match="finite values"):
        wiperrs.optimise_blade(wiperrs.Design.paper_chain(),
                               objective=lambda c: (1.0, np.ones(3)), progress=False)


def test_base_must_be_a_design() -> None:
    with pytest.raises(InputError, match=r"base must be a wiperrs\.Design"):
        wiperrs.optimise_blade(wiperrs.Blade.reference(), progress=False)  # type: ignore[arg-type]
