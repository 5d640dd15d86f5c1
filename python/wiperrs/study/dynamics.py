"""Part 2 of the paper's study: the lip after a step in wiping speed (Figures 10–14, findings
6–9).

At ``t = 0`` the conveyors step from rest to ``omega r_i`` (the design's wiping speed) and the
lip chain responds to the contact forces of each named case, to a uniform load, to the load
that makes the friction force uniform, and, as a single mass–spring–damper, at the centre
point. What is measured, and where, is defined once in :mod:`wiperrs.study.measures`.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from .. import cases, validity
from .._common.types import FloatArray
from ..design import Design
from ..dynamics.simulate import simulate, stable_dt
from ..errors import InputError
from .contact import ContactStudy
from .measures import Response, respond
from .types import Check, Finding

STATEMENTS = {
    6: "Step in wiping speed: lower curvature gives a larger vibration amplitude and a wider "
       "range of frequencies; moving the load point towards the tip reduces the amplitude.",
    7: "The heel (slowest conveyor, falling part of the Stribeck curve) oscillates longer and "
       "more than the tip, even for symmetric distributions.",
    8: "A single node shows one frequency; the multi-node chain shows extra frequencies and "
       "pulses from neighbour interference.",
    9: "A uniform load distribution still excites higher modes (differential friction); uniform "
       "friction force, not uniform load, is the design aim.",
}
#: Finding 8: "pulses" read as a slow modulation of the oscillation envelope of at least this
#: depth (beats of two equal tones give 1; a clean decay 0).
PULSE_DEPTH = 0.2
#: Finding 9: a distribution "excites higher modes" when they hold more than this share of the
#: vibration energy (and "only a single frequency" when less).
HIGHER_MODE_SHARE = 0.01


@dataclass(frozen=True)
class DynamicsStudy:
    """The speed-step responses of findings 6–9 for one design."""

    design: Design
    by_curvature: tuple[Response, Response, Response]
    by_attachment: tuple[Response, Response, Response]
    uniform_load: Response
    uniform_friction: Response
    single: Response
    uniform_load_force: FloatArray
    uniform_friction_force: FloatArray


def uniform_load(design: Design) -> FloatArray:
    """Nodal forces of a uniform lip pressure carrying the arm load (N): trapezoid weights,
    so the end nodes carry half a spacing as in a contact solve."""
    w = np.full(design.blade.n_nodes, design.blade.ds)
    w[[0, -1]] *= 0.5
    out: FloatArray = design.load * w / w.sum()
    return out


def uniform_friction(design: Design) -> FloatArray:
    """Nodal forces that make the steady friction force per length ``mu(omega r_i) N_i / w_i``
    uniform along the blade, carrying the arm load (N)."""
    mu = np.asarray(design.friction.mu(design.omega * design.blade.radius), dtype=np.float64)
    base = uniform_load(design) / mu
    out: FloatArray = design.load * base / base.sum()
    return out


def _runner(design: Design) -> Callable[[FloatArray, Any, float | None], Any]:
    """One speed step of the design's model. The whole blade carries the design's body (if
    any) held over its connector; the single node (``node_length`` given) is one lip node on
    a fixed base in both models: the node alone, without the neighbours it is tied to."""
    support = design.support() if design.body is not None else None

    def run(force: FloatArray, radius: Any, node_length: float | None) -> Any:
        alone = node_length is not None
        return simulate(force, radius, design.omega, design.t_end, lip=design.lip,
                        friction=design.friction, dt=design.dt,
                        sample_rate=design.sample_rate, node_length=node_length,
                        body=None if alone else design.body,
                        support=None if alone else support)
    return run


#: RK4 steps the study falls back to (s), a 1-2-5 series: where a case's stability limit is
#: below the design's own ``dt``, every run of that design takes the largest of these below
#: the smallest limit (one step for all its cases, so they compare at equal numerics).
STEP_SERIES = (1e-4, 5e-5, 2e-5, 1e-5, 5e-6, 2e-6, 1e-6, 5e-7, 2e-7, 1e-7)


def study_step(design: Design, jobs: dict[str, tuple[FloatArray, Any, float | None]]) -> float:
    """The RK4 step of a design's speed steps: its ``dt`` if every case is stable at it, else
    the largest step of :data:`STEP_SERIES` below the smallest stability limit (the light lip
    tip of the blade in motion on a heel-loaded case needs 6e-6 s)."""
    limit = min(stable_dt(force, radius, lip=design.lip, friction=design.friction,
                          node_length=length,
                          body=None if length is not None else design.body,
                          support=None if length is not None or design.body is None
                          else design.support())
                for force, radius, length in jobs.values())
    if design.dt <= limit:
        return design.dt
    step = next((dt for dt in STEP_SERIES if dt <= limit), None)
    if step is None:
        raise InputError(f"the speed steps need an RK4 step below {limit:g} s, under the "
                         f"study's smallest {STEP_SERIES[-1]:g} s: the design is too stiff "
                         "for the study's fixed-step runs")
    return step


def dynamics_study(design: Design, contacts: ContactStudy, *,
                   threads: int | None = None) -> DynamicsStudy:
    """Run the speed steps (in parallel: each run releases the GIL) and measure them."""
    b = design.blade
    centre = (b.n_nodes - 1) // 2
    nominal = contacts.by_curvature[1]
    jobs: dict[str, tuple[FloatArray, Any, float | None]] = {}
    for name, c in zip(cases.CURVATURE_NAMES, contacts.by_curvature, strict=True):
        jobs[f"{name} curvature"] = (c.force, b.radius, None)
    # The central attachment is the nominal case: it is run once.
    for name, c in zip(cases.ATTACHMENT_NAMES[::2], contacts.by_attachment[::2], strict=True):
        jobs[f"{name} attachment"] = (c.force, b.radius, None)
    u_load, u_friction = uniform_load(design), uniform_friction(design)
    jobs["uniform load"] = (u_load, b.radius, None)
    jobs["uniform friction"] = (u_friction, b.radius, None)
    jobs["single node at the centre"] = (nominal.force[centre:centre + 1],
                                         b.radius[centre:centre + 1], b.ds)
    design = replace(design, dt=study_step(design, jobs))
    run = _runner(design)
    workers = threads or min(8, os.cpu_count() or 1)
    with validity.silenced(), ThreadPoolExecutor(max_workers=workers) as pool:
        futures = {k: pool.submit(run, *v) for k, v in jobs.items()}
        resp = {k: respond(k, f.result()) for k, f in futures.items()}
    by_k = tuple(resp[f"{n} curvature"] for n in cases.CURVATURE_NAMES)
    by_a = (resp[f"{cases.ATTACHMENT_NAMES[0]} attachment"], by_k[1],
            resp[f"{cases.ATTACHMENT_NAMES[2]} attachment"])
    return DynamicsStudy(design, by_k, by_a,  # type: ignore[arg-type]
                         resp["uniform load"], resp["uniform friction"],
                         resp["single node at the centre"], u_load, u_friction)


def _mm(values: list[float]) -> list[float]:
    return [1e3 * v for v in values]


def finding_6(st: DynamicsStudy) -> Finding:
    amp = {w: [r.amplitude(w) for r in st.by_curvature] for w in ("heel", "centre", "tip")}
    blade = [r.blade_amplitude for r in st.by_curvature]
    ends = all(a[0] > a[2] and a[1] > a[2] for a in (amp["heel"], amp["tip"]))
    span = [r.frequency_span() for r in st.by_curvature]
    att = [r.blade_amplitude for r in st.by_attachment]
    return Finding(6, STATEMENTS[6], (
        Check("the nominal and low curvature cases have a higher amplitude than the high "
              "curvature case, at the heel and continued at the tip",
              "peak-to-peak displacement after the start-up at the heel and at the tip: low "
              "and nominal curvature above high", ends,
              {"heel_p2p_mm_by_curvature": _mm(amp["heel"]),
               "tip_p2p_mm_by_curvature": _mm(amp["tip"]),
               "centre_p2p_mm_by_curvature": _mm(amp["centre"]),
               "blade_mean_p2p_mm_by_curvature": _mm(blade)}),
        Check("lower curvature gives a wider range of frequencies",
              "the distinct (non-harmonic) peaks of the whole-blade spectrum span a wider band "
              "at low than at high curvature", span[0] > span[2],
              {"frequency_span_Hz_by_curvature": span,
               "frequencies_Hz_low_curvature": st.by_curvature[0].frequencies(),
               "frequencies_Hz_high_curvature": st.by_curvature[2].frequencies()}),
        Check("moving the load point towards the tip reduces the amplitude (a heel-biased "
              "load increases it)",
              "blade-mean peak-to-peak: heel-biased above central above tip-biased",
              att[0] > att[1] > att[2], {"blade_mean_p2p_mm_by_attachment": _mm(att)}),
    ), note="Reported, not judged: the centre point (the paper's Figure 10, whose text is lost) "
            "and the blade mean by curvature.")


def _later(a: float, b: float) -> bool:
    """``a`` settles later than ``b`` (NaN: not within the run)."""
    if np.isnan(a):
        return not np.isnan(b)
    return not np.isnan(b) and a > b


def finding_7(st: DynamicsStudy) -> Finding:
    nom = st.by_curvature[1]
    force = nom.sim.normal_force
    symmetric = bool(np.allclose(force, np.asarray(force)[::-1], rtol=1e-9, atol=1e-12))
    settle = [nom.settling("heel"), nom.settling("tip")]
    return Finding(7, STATEMENTS[7], (
        Check("the heel has a greater level of displacement than the tip despite the "
              "symmetrical distributions",
              "in the symmetric nominal case, peak-to-peak after the start-up: heel above tip",
              symmetric and nom.amplitude("heel") > nom.amplitude("tip"),
              {"heel_p2p_mm": 1e3 * nom.amplitude("heel"),
               "tip_p2p_mm": 1e3 * nom.amplitude("tip"),
               "distribution_symmetric": float(symmetric)}),
        Check("the heel's oscillations continue for a longer time",
              "settling time (5 % band) at the heel later than at the tip (or never)",
              _later(*settle), {"heel_settling_s": settle[0], "tip_settling_s": settle[1]}),
    ))


def finding_8(st: DynamicsStudy) -> Finding:
    chain = st.by_curvature[1]
    single_f = st.single.node_frequencies("centre")
    chain_f = chain.node_frequencies("centre")
    depth = [st.single.pulse_depth("centre"), chain.pulse_depth("centre")]
    return Finding(8, STATEMENTS[8], (
        Check("the single mass-spring-damper shows no interference: one frequency",
              "spectrum of the single node (the centre point's force and speed): one peak "
              "that is not a harmonic", len(single_f) == 1,
              {"single_node_frequencies_Hz": single_f}),
        Check("the chain shows additional frequencies",
              "spectrum of the chain's centre node: more than one peak that is not a harmonic",
              len(chain_f) > 1, {"chain_centre_frequencies_Hz": chain_f}),
        Check("and pulses of displacement",
              f"envelope modulation at the centre: at least {PULSE_DEPTH:.0%} in the chain, "
              "less in the single node", depth[1] >= PULSE_DEPTH > depth[0],
              {"pulse_depth_single_chain": depth}),
    ))


def finding_9(st: DynamicsStudy) -> Finding:
    load, fric = st.uniform_load, st.uniform_friction
    share = [load.higher_mode_share(), fric.higher_mode_share()]
    amp = [load.blade_amplitude, fric.blade_amplitude]
    heel = [load.amplitude("heel"), fric.amplitude("heel")]
    return Finding(9, STATEMENTS[9], (
        Check("the high frequency content in the uniform case is because of differential "
              "frictional loading: higher modes are excited",
              f"under a uniform load, the chain's modes other than the uniform one hold more "
              f"than {HIGHER_MODE_SHARE:.0%} of the vibration energy",
              share[0] > HIGHER_MODE_SHARE,
              {"higher_mode_share_uniform_load_uniform_friction": share,
               "frequencies_uniform_load_Hz": load.frequencies()}),
        Check("without differential loading one should observe only a single frequency",
              f"under a uniform friction force, the higher modes hold less than "
              f"{HIGHER_MODE_SHARE:.0%}", share[1] < HIGHER_MODE_SHARE,
              {"frequencies_uniform_friction_Hz": fric.frequencies()}),
        Check("uniform friction, not uniform load, is the design aim",
              "blade-mean peak-to-peak lower under the uniform friction force than under the "
              "uniform load", amp[1] < amp[0],
              {"blade_mean_p2p_mm_uniform_load_uniform_friction": _mm(amp),
               "heel_p2p_mm_uniform_load_uniform_friction": _mm(heel)}),
    ))


def dynamics_findings(study: DynamicsStudy) -> list[Finding]:
    """Findings 6–9, clause by clause."""
    return [f(study) for f in (finding_6, finding_7, finding_8, finding_9)]


def dynamics_results(study: DynamicsStudy) -> dict[str, Any]:
    """Each response's key numbers for ``results.json``."""
    def row(r: Response) -> dict[str, Any]:
        return {"label": r.label, "heel_p2p_m": r.amplitude("heel"),
                "centre_p2p_m": r.amplitude("centre"), "tip_p2p_m": r.amplitude("tip"),
                "blade_mean_p2p_m": r.blade_amplitude,
                "frequencies_Hz": r.frequencies(), "frequency_range_Hz": r.frequency_range(),
                "spectral_resolution_Hz": r.spectrum.resolution,
                "warnings": list(r.sim.warnings)}

    return {"omega_rad_per_s": study.design.omega, "t_end_s": study.design.t_end,
            "by_curvature": [row(r) for r in study.by_curvature],
            "by_attachment": [row(r) for r in study.by_attachment],
            "uniform_load": row(study.uniform_load),
            "uniform_friction": row(study.uniform_friction),
            "single_node": row(study.single)}
