"""Hostile values for every public function outside the wipe subsystem.

For each target (a public function or constructor) and each of its parameters, the whole
catalogue of hostile values (faultlib.SCALARS, faultlib.arrays) is tried with the other
parameters valid, then Hypothesis draws more (any float, huge integers, complex numbers,
text, random arrays). Every outcome is classified (faultlib.classify); none may be an unclean
error, a crash, a hang, silent garbage or data loss.
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import tempfile
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import faultlib as fl
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import wiperrs
from wiperrs import (
    Blade,
    Coulomb,
    Design,
    ExponentialStribeck,
    Lip,
    Screen,
    Stribeck,
    Surface,
    analysis,
    design_precurvature,
    simulate,
    solve_contact,
    solve_contact_many,
    stable_dt,
)
from wiperrs.cli import main as cli_main
from wiperrs.io import AccelerometerRecord, read_accelerometer
from wiperrs.sweep import METRICS

N = 31  # nodes of the small blade the contact targets use
CHAIN = 5  # nodes of the small chain the dynamics targets use
HYPOTHESIS = settings(max_examples=25, deadline=None, database=None, derandomize=True,
                      suppress_health_check=[HealthCheck.too_slow,
                                             HealthCheck.function_scoped_fixture])


def small_blade(**changes: Any) -> Blade:
    kw: dict[str, Any] = {"length": 0.65, "n_nodes": N, "ei": 0.3, "connector_length": 0.06,
                          "connector_stiffness_factor": 20.0, "foundation_stiffness": 6e3,
                          "precurvature": 0.9, "heel_radius": 0.1}
    return Blade(**{**kw, **changes})


BLADE = small_blade()
LIP, LAW = Lip.paper_chain(), Stribeck.reference()
RADIUS = np.linspace(0.1, 0.2, CHAIN)
FORCE = np.full(CHAIN, 0.05)
DESIGN = Design.paper_chain().with_overrides({"blade.n_nodes": N, "t_end": 0.02})


# ---------------------------------------------------------------------------- checks


def check_blade(b: Blade) -> str | None:
    if not isinstance(b, Blade):
        return f"not a Blade: {type(b).__name__}"
    return fl.first(
        fl.finite_arrays(b.s, b.precurvature_array(), [b.length, b.ei, b.heel_radius,
                                                        b.foundation_stiffness]),
        None if b.s.shape == (b.n_nodes,) and np.all(np.diff(b.s) > 0) else "bad node grid")


def check_contact(c: Any) -> str | None:
    problem = fl.finite_arrays(c.force, c.pressure, c.deflection, c.initial_gap)
    if problem:
        return problem
    if (np.atleast_2d(c.force) < 0).any():
        return "negative contact force"
    sums = np.atleast_2d(c.force).sum(axis=1)
    if not np.allclose(sums, c.load, rtol=1e-9, atol=0):
        return f"forces sum to {sums} against the load {c.load}"
    moments = np.atleast_2d(c.force) @ c.s
    if not np.allclose(moments, c.load * c.attachment * c.blade.length, rtol=1e-9):
        return "moment balance broken"
    return None


def check_law(law: Any) -> str | None:
    v = np.array([-1.0, -1e-3, 0.0, 1e-3, 0.5, 1e3])
    mu = law.mu(v)
    lo, hi = law.slope_bounds()
    return fl.first(fl.finite_arrays(mu), None if mu[2] == 0.0 else "mu(0) != 0",
                    None if np.array_equal(law.mu(-v), -mu) else "not odd",
                    None if lo <= hi else f"slope bounds {lo} > {hi}")


def check_simulation(sim: Any) -> str | None:
    problem = fl.finite_arrays(sim.t, sim.x, sim.v)
    if problem:
        return problem
    if sim.x.shape != (sim.t.size, sim.nodes.size) or sim.v.shape != sim.x.shape:
        return f"shapes t {sim.t.shape}, x {sim.x.shape}, nodes {sim.nodes.shape}"
    if sim.t[0] != 0.0 or np.any(np.diff(sim.t) <= 0) or sim.t[-1] > sim.t_end * (1 + 1e-9):
        return "sample times not increasing from 0 to t_end"
    if sim.energy is not None:
        return fl.finite_arrays(sim.energy.friction_work, sim.energy.dissipated,
                                sim.energy.stored)
    return None


def check_design(d: Any) -> str | None:
    if not isinstance(d, Design):
        return f"not a Design: {type(d).__name__}"
    back = Design.from_dict(d.to_dict())
    if back != d:
        return "loss: the design does not read back equal from its own tables"
    return None


def check_float(x: Any, *, allow_nan: bool = False) -> str | None:
    if not isinstance(x, float):
        return f"not a float: {type(x).__name__}"
    return fl.finite_arrays([x], allow_nan=allow_nan)


# --------------------------------------------------------------------------- targets


@dataclass
class Target:
    """A public callable: ``call(**kwargs)`` with valid ``base`` kwargs; the parameters to
    attack (scalars, arrays of a given length, or explicit extra values), the result check
    and the names a clean message may use for each parameter."""

    call: Callable[..., Any]
    base: Callable[[], dict[str, Any]]
    scalars: Sequence[str] = ()
    arrays: Mapping[str, int] = field(default_factory=dict)
    extra: Mapping[str, Sequence[tuple[str, Any]]] = field(default_factory=dict)
    check: Callable[[Any], str | None] | None = None
    aliases: Mapping[str, Sequence[str]] = field(default_factory=dict)

    def names(self, parameter: str) -> Sequence[str]:
        return (parameter.split(".")[-1], *self.aliases.get(parameter, ()))

    def values(self, parameter: str) -> list[tuple[str, Any]]:
        out = list(self.extra.get(parameter, ()))
        if parameter in self.scalars:
            out += fl.SCALARS
        if parameter in self.arrays:
            out += fl.arrays(self.arrays[parameter])
        return out

    @property
    def parameters(self) -> list[str]:
        return list(dict.fromkeys([*self.scalars, *self.arrays, *self.extra]))

    def case(self, parameter: str, value: Any) -> Callable[[], Any]:
        return lambda: self.call(**{**self.base(), parameter: value})


OBJECTS = [("None", None), ("0.5", 0.5), ("'abc'", "abc"), ("object()", fl._Opaque()),
           ("a Lip", Lip.paper_chain()), ("a Screen", Screen.arc(0.5))]
RUN = ("load", "attachment", "omega", "t_end", "dt", "sample_rate")


def _blade_kwargs() -> dict[str, Any]:
    return {"length": 0.65, "n_nodes": N, "ei": 0.3, "connector_length": 0.06,
            "connector_stiffness_factor": 20.0, "foundation_stiffness": 6e3,
            "precurvature": 0.9, "heel_radius": 0.1}


def _sim_kwargs() -> dict[str, Any]:
    return {"normal_force": FORCE, "radius": RADIUS, "omega": 1.0, "t_end": 0.01, "lip": LIP,
            "friction": LAW, "dt": 1e-4, "sample_rate": 1000.0}


def _omega_values() -> list[tuple[str, Any]]:
    t = np.array([0.0, 0.01])

    def raises(_: Any) -> float:
        raise RuntimeError("user callable failed")

    return [
        ("(t, nan values)", (t, np.array([1.0, np.nan]))), ("(t,)", (t,)),
        ("(decreasing t, v)", (t[::-1], np.ones(2))), ("(t, short v)", (t, np.ones(1))),
        ("([], [])", (np.array([]), np.array([]))), ("(t, complex)", (t, np.ones(2) + 1j)),
        ("lambda: nan", lambda _: math.nan), ("lambda: 'x'", lambda _: "x"),
        ("lambda: raises", raises), ("lambda: None", lambda _: None),
        ("lambda: complex", lambda x: np.asarray(x) * 1j),
        ("lambda: wrong shape", lambda x: np.ones(3)), ("lambda: 1e308 * t", lambda x: 1e308 * x),
        ("array", np.ones(3)),
    ]


def _record_values() -> list[tuple[str, Any]]:
    return [("[]", []), ("[5]", [5]), ("[-6]", [-6]), ("[1.5]", [1.5]), ("[True]", [True]),
            ("'0'", "0"), ("range(100)", range(100)), ("[10**30]", [10**30]),
            ("array([[0]])", np.array([[0]])), ("[None]", [None]), ("0", 0), ("{0}", {0})]


def _normal_force_tables() -> list[tuple[str, Any]]:
    t = np.array([0.0, 0.005])
    return [("(t, ok)", (t, np.ones((2, CHAIN)))), ("(t, wrong shape)", (t, np.ones((2, 3)))),
            ("([], empty)", (np.array([]), np.zeros((0, CHAIN)))), ("(t,)", (t,)),
            ("(t, negative)", (t, -np.ones((2, CHAIN)))),
            ("(t dup, f)", (np.array([0.0, 0.0]), np.ones((2, CHAIN)))),
            ("(t, complex)", (t, np.ones((2, CHAIN)) + 1j)),
            ("(t, masked)", (t, np.ma.masked_array(np.ones((2, CHAIN)),
                                                    mask=np.eye(2, CHAIN, dtype=bool))))]


def _mu_case(law: Any) -> Callable[..., Any]:
    def call(v: Any) -> Any:
        out = law.mu(v)
        return law, v, out

    return call


def check_mu(result: Any) -> str | None:
    law, v, out = result
    vin = np.asarray(v, dtype=np.float64) if not isinstance(v, np.ma.MaskedArray) else v.data
    arr = np.asarray(out, dtype=np.float64)
    if arr.shape != np.shape(vin):
        return f"mu has shape {arr.shape} for v of shape {np.shape(vin)}"
    if fl.finite_arrays(arr[np.isfinite(vin)]):
        return "non-finite mu at a finite v"
    limit = law.mu_at_infinity()
    at_inf = np.isinf(vin)
    if not np.array_equal(arr[at_inf], np.sign(vin[at_inf]) * limit):
        return "mu at ±inf is not the law's limit"
    return None


def _laws() -> dict[str, Target]:
    stribeck = {f"g{k}": float(v) for k, v in
                zip(range(1, 7), (0.25, 100.0, 10.0, 0.1, 100.0, 0.01), strict=True)}
    exp = {"mu_s": 0.3, "mu_c": 0.1, "v_s": 0.01, "delta": 2.0, "viscous": 0.0, "v_reg": 1e-3}
    return {
        "Stribeck": Target(Stribeck, lambda: dict(stribeck), scalars=list(stribeck),
                           check=check_law),
        "Coulomb": Target(Coulomb, lambda: {"mu_c": 0.2, "v_reg": 1e-3},
                          scalars=["mu_c", "v_reg"], check=check_law),
        "ExponentialStribeck": Target(ExponentialStribeck, lambda: dict(exp), scalars=list(exp),
                                      check=check_law),
        **{f"{type(law).__name__}.mu": Target(lambda v, _law=law: _mu_case(_law)(v),
                                              lambda: {"v": 0.1}, scalars=["v"],
                                              arrays={"v": CHAIN}, check=check_mu)
           for law in (Stribeck(0.25, 100, 10, 0.1, 100, 0.0), Coulomb(0.2),
                       ExponentialStribeck(0.3, 0.1, 0.01))},
    }


def _check_array(allow_nan: bool = False) -> Callable[[Any], str | None]:
    return lambda a: fl.finite_arrays(a, allow_nan=allow_nan)


def _contact_targets() -> dict[str, Target]:
    screen = Screen.arc(0.5)
    return {
        "Blade": Target(Blade, _blade_kwargs,
                        scalars=[k for k in _blade_kwargs() if k != "precurvature"],
                        arrays={"precurvature": N},
                        extra={"precurvature": fl.SCALARS}, check=check_blade),
        "Blade.with_": Target(lambda **kw: BLADE.with_(**kw), lambda: {"ei": 0.3},
                              scalars=["ei", "n_nodes"], check=check_blade),
        "design_precurvature": Target(
            design_precurvature,
            lambda: {"length": 0.65, "n_nodes": N, "ei": 0.3, "load": 15.0,
                     "screen_curvature": 0.5, "attachment": 0.5, "connector_length": 0.06,
                     "connector_stiffness_factor": 20.0, "end_curvature": 0.4,
                     "connector_flattening": 0.6},
            scalars=["length", "n_nodes", "ei", "load", "screen_curvature", "attachment",
                     "connector_length", "connector_stiffness_factor", "end_curvature",
                     "connector_flattening"], check=_check_array()),
        "Screen.arc": Target(Screen.arc, lambda: {"curvature": 0.5}, scalars=["curvature"],
                             check=lambda s: fl.finite_arrays(s.resolve(N)[1])),
        "Screen.varying": Target(Screen.varying, lambda: {"curvature": np.full(N, 0.5)},
                                 arrays={"curvature": N},
                                 check=lambda s: fl.finite_arrays(s.curvature)),
        "Screen.profile": Target(Screen.profile, lambda: {"heights": np.zeros(N)},
                                 arrays={"heights": N},
                                 check=lambda s: fl.finite_arrays(s.heights)),
        "solve_contact": Target(
            solve_contact, lambda: {"blade": BLADE, "screen": screen, "load": 15.0,
                                    "attachment": 0.5},
            scalars=["load", "attachment"],
            extra={"blade": OBJECTS,
                   "screen": [*OBJECTS, ("heights of 30", Screen.profile(np.zeros(30)))]},
            check=check_contact),
        "solve_contact(heights)": Target(
            lambda heights: solve_contact(BLADE, Screen.profile(heights), 15.0),
            lambda: {"heights": np.zeros(N)}, arrays={"heights": N}, check=check_contact),
        "solve_contact_many": Target(
            solve_contact_many, lambda: {"blade": BLADE, "screens": [screen, screen],
                                         "load": 15.0, "attachment": 0.5, "n_threads": None},
            scalars=["load", "attachment", "n_threads"],
            extra={"screens": [("[]", []), ("None", None), ("a Screen", screen),
                               ("'abc'", "abc"), ("[Screen, 1]", [screen, 1]),
                               ("mixed kinds", [screen, Screen.profile(np.zeros(N))]),
                               ("tuple", (screen,)), ("generator", (s for s in [screen]))],
                   "blade": OBJECTS},
            check=check_contact),
    }


def _dynamics_targets() -> dict[str, Target]:
    lip = {"mass": 0.15, "stiffness": 1e4, "damping": 1.5, "coupling_stiffness": 0.45,
           "coupling_damping": 7e-5}
    return {
        "Lip": Target(Lip, lambda: dict(lip), scalars=list(lip),
                      check=lambda p: fl.finite_arrays(p.node_values(1e-3))),
        "Lip.node_values": Target(LIP.node_values, lambda: {"node_length": 1e-3},
                                  scalars=["node_length"], check=_check_array()),
        "Lip.mode_frequencies": Target(LIP.mode_frequencies,
                                       lambda: {"n_nodes": 10, "node_length": 1e-3},
                                       scalars=["n_nodes", "node_length"],
                                       check=_check_array()),
        **_laws(),
        "simulate": Target(
            simulate, _sim_kwargs,
            scalars=["omega", "t_end", "dt", "sample_rate", "node_length", "rtol", "atol",
                     "method", "energy"],
            arrays={"normal_force": CHAIN, "radius": CHAIN, "x0": CHAIN, "v0": CHAIN},
            extra={"omega": _omega_values(), "record": _record_values(),
                   "normal_force": _normal_force_tables(), "lip": OBJECTS,
                   "friction": OBJECTS, "method": [("'RK4'", "RK4"), ("'euler'", "euler")]},
            check=check_simulation, aliases={"omega": ("omega(", "callable"),
                                             "dt": ("sample_rate",), "t_end": ("samples",)}),
        "simulate(dopri5)": Target(
            lambda **kw: simulate(**kw, method="dopri5"), _sim_kwargs,
            scalars=["t_end", "rtol", "atol", "dt"], check=check_simulation,
            aliases={"dt": ("sample_rate",)}),
        "stable_dt": Target(
            stable_dt, lambda: {"normal_force": FORCE, "radius": RADIUS, "lip": LIP,
                                "friction": LAW, "node_length": None},
            scalars=["node_length"], arrays={"normal_force": CHAIN, "radius": CHAIN},
            extra={"normal_force": _normal_force_tables(), "lip": OBJECTS,
                   "friction": OBJECTS},
            check=lambda dt: check_float(dt) or (None if dt > 0 else "dt_max <= 0")),
    }


def _design_targets() -> dict[str, Target]:
    fields = {"blade": BLADE, "screen": Screen.arc(0.5), "lip": LIP, "friction": LAW,
              "load": 15.0, "attachment": 0.5, "omega": 1.0, "t_end": 0.02, "dt": 1e-4,
              "sample_rate": 2000.0}
    return {
        "Design": Target(Design, lambda: dict(fields), scalars=list(RUN),
                         extra={k: OBJECTS for k in ("blade", "screen", "lip", "friction")},
                         check=check_design, aliases={"dt": ("sample_rate",),
                                                      "sample_rate": ("dt",)}),
        "run": Target(wiperrs.run, lambda: {"design": DESIGN, "method": "rk4",
                                            "record": None, "energy": False},
                      scalars=["method", "energy"],
                      extra={"record": _record_values(), "design": OBJECTS},
                      check=lambda r: check_contact(r.contact) or
                      check_simulation(r.simulation)),
    }


def _analysis_targets() -> dict[str, Target]:
    t = np.linspace(0.0, 1.0, 64)
    x = np.sin(2 * np.pi * 8 * t)
    spec = analysis.spectrum(x, sample_rate=63.0)
    two = np.c_[x, 0.5 * x]
    return {
        "analysis.spectrum": Target(
            analysis.spectrum, lambda: {"x": two, "sample_rate": 63.0, "window": "hann",
                                        "detrend": "linear", "n_fft": None},
            scalars=["sample_rate", "window", "detrend", "n_fft"], arrays={"x": 64},
            extra={"window": [("'nope'", "nope"), ("('kaiser',)", ("kaiser",))],
                   "n_fft": [("10**12", 10**12), ("63", 63)]},
            check=lambda s: fl.finite_arrays(s.amplitude, s.node_amplitude, s.frequency)),
        "analysis.find_peaks": Target(
            analysis.find_peaks, lambda: {"spec": spec, "n": None, "node": None,
                                          "min_prominence": 0.0, "relative_prominence": 0.05,
                                          "f_min": 0.0, "f_max": None},
            scalars=["n", "node", "min_prominence", "relative_prominence", "f_min", "f_max"],
            extra={"spec": OBJECTS},
            check=lambda ps: fl.finite_arrays([p.frequency for p in ps],
                                              [p.amplitude for p in ps])),
        "analysis.dominant_frequency": Target(
            analysis.dominant_frequency, lambda: {"spec": spec, "node": None, "f_min": 0.0,
                                                  "f_max": None},
            scalars=["node", "f_min", "f_max"], extra={"spec": OBJECTS},
            check=lambda f: check_float(f, allow_nan=True)),
        "analysis.settling_time": Target(
            analysis.settling_time, lambda: {"t": t, "x": np.exp(-5 * t), "band": 0.05,
                                             "relative": True, "reference": None},
            scalars=["band", "relative", "reference"], arrays={"t": 64, "x": 64},
            check=lambda f: check_float(f, allow_nan=True), aliases={"t": ("x",)}),
        "analysis.peak_to_peak": Target(
            analysis.peak_to_peak, lambda: {"t": t, "x": x, "t_start": None, "t_end": None},
            scalars=["t_start", "t_end"], arrays={"t": 64, "x": 64},
            check=lambda f: check_float(f), aliases={"t": ("x",), "t_end": ("t_start",)}),
        "analysis.rms": Target(
            analysis.rms, lambda: {"t": t, "x": x, "t_start": None, "t_end": None,
                                   "remove_mean": False},
            scalars=["t_start", "t_end", "remove_mean"], arrays={"t": 64, "x": 64},
            check=lambda f: check_float(f), aliases={"t": ("x",), "t_end": ("t_start",)}),
        "analysis.node_metrics": Target(
            analysis.node_metrics, lambda: {"t": t, "x": two, "band": 0.05},
            scalars=["band"], arrays={"t": 64, "x": 64},
            check=lambda m: fl.finite_arrays(m.rms, m.peak_to_peak), aliases={"t": ("x",)}),
        "analysis.friction_force": Target(
            analysis.friction_force, lambda: {"mu": LAW, "slip_velocity": np.full(CHAIN, 0.1),
                                              "normal_force": FORCE},
            arrays={"slip_velocity": CHAIN, "normal_force": CHAIN},
            extra={"mu": [*OBJECTS, ("lambda: nan", lambda v: v * math.nan),
                          ("lambda: scalar", lambda v: 0.1)]},
            check=_check_array(), aliases={"slip_velocity": ("mu(", "normal_force"),
                                           "normal_force": ("slip_velocity",)}),
        "analysis.uniformity": Target(
            analysis.uniformity, lambda: {"values": FORCE + np.arange(CHAIN), "method": "cv"},
            scalars=["method"], arrays={"values": CHAIN},
            check=lambda f: check_float(f)),
        "analysis.crossings": Target(
            analysis.crossings, lambda: {"s": np.arange(CHAIN, dtype=float),
                                         "a": np.arange(CHAIN, dtype=float),
                                         "b": np.full(CHAIN, 2.5)},
            arrays={"s": CHAIN, "a": CHAIN, "b": CHAIN}, check=_check_array(),
            aliases={"s": ("a",), "b": ("a",)}),
        "analysis.acceleration": Target(
            analysis.acceleration, lambda: {"x": two, "sample_rate": 63.0,
                                            "method": "difference"},
            scalars=["sample_rate", "method"], arrays={"x": 64}, check=_check_array()),
        "analysis.compare_spectra": Target(
            analysis.compare_spectra, lambda: {"measured": spec, "simulated": spec,
                                               "n_peaks": 5, "tolerance": None,
                                               "relative_tolerance": 0.05, "f_min": 0.0,
                                               "f_max": None},
            scalars=["n_peaks", "tolerance", "relative_tolerance", "f_min", "f_max"],
            extra={"measured": OBJECTS},
            check=lambda c: check_float(c.score) or (None if 0 <= c.score <= 1 else "score")),
    }


def _io_targets(folder: Path) -> dict[str, Target]:
    good = folder / "good.csv"
    t = np.arange(32) / 100.0
    good.write_text("t,a\n" + "\n".join(f"{a},{math.sin(a)}" for a in t) + "\n")
    return {
        "io.read_accelerometer": Target(
            read_accelerometer, lambda: {"path": good, "time_column": 0,
                                         "acceleration_column": 1, "time_scale": 1.0,
                                         "resample": False, "uneven_tolerance": 0.01},
            scalars=["time_column", "acceleration_column", "time_scale", "resample",
                     "uneven_tolerance"],
            extra={"path": [("missing", folder / "missing.csv"), ("folder", folder),
                            ("None", None), ("1", 1)]},
            check=lambda r: fl.finite_arrays(r.t, r.acceleration, [r.sample_rate]),
            aliases={"acceleration_column": ("time_column", "columns"),
                     "time_column": ("acceleration_column", "columns"),
                     "time_scale": ("time",), "path": ("read", "file", "directory")}),
        "io.AccelerometerRecord": Target(
            AccelerometerRecord, lambda: {"t": t, "acceleration": np.sin(t),
                                          "sample_rate": 100.0},
            scalars=["sample_rate"], arrays={"t": 32, "acceleration": 32},
            check=lambda r: fl.finite_arrays(r.t, r.acceleration), aliases={"t": ("samples",)}),
    }


def _surface_targets() -> dict[str, Target]:
    ref = Surface.reference()
    rng = np.random.default_rng(3)
    pts = rng.uniform(-1, 1, (40, 3))
    return {
        "Surface": Target(Surface, lambda: {"coefficients": np.eye(3)},
                          arrays={"coefficients": 3}, check=lambda s: fl.finite_arrays(
                              s.coefficients), aliases={"coefficients": ("surface",)}),
        "Surface.height": Target(ref.height, lambda: {"x": np.zeros(3), "y": np.zeros(3)},
                                 arrays={"x": 3, "y": 3}, check=_check_array(),
                                 aliases={"x": ("y",), "y": ("x",)}),
        "Surface.heights_along": Target(
            lambda **kw: ref.heights_along(BLADE, **kw),
            lambda: {"theta": 0.5, "spindle": (0.0, 0.0), "offset": 0.0},
            scalars=["theta", "offset"], arrays={"spindle": 2, "theta": 3},
            check=_check_array(), aliases={"theta": ("x, y",), "offset": ("x, y",),
                                           "spindle": ("x, y",)}),
        "Surface.curvature_along": Target(
            lambda **kw: ref.curvature_along(BLADE, **kw), lambda: {"theta": 0.5},
            scalars=["theta"], arrays={"theta": 3}, check=_check_array()),
        "Surface.profile": Target(lambda theta: ref.profile(BLADE, theta),
                                  lambda: {"theta": 0.5}, scalars=["theta"],
                                  check=lambda s: fl.finite_arrays(s.heights),
                                  aliases={"theta": ("x, y",)}),
        "Surface.fit": Target(Surface.fit, lambda: {"points": pts, "degree": 2},
                              scalars=["degree"], arrays={"points": 3},
                              check=lambda s: fl.finite_arrays(s.coefficients, [s.r_squared])),
    }


def _check_optimum(best: Any) -> str | None:
    problem = fl.finite_arrays(best.objective_before, best.objective_after, best.history,
                               best.blade.precurvature_array(), best.after.force)
    if problem:
        return problem
    # Never worse than the base on any case, converged or not.
    if np.any(best.objective_after > best.objective_before * (1 + 1e-6) + 1e-12):
        return "an optimum worse than the base"
    return None


def _optimise_targets() -> dict[str, Target]:
    from wiperrs import optimise_blade

    return {
        "optimise_blade": Target(
            optimise_blade, lambda: {"base": DESIGN, "knots": 6, "max_iterations": 3,
                                     "progress": False, "screens": [0.2, 0.4]},
            scalars=["knots", "max_iterations", "tolerance", "n_angles"],
            extra={"base": OBJECTS, "vary": [("()", ()), ("'twist'", "twist"),
                                             ("[None]", [None]), ("'load'", "load")],
                   "objective": [("'x'", "x"), ("{}", {}), ("nan callable",
                                                            lambda c: float("nan")),
                                 ("{'min-growth': nan}", {"min-growth": float("nan")})],
                   "screens": [("[]", []), ("['a']", ["a"]), ("[nan]", [float("nan")]),
                               ("[1e9]", [1e9]), ("'abc'", "abc")],
                   "bounds": [("{'x': (0, 1)}", {"x": (0, 1)}),
                              ("{'precurvature': (1, 0)}", {"precurvature": (1, 0)}),
                              ("{'precurvature': 'ab'}", {"precurvature": "ab"}),
                              ("{'precurvature': (nan, 1)}", {"precurvature": (np.nan, 1)})]},
            check=_check_optimum,
            aliases={"knots": ("n_nodes", "pieces", "point"), "base": ("design",),
                     "screens": ("curvature", "screen"), "objective": ("weight",),
                     "bounds": ("varied", "infeasible", "precurvature", "x"),
                     "vary": ("variable",), "n_angles": ("angles",)}),
    }


def targets(folder: Path) -> dict[str, Target]:
    return {**_contact_targets(), **_dynamics_targets(), **_design_targets(),
            **_analysis_targets(), **_io_targets(folder), **_surface_targets(),
            **_optimise_targets()}


FOLDER = Path(tempfile.mkdtemp(prefix="wiperrs-faults-"))
TARGETS = targets(FOLDER)


def _cases(target: Target) -> Iterator[tuple[str, str, Callable[[], Any]]]:
    for parameter in target.parameters:
        for value_label, value in target.values(parameter):
            yield parameter, value_label, target.case(parameter, value)


@pytest.mark.parametrize("name", list(TARGETS))
def test_every_hostile_value_of_the_catalogue(name: str) -> None:
    target = TARGETS[name]
    bad = fl.run_catalogue(name, _cases(target), names=target.names, check=target.check)
    assert bad == [], "\n".join(bad)


@pytest.mark.parametrize("name", list(TARGETS))
@HYPOTHESIS
@given(data=st.data())
def test_hypothesis_hostile_values(name: str, data: st.DataObject) -> None:
    target = TARGETS[name]
    parameter = data.draw(st.sampled_from(target.parameters), label="parameter")
    strategies = [fl.scalar_strategy()] if parameter in target.scalars else []
    if parameter in target.arrays:
        strategies.append(fl.array_strategy(target.arrays[parameter]))
    if parameter in target.extra:
        strategies.append(st.sampled_from([v for _, v in target.extra[parameter]]))
    value = data.draw(st.one_of(strategies), label="value")
    outcome = fl.record(name, parameter, f"hypothesis {fl.label(value)}", fl.classify(
        target.case(parameter, value), names=target.names(parameter), check=target.check))
    assert outcome.cls not in fl.BAD, f"{name}({parameter}={value!r}): {outcome}"


# ----------------------------------------------- Design by dotted name, from_dict, TOML


def _dotted_names() -> list[str]:
    return [*DESIGN.parameter_names(), *(f"run.{k}" for k in RUN), "blade.colour", "run.lod",
            "", "friction"]


def _replace_case(name: str, value: Any) -> Callable[[], Any]:
    return lambda: DESIGN.replace(name, value)


def test_every_dotted_parameter_with_every_hostile_value() -> None:
    cases = []
    for name in _dotted_names():
        values = fl.SCALARS + (fl.arrays(N) if name in ("blade.precurvature",
                                                        "screen.curvature",
                                                        "screen.heights") else [])
        values += [("'design'", "design"), ("'coulomb'", "coulomb")]
        cases += [(name, lab, _replace_case(name, v)) for lab, v in values]
    aliases = {"screen.heights": ("screen",), "screen.curvature": ("screen",),
               "run.dt": ("sample_rate",), "dt": ("sample_rate",), "": ("unknown",),
               "blade.colour": ("unknown",), "run.lod": ("unknown",),
               "friction.law": ("law",), "friction": ("friction",)}
    bad = fl.run_catalogue("Design.replace", cases,
                           names=lambda p: (p.split(".")[-1] or "parameter",
                                            *aliases.get(p, ())),
                           check=check_design)
    assert bad == [], "\n".join(bad)


DOCS: list[tuple[str, Any]] = [
    ("[]", []), ("None", None), ("{'run': []}", {"run": []}), ("{'run': None}", {"run": None}),
    ("{'blade': {'ei': [[0.3]]}}", {"blade": {"ei": [[0.3]]}}),
    ("{'blade': {'ei': {'x': 1}}}", {"blade": {"ei": {"x": 1}}}),
    ("{'friction': {'law': 3}}", {"friction": {"law": 3}}),
    ("{'friction': {'law': 'coulomb'}}", {"friction": {"law": "coulomb"}}),
    ("{'screen': {'curvature': 0.5, 'heights': [0.0]}}",
     {"screen": {"curvature": 0.5, "heights": [0.0]}}),
    ("{'screen': {}}", {"screen": {}}), ("{1: {}}", {1: {}}),
    ("{'blade': {'n_nodes': 31.0}}", {"blade": {"n_nodes": 31.0}}),
    ("{'blade': {'precurvature': 'designed'}}", {"blade": {"precurvature": "designed"}}),
    ("{'run': {'t_end': 1e6}}", {"run": {"t_end": 1e6}}),
]


def test_design_from_hostile_tables() -> None:
    cases = [("doc", lab, (lambda d=doc: Design.from_dict(d))) for lab, doc in DOCS]
    bad = fl.run_catalogue("Design.from_dict", cases,
                           names=lambda _: ("table", "[", "design", "key", "law"),
                           check=check_design)
    assert bad == [], "\n".join(bad)


@HYPOTHESIS
@given(text=st.one_of(st.text(max_size=80), st.sampled_from([
    "\ufeff[run]\nload = 12.0\n", "[run]\nload = " + "[" * 400 + "]" * 400,
    "[blade]\nn_nodes = 1e400\n", "[run]\nload = inf\n", "[run]\nload = nan\n",
    "[blade]\nprecurvature = [1, 2, 3]\n", '[friction]\nlaw = "makkar"\ng1 = -1\n',
    "[run]\nload = 0x10\n", "[run]\nload = 1_000\n", "\x00", "[run]\nload = 12.0\n" * 2])))
def test_design_files_with_hostile_text(text: str) -> None:
    path = FOLDER / "hostile.toml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    outcome = fl.record("Design.from_toml", "file", f"text {fl.label(text)}", fl.classify(
        lambda: Design.from_toml(path), names=("hostile.toml",), check=check_design))
    assert outcome.cls not in fl.BAD, f"{text!r}: {outcome}"


@HYPOTHESIS
@given(lines=st.lists(st.one_of(
    st.text(alphabet="0123456789.,;-e \t#", max_size=12),
    st.sampled_from(["t,a", "0,1,000", "1e400,1", "nan,1", "0.1;0,5", "", "# c"])),
    min_size=1, max_size=20))
def test_accelerometer_files_with_hostile_text(lines: list[str]) -> None:
    path = FOLDER / "hostile.csv"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    outcome = fl.record("io.read_accelerometer", "file", f"lines {fl.label(lines)}",
                        fl.classify(lambda: read_accelerometer(path), names=("hostile.csv",),
                                    check=lambda r: fl.finite_arrays(r.t, r.acceleration)))
    assert outcome.cls not in fl.BAD, f"{lines!r}: {outcome}"


# ------------------------------------------------------------------------------- sweep


def check_sweep(n_designs: int, names: Sequence[str]) -> Callable[[Any], str | None]:
    def check(df: Any) -> str | None:
        if len(df) != n_designs:
            return f"loss: {len(df)} rows for {n_designs} designs"
        missing = [c for c in names if c not in df.columns]
        if missing:
            return f"loss: parameter columns {missing} missing"
        ran = df["error"].isna()
        metrics = df.loc[ran, [c for c in METRICS
                               if c in df.columns and c != "settling_time_s"
                               and c != "dominant_frequency_Hz"]]
        if not np.isfinite(metrics.to_numpy(dtype=float)).all():
            return "a design that ran has non-finite metrics"
        if not all(e is None or isinstance(e, str) for e in df["error"]):
            return "error column holds something other than None or a message"
        return None

    return check


SWEEP_BASE = DESIGN.with_overrides({"t_end": 0.01})


def _sweep_cases() -> list[tuple[str, str, Callable[[], Any], Callable[[Any], Any]]]:
    out: list[tuple[str, str, Callable[[], Any], Callable[[Any], Any]]] = []
    for name in ("load", "attachment", "blade.n_nodes", "blade.ei", "t_end", "dt",
                 "friction.law", "screen.curvature"):
        for lab, v in fl.SCALARS:
            out.append((f"grid[{name}]", lab,
                        lambda n=name, v=v: wiperrs.sweep(SWEEP_BASE, grid={n: [15.0, v]}
                                                          if n == "load" else {n: [v]},
                                                          progress=False),
                        check_sweep(2 if name == "load" else 1, [name])))
    for lab, v in [*fl.SCALARS, ("{'load': []}", {"load": []}), ("{1: [1]}", {1: [1]}),
                   ("{'load': range(3)}", {"load": range(3)})]:
        out.append(("grid", lab, lambda v=v: wiperrs.sweep(SWEEP_BASE, grid=v, progress=False),
                    check_sweep(3, ["load"]) if lab == "{'load': range(3)}" else
                    check_sweep(1, [])))
    for lab, v in [*fl.SCALARS, ("[{}]", [{}]), ("[None]", [None]), ("[{'x': 1}]", [{"x": 1}]),
                   ("[{'load': -1}, {'load': 15}]", [{"load": -1.0}, {"load": 15.0}])]:
        n = 2 if isinstance(v, list) and len(v) == 2 else 1
        out.append(("designs", lab,
                    lambda v=v: wiperrs.sweep(SWEEP_BASE, designs=v, progress=False),
                    check_sweep(n, ["load"] if n == 2 else [])))
    for param in ("metrics", "n_threads", "progress", "executor", "base"):
        for lab, v in [*fl.SCALARS, ("pool", ThreadPoolExecutor(1))]:
            out.append((param, lab, lambda p=param, v=v: wiperrs.sweep(
                **{"base": SWEEP_BASE, "progress": False, **{p: v}}), check_sweep(1, [])))
    return out


def test_sweep_with_hostile_grids_designs_and_options() -> None:
    bad = []
    for parameter, lab, call, check in _sweep_cases():
        outcome = fl.record("sweep", parameter, lab, fl.classify(
            call, names=(parameter.split("[")[-1].rstrip("]"), "grid", "design", "metric",
                         "executor", "base", "parameter", "n_threads", "progress"),
            check=check))
        if outcome.cls in fl.BAD:
            bad.append(f"sweep({parameter}={lab}): {outcome}")
    assert bad == [], "\n".join(bad)


# --------------------------------------------------------------------------------- CLI


def _cli(argv: list[str], folder: Path) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    os.chdir(folder)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            status = cli_main(argv)
    finally:
        os.chdir(here)
    return status, out.getvalue(), err.getvalue()


def _cli_case(argv: list[str], folder: Path) -> Callable[[], Any]:
    def call() -> Any:
        status, out, err = _cli(argv, folder)
        if status == 2 or status == 1:
            if err.count("\n") != 1 or not err.startswith("wiperrs: error: "):
                raise AssertionError(f"status {status} with stderr {err!r}")
            if "internal error" in err:
                raise AssertionError(err)
            raise wiperrs.InputError(err) if status == 2 else wiperrs.SimulationError(err)
        return status, out, err

    return call


def check_cli(result: Any) -> str | None:
    status, _out, err = result
    if status != 0:
        return f"status {status}: {err!r}"
    if "Traceback" in err or "internal error" in err:
        return err
    return None


CLI_VALUES = ["nan", "inf", "-inf", "1e400", "-1", "0", "1e308", "5e-324", "[1, 2]", '"x"',
              "true", "", "[" * 300 + "]" * 300, "1+1j", "0x10", "{a = 1}"]


def test_cli_with_hostile_values() -> None:
    folder = FOLDER / "cli"
    folder.mkdir(exist_ok=True)
    cases = []
    for name in ("load", "run.attachment", "blade.n_nodes", "blade.ei", "screen.curvature",
                 "lip.mass", "friction.g1", "run.t_end", "run.dt", "omega"):
        for text in CLI_VALUES:
            command = "simulate" if name in ("lip.mass", "friction.g1", "omega",
                                             "run.t_end", "run.dt") else "contact"
            cases.append((f"--set {name}", repr(text)[:30], _cli_case(
                [command, "--set", "blade.n_nodes=31", "--set", "t_end=0.01", "--set",
                 f"{name}={text}", "-o", "o.npz"], folder)))
    for option, values in (("--peaks", ["-1", "0", "x", "1e400"]),
                           ("--t-start", ["nan", "inf", "-1e308"]),
                           ("--f-max", ["nan", "-1", "0", "inf"]),
                           ("--tolerance", ["nan", "-1", "0"]),
                           ("--window", ["nope", "", "kaiser"]),
                           ("--out", ["", ".", "/", "o.npz/"]),
                           ("--plot", ["x.nope", "", "o.npz"])):
        for text in values:
            cases.append((option, repr(text), _cli_case(
                ["spectrum", "--set", "blade.n_nodes=31", "--set", "t_end=0.05", option, text],
                folder)))
    bad = fl.run_catalogue("cli.main", cases,
                           names=lambda p: ("wiperrs: error",), check=check_cli)
    assert bad == [], "\n".join(bad)
