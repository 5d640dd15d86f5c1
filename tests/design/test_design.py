"""wiperrs.Design: the reference point, TOML round trips, dotted overrides, validation, run."""

from __future__ import annotations

import contextlib
import dataclasses
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import wiperrs
from wiperrs import cases
from wiperrs._common import toml as _toml
from wiperrs.design import DESIGNED, KEY_DOCS, Design, RunResult, run
from wiperrs.errors import InputError, StabilityError


def _small(**run_values: float) -> Design:
    """A quick design: 31 nodes, 0.05 s."""
    d = Design.paper_chain().with_overrides({"blade.n_nodes": 31, "t_end": 0.05})
    return d.with_overrides(run_values) if run_values else d


# ------------------------------------------------------------------------------- reference


def test_reference_is_the_nominal_case() -> None:
    d = Design.paper_chain()
    assert d.blade == wiperrs.Blade.reference()
    assert d.screen == wiperrs.Screen.arc(cases.NOMINAL_CURVATURE)
    assert (d.load, d.attachment) == (cases.NOMINAL_LOAD, cases.NOMINAL_ATTACHMENT)
    assert d.lip == wiperrs.Lip.paper_chain()
    assert d.friction == wiperrs.Stribeck.reference()
    assert (d.omega, d.t_end, d.dt, d.sample_rate) == (wiperrs.reference.OMEGA, 1.0, 1e-4, 2000.0)
    assert d == Design.paper_chain() and hash(d) == hash(Design.paper_chain())


def test_reference_precurvature_is_written_as_design() -> None:
    # guards the "design" keyword against drift from Blade.reference()'s recipe
    assert Design.paper_chain().to_dict()["blade"]["precurvature"] == DESIGNED


def test_every_written_key_is_documented() -> None:
    doc = Design.paper_chain().to_dict()
    for law in (wiperrs.Coulomb(0.1), wiperrs.ExponentialStribeck(0.3, 0.1, 0.05)):
        doc["friction"].update(Design.paper_chain().replace("friction", law).to_dict()["friction"])
    for table, entries in doc.items():
        assert table in KEY_DOCS
        for key in entries:
            assert f"{table}.{key}" in KEY_DOCS, f"{table}.{key}"
    assert "screen.heights" in KEY_DOCS


# ------------------------------------------------------------------------------ round trips


def _variants() -> list[Design]:
    ref = Design.paper_chain()
    n = ref.blade.n_nodes
    s = ref.blade.s
    return [
        ref,
        ref.replace("screen.curvature", 0.4),
        ref.replace("screen.curvature", 0.3 + 0.2 * s),
        ref.replace("screen.heights", -0.25 * (s - 0.325) ** 2),
        ref.replace("blade.precurvature", 1.1),
        ref.replace("blade.precurvature", np.linspace(1.0, 2.0, n)),
        ref.with_overrides({"blade.n_nodes": 51, "blade.ei": 0.2, "load": 12.5,
                            "attachment": 0.42}),
        ref.replace("friction", wiperrs.Coulomb(0.12, 2e-3)),
        ref.replace("friction", wiperrs.ExponentialStribeck(0.3, 0.1, 0.05, delta=1.0)),
        ref.with_overrides({"lip.damping": 0.0, "omega": -0.5, "t_end": 0.25,
                            "dt": 5e-5, "sample_rate": 4000.0}),
    ]


@pytest.mark.parametrize("design", _variants())
@pytest.mark.parametrize("comments", [True, False])
def test_toml_round_trip(tmp_path: Path, design: Design, comments: bool) -> None:
    path = design.to_toml(tmp_path / "d.toml", comments=comments)
    # A design outside the reference ranges (no lip damping, a slow wipe) reads back with a
    # ValidityWarning naming them.
    outside = wiperrs.validity.design_warnings(design)
    with pytest.warns(wiperrs.ValidityWarning) if outside else contextlib.nullcontext():
        back = Design.from_toml(path)
    assert back == design
    assert back.to_dict() == design.to_dict()
    text = path.read_text()
    assert ("# blade length L (m)" in text) is comments


def test_partial_file_keeps_reference_values(tmp_path: Path) -> None:
    path = tmp_path / "p.toml"
    path.write_text("[screen]\ncurvature = 0.8\n\n[run]\nload = 20\n")
    d = Design.from_toml(path)
    assert d == Design.paper_chain().with_overrides({"screen.curvature": 0.8, "load": 20.0})
    path.write_text("")
    assert Design.from_toml(path) == Design.paper_chain()


def test_designed_precurvature_follows_the_node_count(tmp_path: Path) -> None:
    path = tmp_path / "n.toml"
    path.write_text('[blade]\nn_nodes = 101\nprecurvature = "design"\n')
    d = Design.from_toml(path)
    assert d.blade.precurvature_array().shape == (101,)
    # same recipe as the reference blade, on 101 nodes: equal at the heel and the tip
    ref = wiperrs.Blade.reference().precurvature_array()
    assert d.blade.precurvature_array()[[0, -1]] == pytest.approx(ref[[0, -1]])
    assert d.to_dict()["blade"]["precurvature"] == DESIGNED


def test_friction_law_switch_in_a_file(tmp_path: Path) -> None:
    path = tmp_path / "f.toml"
    path.write_text('[friction]\nlaw = "coulomb"\nmu_c = 0.2\n')
    assert Design.from_toml(path).friction == wiperrs.Coulomb(0.2)
    path.write_text('[friction]\nlaw = "makkar"\ng1 = 0.3\n')  # alias of "stribeck"
    assert Design.from_toml(path).friction == dataclasses.replace(
        wiperrs.Stribeck.reference(), g1=0.3)


def test_toml_writer_values_read_back() -> None:
    doc = {"t": {"s": 'a "q" \\ \t\n\x01\x7f é', "f": 1e-300, "g": 3.0, "i": -7, "b": True,
                 "inf": math.inf, "arr": list(np.linspace(0, 1, 60)), "e": []},
           "odd key": {"x.y": 1}}
    text = _toml.dumps(doc, header="head\nline", comments={"t": "table", "t.f": "tiny"})
    back = tomllib.loads(text)
    assert back["t"]["s"] == doc["t"]["s"]
    assert back["t"]["arr"] == doc["t"]["arr"]
    assert back["t"]["inf"] == math.inf and back["t"]["e"] == []
    assert back["odd key"] == {"x.y": 1}
    assert text.startswith("# head\n# line\n")
    with pytest.raises(TypeError):
        _toml.value({"a": 1})
    with pytest.raises(TypeError):
        _toml.value(np.zeros((2, 2)))


# ------------------------------------------------------------------------------- overrides


def test_replace_by_dotted_name() -> None:
    ref = Design.paper_chain()
    assert ref.replace("screen.curvature", 0.4).screen == wiperrs.Screen.arc(0.4)
    assert ref.replace("load", 20.0).load == 20.0
    assert ref.replace("run.load", 20.0) == ref.replace("load", 20.0)
    assert ref.replace("blade.ei", 0.2).blade.ei == 0.2
    assert ref.replace("lip.mass", 0.2).lip.mass == 0.2
    assert ref.replace("friction.g1", 0.3).friction.g1 == 0.3  # type: ignore[union-attr]
    lip = dataclasses.replace(wiperrs.Lip.paper_chain(), damping=0.0)
    assert ref.replace("lip", lip).lip is lip
    heights = ref.replace("screen.heights", np.zeros(ref.blade.n_nodes))
    assert heights.screen.kind == "heights"
    assert heights.replace("screen.curvature", cases.NOMINAL_CURVATURE).screen == ref.screen
    assert ref.replace("load", 20.0) is not ref and ref.load == cases.NOMINAL_LOAD  # copied


def test_overrides_together() -> None:
    d = Design.paper_chain().with_overrides({"friction.mu_c": 0.2, "friction.law": "coulomb"})
    assert d.friction == wiperrs.Coulomb(0.2)
    assert "friction.mu_c" in d.parameter_names()
    assert "friction.g1" not in d.parameter_names()


@pytest.mark.parametrize("name", ["blade.eii", "screen.radius", "friction.mu_c", "zzz",
                                  "lip", "run.nodes", "blade"])
def test_unknown_names_are_listed(name: str) -> None:
    ref = Design.paper_chain()
    if name in ("lip", "blade"):  # a whole component must be the right object
        with pytest.raises(InputError, match=f"{name} must be a wiperrs"):
            ref.replace(name, 1.0)
        return
    with pytest.raises(InputError, match=rf"unknown design parameter '{name}': valid names "
                                         r"are blade.length, .*friction.g1, .*sample_rate"):
        ref.replace(name, 1.0)


def test_override_values_are_validated() -> None:
    ref = Design.paper_chain()
    with pytest.raises(InputError,
                       match=r"\[blade\] ei = -1.0 is invalid: allowed 0.0001 to 1000 N m\^2"):
        ref.replace("blade.ei", -1.0)
    with pytest.raises(InputError, match=r"\[run\] load = true is invalid"):
        ref.replace("load", True)
    with pytest.raises(InputError, match=r"attachment = 1\.5 is invalid"):
        ref.replace("attachment", 1.5)
    with pytest.raises(InputError, match=r"\[friction\] law 'coulomb' needs mu_c"):
        ref.replace("friction.law", "coulomb")
    with pytest.raises(InputError, match=r"law = 'nope' is invalid: allowed 'stribeck'"):
        ref.replace("friction.law", "nope")
    with pytest.raises(InputError, match=r"screen.curvature has length 5, expected 308"):
        ref.replace("screen.curvature", np.ones(5))
    with pytest.raises(InputError, match="precurvature = 'flat' is invalid"):
        ref.replace("blade.precurvature", "flat")


# ------------------------------------------------------------------------------ validation


def test_design_validates_its_fields() -> None:
    ref = Design.paper_chain()
    with pytest.raises(InputError, match=r"sample_rate = 3000\.0 is invalid: 1/dt"):
        dataclasses.replace(ref, sample_rate=3000.0)
    with pytest.raises(InputError, match=r"dt = 2\.0 is invalid: allowed <= t_end"):
        dataclasses.replace(ref, dt=2.0, sample_rate=0.5)
    with pytest.raises(InputError, match=r"t_end = 0\.0001 is invalid: allowed at least one"):
        dataclasses.replace(ref, t_end=1e-4)
    with pytest.raises(InputError, match=r"friction must be a wiperrs\.Stribeck"):
        dataclasses.replace(ref, friction="makkar")
    with pytest.raises(InputError, match="omega = nan"):
        dataclasses.replace(ref, omega=math.nan)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[blade]\nfoo = 1\n", r"\[blade\] unknown key 'foo': allowed length, n_nodes, ei"),
        ("[blades]\nei = 1\n", r"unknown table \[blades\]: allowed \[blade\], \[screen\]"),
        ("[screen]\nradius = 2\n", r"\[screen\] unknown key 'radius': allowed curvature, "
                                   "heights"),
        ("[friction]\nmu_c = 0.1\n", r"unknown key 'mu_c' for law 'stribeck': allowed law, "
                                     "g1"),
        ("[run]\nspeed = 1\n", r"\[run\] unknown key 'speed': allowed load, attachment"),
        ("[lip]\nmass = 'heavy'\n", r"\[lip\] mass = 'heavy' is invalid: allowed a number"),
        ("[lip]\nmass = [1, [2]]\n", r"\[lip\] mass is invalid: allowed a number or a flat"),
        ("[blade]\nn_nodes = 30.5\n", r"\[blade\] n_nodes must be an integer"),
        ("[screen]\ncurvature = 1\nheights = [0, 0]\n", "exactly one of curvature and heights"),
        ("blade = 3\n", r"blade must be a table \(\[blade\]\)"),
        ("[blade\n", r"invalid TOML: .*\(at line 1, column 7\)"),
        ("[run]\nload = 1\nload = 2\n", r"invalid TOML: .*line 3"),
    ],
)
def test_bad_files_name_the_problem(tmp_path: Path, text: str, message: str) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InputError, match=message) as info:
        Design.from_toml(path)
    assert str(info.value).startswith(str(path))
    assert "\n" not in str(info.value)


def test_missing_or_binary_file(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"none.toml: cannot be read"):
        Design.from_toml(tmp_path / "none.toml")
    (tmp_path / "bin.toml").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(InputError, match=r"bin.toml: cannot be read"):
        Design.from_toml(tmp_path / "bin.toml")


# ------------------------------------------------------------------------------------ run


def test_run_returns_contact_and_simulation() -> None:
    d = _small()
    result = run(d)
    assert isinstance(result, RunResult) and result.design is d
    assert result.contact.force.sum() == pytest.approx(d.load, rel=1e-6)
    np.testing.assert_array_equal(result.simulation.normal_force, result.contact.force)
    np.testing.assert_allclose(result.simulation.radius, d.blade.radius)
    assert result.simulation.x.shape == (101, 31)
    same = wiperrs.simulate(result.contact.force, d.blade.radius, d.omega, d.t_end,
                            lip=d.lip, friction=d.friction, dt=d.dt, sample_rate=d.sample_rate)
    np.testing.assert_array_equal(result.simulation.x, same.x)
    summary = result.summary()
    assert summary["samples"] == 101 and summary["recorded_nodes"] == 31
    assert summary["force_sum_N"] == pytest.approx(d.load, rel=1e-6)
    assert wiperrs.run is run and wiperrs.Design is Design


def test_run_passes_options_and_errors_through() -> None:
    result = run(_small(), record=[0, -1], energy=True)
    assert result.simulation.x.shape == (101, 2) and result.simulation.energy is not None
    with pytest.raises(StabilityError, match="largest stable dt"):
        run(_small().with_overrides({"dt": 1e-3, "sample_rate": 1000.0}))
    with pytest.raises(InputError, match=r"design must be a wiperrs\.Design"):
        run("design.toml")  # type: ignore[arg-type]


def test_the_init_files_precurvature_comment_states_the_recipes_true_point(
        tmp_path: Path) -> None:
    from wiperrs import reference

    text = Design.reference().to_toml(tmp_path / "d.toml").read_text()
    point = (f"uniform pressure at {reference.NOMINAL_LOAD:g} N\n# on a "
             f"{reference.NOMINAL_CURVATURE:g} 1/m screen, attachment "
             f"{reference.NOMINAL_ATTACHMENT:g}, no end bias")
    assert point in text
    # ... and it is true: the reference blade presses uniformly there.
    c = wiperrs.solve_contact(wiperrs.Blade.reference(),
                              wiperrs.Screen.arc(reference.NOMINAL_CURVATURE),
                              reference.NOMINAL_LOAD, reference.NOMINAL_ATTACHMENT)
    assert np.std(c.pressure) < 1e-5 * np.mean(c.pressure)
