"""The reference design, value by value, with where each value comes from.

Every reference value of the package is defined here once: :meth:`wiperrs.Blade.reference`,
:meth:`wiperrs.Lip.reference`, :meth:`wiperrs.Stribeck.reference`, :mod:`wiperrs.cases`,
:meth:`wiperrs.Design.reference` and :meth:`wiperrs.WipePattern.reference` read them. Each is
marked

- **sourced**: a public text states it (cited);
- **derived**: computed from sourced values or from standard mechanics (the working is given);
- **estimate**: engineering judgement where no source was found, with the range over which the
  study shows the sensitivity of its findings (:data:`TABLE`, ``range``).

No value is chosen to make a finding of the study hold: where the grounded reference disagrees
with the paper, the study's report says so.

The two models and what moves in each
-------------------------------------
**The blade in motion** (the reference, :meth:`wiperrs.Design.reference`): a body (the rail
with its rubber back and spoiler, ``BODY_MASS`` per metre) bends in the screen's plane with
the rail's own stiffness (``BODY_BENDING_STIFFNESS`` = ``E t b³ / 12``) and is held by the arm
over the connector (``ARM_STIFFNESS``, ``ARM_EFFECTIVE_MASS``); it carries the lip tip
(``LIP_TIP_MASS``: the flap's rubber rotating on its hinge) on the lip's tangential spring, and
the friction acts on the tip. Each part brings its own frequencies: the arm and blade as a
whole (translation and yaw on the arm: a few to tens of Hz), the rail's bending (97 / 267 /
523 Hz free-free with the lip tip riding on it), the lip tip on its hinge (about 310 Hz);
none is chosen to hit a number.

**The paper's chain** (:meth:`wiperrs.Design.paper_chain`): one layer, whose node mass is the
blade body per metre (0.15 kg/m) resting on the lip's tangential spring, with a lip-scale
coupling between neighbours; the node rings at ``sqrt(k/m)/2 pi = 41 Hz``, inside the 30–50 Hz
of the companion simulations (Graham, Knowles & Mavros, SAE 2023-01-0602) and the < 100 Hz
chatter band (Goto et al., JSAE Review 22, 2001). It is the two-layer model with the body held
fixed and the body's mass moved onto the lip: phenomenological, kept to reproduce the paper.

Sources
-------
- Seed paper: Proc. IMechE Part D (2023), doi 10.1177/09544070231164792 (308 lip nodes; the
  model; the findings the study tests).
- FMVSS 104 S4.1.1 (49 CFR 571.104): one wiping frequency of at least 45 cycles/min.
- A 2003 GM service procedure: arm tip force 8.3–10.1 N (30–36 oz).
- UNECE informal document IGPG-09-04e (wiper laboratory test): line load 15 g/cm (14.7 N/m).
- Valeo Flat Blade 2 press release (2007): a 600 mm blade weighs 101 g.
- US 2007/0251044 A1: blade vertebrae 450–550 mm for cars, up to 850 mm for trucks.
- Appel, US 4,028,770 (as quoted in IPR2016-00034): the backing is curved "sharper than the
  windshield", "the curvature in the center section is sharper than in the end sections", so
  that uniform pressure results from a force at the centre (our pre-curvature rule).
- NordGlass interview (just-auto.com): relative cross-curvature 1.0–1.5 % normal, 3.5 % strongly
  bent.
- Makkar, Dixon, Sawyer & Hu, IEEE/ASME AIM 2005: the friction law's form; its coefficients
  (0.25, 100, 10, 0.1, 100, 0.01) are those of the MathWorks System Identification friction
  example (synthetic data), whose kinetic minimum 0.104 matches wet wiper friction
  mu ≈ 0.1 (Graham et al., SAE 2023-01-0602).
- Chloroprene rubber data sheets: density 1230 kg/m³ unfilled, 1300–1500 filled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

Status = Literal["sourced", "derived", "estimate"]


@dataclass(frozen=True)
class Value:
    """One reference value: what it is, its unit, where it comes from, and the range the study
    varies it over (``None`` where it is not varied)."""

    name: str
    value: float
    unit: str
    status: Status
    source: str
    range: tuple[float, float] | None = None


# --- the blade ---------------------------------------------------------------------------

#: Blade length (m). Estimate: a 26-inch driver-side blade; car vertebrae are 450–550 mm and
#: truck ones up to 850 mm (US 2007/0251044 A1).
LENGTH = 0.65
#: Lip nodes (the paper's mesh on the underside of the rubber).
NODES = 308
#: Young's modulus of the spring steel rail (Pa): carbon spring steel (handbook value).
STEEL_MODULUS = 206e9
#: Rail section (m): one rail 10 × 1.1 mm. Estimate: no rail dimensions were found; plausible
#: sections of one or two rails give EI = 0.07–0.33 N m².
RAIL_WIDTH = 0.010
RAIL_THICKNESS = 0.0011
#: Backbone bending stiffness EI (N m²), derived from the rail section: E b t³ / 12 = 0.228.
EI = STEEL_MODULUS * RAIL_WIDTH * RAIL_THICKNESS**3 / 12.0
#: Arm connector (adapter) length (m) and its stiffening of the backbone. Estimates.
CONNECTOR_LENGTH = 0.06
CONNECTOR_FACTOR = 20.0
#: Winkler stiffness of the lip under the blade (N/m²). Derived two ways: a hinged lip flap
#: (neck stiffness E' t_n³ / (12 h_n), flap 4 mm long tilted 30–45°) gives 1e4–5e4; 24 N pressing
#: a 0.65 m blade by 1.5 mm (Holenko et al. 2024, as quoted in the project's notes; not re-found)
#: gives 2.5e4. With it the mean
#: lip compression at the nominal load is 0.6 mm of a ~4 mm lip.
FOUNDATION = 2.5e4
#: Distance from the wiper spindle to the heel (m). Estimate (arm length to the connector minus
#: half the blade: 0.08–0.20 m).
HEEL_RADIUS = 0.12

# --- the operating point and the study's cases --------------------------------------------

#: Arm load (N). Sourced: an arm tip force of 8.3–10.1 N (GM service procedure); a laboratory
#: line load of 14.7 N/m (UNECE IGPG-09-04e) over 0.65 m is 9.6 N.
NOMINAL_LOAD = 10.0
#: Screen curvature along the blade line (1/m), derived: a relative cross-curvature of
#: 1.0–1.5 % (normal) to 3.5 % (strongly bent) of a 1.3–1.5 m screen is 0.04–0.2 1/m
#: (curvature ≈ 8 sag / chord²). Nominal 0.1 (radius 10 m).
NOMINAL_CURVATURE = 0.1
#: Central attachment (fraction of the length from the heel).
NOMINAL_ATTACHMENT = 0.5
#: The study's cases, one factor at a time about the nominal point: screen curvature (the
#: derived range 0.05–0.2 1/m), arm load (±25 %: the sourced tip forces 8.3–10.1 N and the
#: study's 10–20 N range of the paper's era; estimate) and attachment (±0.04 L = ±26 mm off
#: centre; estimate).
CURVATURES = (0.05, NOMINAL_CURVATURE, 0.2)
LOADS = (7.5, NOMINAL_LOAD, 12.5)
ATTACHMENTS = (0.46, NOMINAL_ATTACHMENT, 0.54)

# --- the lip -------------------------------------------------------------------------------

#: Mass per metre (kg/m) moving on the lip spring: the blade body, derived from a 600 mm flat
#: blade of 101 g (0.168 kg/m with its adapter; the adapter, 10–20 g, does not ride on the lip).
LIP_MASS = 0.15
#: Tangential lip stiffness per metre (N/m²), derived: the lip neck as a bending hinge in series
#: with the flap as a cantilever (plane strain, E' = 4 G, G = 1.2 MPa from Shore A 60–65), neck
#: 0.5–0.8 mm thick, flap 4 mm long and 1.5 mm thick, gives 0.6–1.8e4; the normal load softens
#: it by about q / flap length. The result scales with the neck thickness cubed.
LIP_STIFFNESS = 1.0e4
#: Loss factor of the lip rubber at 10–100 Hz (estimate for filled NR/CR: 0.05–0.2); the damping
#: ratio of a hysteretic damper at resonance is half of it.
LOSS_FACTOR = 0.1
DAMPING_RATIO = LOSS_FACTOR / 2.0
#: Damping per metre (N s/m²) that gives that ratio at the node frequency: 2 zeta sqrt(k m).
LIP_DAMPING = 2.0 * DAMPING_RATIO * math.sqrt(LIP_STIFFNESS * LIP_MASS)
#: Shear modulus of the lip rubber (Pa) and the flap's thickness and length (m) behind the
#: coupling; estimates (Shore A 60–65 by Gent's relation; flap dimensions not found).
RUBBER_SHEAR_MODULUS = 1.2e6
FLAP_THICKNESS = 1.5e-3
FLAP_LENGTH = 4.0e-3
#: Coupling stiffness along the blade (N), derived: neighbouring parts of the flap are joined by
#: its twist, St Venant torsion G J / l² with J = l t³ / 3, i.e. ``G t³ / (3 l)`` = 0.34 N. (The
#: shear stiffness G A would overstate it ~20×: a hinged flap rotates rather than shears.)
COUPLING_STIFFNESS = RUBBER_SHEAR_MODULUS * FLAP_THICKNESS**3 / (3.0 * FLAP_LENGTH)
#: Coupling damping (N s): the same loss factor, so stiffness-proportional.
COUPLING_DAMPING = COUPLING_STIFFNESS * LIP_DAMPING / LIP_STIFFNESS

# --- the lip tip of the blade in motion (two-layer reference) --------------------------------

#: Density of the lip rubber (kg/m³): filled chloroprene, 1300-1500 (data sheets; the low end).
RUBBER_DENSITY = 1300.0
#: Mass per metre of the lip tip (kg/m), derived: the flap (``FLAP_THICKNESS x FLAP_LENGTH``
#: = 6 mm² of rubber, 7.8e-3 kg/m) rotates on its hinge, so its tip carries a third of it (a
#: uniform bar about one end: kinetic energy ``m l² theta'² / 6``).
LIP_TIP_MASS = RUBBER_DENSITY * FLAP_THICKNESS * FLAP_LENGTH / 3.0
#: Tangential stiffness per metre between the lip tip and the body (N/m²): the lip's hinge and
#: flap, the same derivation as ``LIP_STIFFNESS``.
LIP_TIP_STIFFNESS = LIP_STIFFNESS
#: Damping of the tip on its hinge (N s/m²): the rubber's damping ratio at the tip's own
#: frequency, ``2 zeta sqrt(k m)``.
LIP_TIP_DAMPING = 2.0 * DAMPING_RATIO * math.sqrt(LIP_TIP_STIFFNESS * LIP_TIP_MASS)
#: Coupling damping of the tip (N s): the same loss factor, stiffness-proportional.
LIP_TIP_COUPLING_DAMPING = COUPLING_STIFFNESS * LIP_TIP_DAMPING / LIP_TIP_STIFFNESS

# --- the body of the blade in motion -------------------------------------------------------

#: A 600 mm flat blade weighs 101 g (Valeo Flat Blade 2, 2007), adapter included (sourced).
BLADE_MASS = 0.101
BLADE_MASS_LENGTH = 0.600
#: The adapter's mass (kg), which moves with the arm, not the rail. Estimate: 10-20 g.
ADAPTER_MASS = 0.015
#: Mass per metre of the body (kg/m), derived: the blade without its adapter, per metre,
#: less the lip tip that moves on its own: (101 - 15) g / 0.6 m - 2.6 g/m = 0.141.
BODY_MASS = (BLADE_MASS - ADAPTER_MASS) / BLADE_MASS_LENGTH - LIP_TIP_MASS
#: Bending stiffness of the body in the screen's plane (N m²), derived: the rail bends about its
#: thin axis's normal, ``E t b³ / 12`` with the rail 10 mm wide (``b``) and 1.1 mm thick
#: (``t``): 18.9. The rubber back (E ≈ 5 MPa) adds 4e-3 and is left out.
BODY_BENDING_STIFFNESS = STEEL_MODULUS * RAIL_THICKNESS * RAIL_WIDTH**3 / 12.0
#: Damping ratio of the rail's bending in its rubber (estimate, 1-5 %; steel alone is 0.1 %).
BODY_DAMPING_RATIO = 0.02
#: The body's damping per metre (N s/m²), derived: mass-proportional, that ratio at the first
#: free-free bending frequency ``(4.730 / L)² sqrt(B / m_b)``.
BODY_DAMPING = (2.0 * BODY_DAMPING_RATIO * BODY_MASS
                * (4.7300408 / LENGTH) ** 2 * math.sqrt(BODY_BENDING_STIFFNESS / BODY_MASS))
#: Length of the wiper arm from the spindle to the connector (m), derived: heel radius plus
#: half the blade.
ARM_LENGTH = HEEL_RADIUS + 0.5 * LENGTH
#: The arm's lateral (in the screen's plane) bending stiffness (N m²). Estimate: a pressed
#: steel channel 16 mm wide with 10 mm flanges of 1.2 mm, ``I ≈ 2e-9 m⁴``: 400 N m²
#: (half to twice that for other arms).
ARM_LATERAL_EI = 400.0
#: The arm's lateral stiffness at the blade (N/m), derived: a cantilever from the spindle head,
#: ``3 EI / l³`` = 1.4e4.
ARM_STIFFNESS = 3.0 * ARM_LATERAL_EI / ARM_LENGTH**3
#: The arm's mass (kg). Estimate: a steel arm with its spring, 0.2-0.35 kg.
ARM_MASS = 0.25
#: The arm's effective mass at the blade (kg), derived: a cantilever's tip mass for its first
#: mode is 33/140 of its own (Rayleigh), plus the adapter, which moves with it.
ARM_EFFECTIVE_MASS = 33.0 / 140.0 * ARM_MASS + ADAPTER_MASS
#: Damping ratio of the arm-blade translation (estimate: a bolted arm with a rubber-lined
#: adapter, 2-10 %).
ARM_DAMPING_RATIO = 0.05
#: The arm's lateral damping at the blade (N s/m), derived: that ratio for the blade and arm
#: translating on the arm's stiffness, ``2 zeta sqrt(K_a (m_b L + m_a))``.
ARM_DAMPING = 2.0 * ARM_DAMPING_RATIO * math.sqrt(
    ARM_STIFFNESS * (BODY_MASS * LENGTH + ARM_EFFECTIVE_MASS))
#: The body modes the integrators keep (Hz): numerical, not physical. Twice the top of the
#: squeal band (2-2.5 kHz, Reddyhoff et al. 2015); the modes above it respond quasi-statically
#: to the lip (their share of the response is ``(f / f_mode)²``; the study shows the
#: sensitivity).
BODY_MODE_CUTOFF = 5000.0
#: RK4 step of the two-layer reference (s): the light lip tip's friction damping near sticking
#: (the law's slope at zero slip times the node's force over the tip's mass: 1.9e5 1/s under
#: the nominal pressure) limits RK4 to 1.4e-5 s there, and to 6e-6 s under the force peaks of
#: the off-centre attachment cases; 5e-6 s runs every case of the study. Twice the load halves
#: the limit (``stable_dt`` gives it).
TWO_LAYER_DT = 5.0e-6
#: Samples per second of the two-layer reference: the rail's bending and the tip's modes
#: reach past 1 kHz.
TWO_LAYER_SAMPLE_RATE = 5000.0

# --- friction ------------------------------------------------------------------------------

#: Makkar coefficients g1..g6: the law's form is Makkar et al. (2005); the numbers are those of
#: the MathWorks friction-identification example (synthetic data). Peak 0.29 near 0.02 m/s,
#: steepest fall near 0.04 m/s, minimum 0.104 near 0.35 m/s (the sourced wet level mu ≈ 0.1),
#: rising slowly after. The speeds of the peak and the minimum are estimates: they decide which
#: part of the blade is on the falling branch.
MAKKAR = (0.25, 100.0, 10.0, 0.1, 100.0, 0.01)

# --- wiping ---------------------------------------------------------------------------------

#: Wipe frequency (cycles per minute; a cycle is out and back), sourced: FMVSS 104 S4.1.1 asks
#: for at least 45.
WIPE_CYCLES_PER_MINUTE = 45.0
#: Wipe arc (rad); estimate (80–110 degrees).
WIPE_ARC = math.radians(90.0)
#: Reference wiping speed (rad/s), derived: the mean |omega| of that wipe, 2 arc f = 2.36 rad/s
#: (a sinusoidal wipe peaks at pi arc f = 3.70 rad/s).
OMEGA = 2.0 * WIPE_ARC * WIPE_CYCLES_PER_MINUTE / 60.0

# --- where the linear models stop -----------------------------------------------------------

#: Lip travel (m) beyond which a linear lip spring no longer describes the lip: it flips over at
#: a tip travel of the order of 1 mm (estimate; the tip shifts 3–6 mm at a reversal, and a hinge
#: is close to linear only over a fraction of that).
LIP_FLIP_TRAVEL = 1.0e-3
#: Fraction of the time a node may slide backwards (slip reversed) before a linear lip
#: under steady sliding no longer describes it (estimate).
SLIP_REVERSAL_LIMIT = 0.01
#: Lip compression (m) beyond which the Winkler lip is crushed (the lip is about 4 mm tall;
#: estimate).
LIP_HEIGHT = 4.0e-3


#: Every reference value with its source and the range the study varies it over.
TABLE: tuple[Value, ...] = (
    Value("blade.length", LENGTH, "m", "estimate",
          "26-inch driver blade; vertebrae 450-550 mm (cars), up to 850 mm (US 2007/0251044)"),
    Value("blade.n_nodes", NODES, "-", "sourced", "the paper's 308 lip nodes"),
    Value("blade.ei", EI, "N m^2", "derived",
          "rail 10 x 1.1 mm (estimate), E = 206 GPa: E b t^3 / 12", (0.5 * EI, 1.5 * EI)),
    Value("blade.connector_length", CONNECTOR_LENGTH, "m", "estimate", "adapter 40-80 mm",
          (0.04, 0.08)),
    Value("blade.connector_stiffness_factor", CONNECTOR_FACTOR, "-", "estimate",
          "adapter stiffens the rail x10-x100", (10.0, 40.0)),
    Value("blade.foundation_stiffness", FOUNDATION, "N/m^2", "derived",
          "hinged lip flap; 24 N -> 1.5 mm (Holenko et al. 2024)", (1.0e4, 5.0e4)),
    Value("blade.heel_radius", HEEL_RADIUS, "m", "estimate", "spindle to heel 0.08-0.20 m",
          (0.08, 0.20)),
    Value("load", NOMINAL_LOAD, "N", "sourced",
          "arm tip force 8.3-10.1 N (GM); 14.7 N/m x 0.65 m (UNECE IGPG-09-04e)"),
    Value("screen.curvature", NOMINAL_CURVATURE, "1/m", "derived",
          "relative cross-curvature 1-3.5 % (NordGlass): 0.04-0.2 1/m"),
    Value("lip.mass", LIP_MASS, "kg/m", "derived", "600 mm flat blade of 101 g (Valeo)"),
    Value("lip.stiffness", LIP_STIFFNESS, "N/m^2", "derived",
          "lip neck hinge + flap cantilever, G = 1.2 MPa: 0.6-1.8e4", (0.5e4, 2.0e4)),
    Value("lip.damping_ratio", DAMPING_RATIO, "-", "estimate",
          "half the rubber loss factor 0.05-0.2", (0.025, 0.10)),
    Value("lip.coupling_stiffness", COUPLING_STIFFNESS, "N", "derived",
          "flap twist G t^3 / (3 l): 0.04-1.8 N", (0.1 * COUPLING_STIFFNESS,
                                                    5.0 * COUPLING_STIFFNESS)),
    Value("lip.tip_mass", LIP_TIP_MASS, "kg/m", "derived",
          "flap 1.5 x 4 mm of rubber at 1300 kg/m^3 on its hinge: a third of 7.8e-3 kg/m",
          (1.0e-3, 5.0e-3)),
    Value("body.mass", BODY_MASS, "kg/m", "derived",
          "600 mm blade of 101 g (Valeo) less a 15 g adapter and the lip tip", (0.10, 0.17)),
    Value("body.bending_stiffness", BODY_BENDING_STIFFNESS, "N m^2", "derived",
          "rail 10 x 1.1 mm (estimate) in the screen's plane: E t b^3 / 12",
          (0.5 * BODY_BENDING_STIFFNESS, 1.5 * BODY_BENDING_STIFFNESS)),
    Value("body.damping_ratio", BODY_DAMPING_RATIO, "-", "estimate",
          "rail in its rubber, first bending mode: 1-5 %", (0.01, 0.05)),
    Value("body.support_stiffness", ARM_STIFFNESS, "N/m", "derived",
          "arm as a cantilever 3 EI / l^3, lateral EI 400 N m^2 (estimate)",
          (0.5 * ARM_STIFFNESS, 2.0 * ARM_STIFFNESS)),
    Value("body.arm_mass", ARM_EFFECTIVE_MASS, "kg", "derived",
          "33/140 of a 0.25 kg arm (estimate) plus the adapter", (0.04, 0.10)),
    Value("body.support_damping_ratio", ARM_DAMPING_RATIO, "-", "estimate",
          "arm-blade translation: 2-10 %", (0.02, 0.10)),
    Value("body.mode_cutoff", BODY_MODE_CUTOFF, "Hz", "estimate",
          "numerical: twice the squeal band's top (2.5 kHz)", (2500.0, 10000.0)),
    Value("friction", MAKKAR[0], "-", "estimate",
          "Makkar form; MathWorks example coefficients; minimum 0.104 = wet mu ~ 0.1 (SAE "
          "2023-01-0602)"),
    Value("omega", OMEGA, "rad/s", "derived",
          "mean |omega| of 45 cycles/min (FMVSS 104) over 90 degrees", (1.57, 3.70)),
    Value("validity.lip_flip_travel", LIP_FLIP_TRAVEL, "m", "estimate",
          "a lip flips over at a tip travel of about 1 mm"),
)


def value(name: str) -> Value:
    """The entry of :data:`TABLE` called ``name``."""
    for v in TABLE:
        if v.name == name:
            return v
    raise KeyError(name)
