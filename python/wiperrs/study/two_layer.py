"""The paper's dynamic study (findings 6–9) on the blade in motion, beside the paper's chain.

Both models share the blade, the screen and so the contact forces (findings 1–5 are the same
in both); they differ in what moves. The chain (:meth:`wiperrs.Design.paper_chain`) is the
paper's: each node the blade body per metre on the lip spring, on a fixed base. The blade in
motion (:meth:`wiperrs.Design.reference`) is a body bending in the screen's plane, held by
the arm over the connector, carrying the light lip tip on whose tip the friction acts.

The two-layer model is judged on its own neighbourhood: each of its own values (the lip tip,
the body, the arm) at the ends of its range in :data:`wiperrs.reference.TABLE`, one at a
time, the blade kept (the blade's values are varied in the chain's neighbourhood, and only
move the contact forces both models share).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields, replace

from .. import reference, validity
from .._common.types import FloatArray
from ..contact.blade import Blade
from ..design import Design
from ..dynamics.body import Body
from ..dynamics.friction import Stribeck
from ..dynamics.lip import Lip
from .contact import ContactStudy
from .dynamics import DynamicsStudy, dynamics_findings, dynamics_study
from .types import Finding
from .variants import Recipe

Progress = Callable[[str], None]


@dataclass(frozen=True)
class TwoLayerRecipe:
    """The free values of the blade in motion; :meth:`design` builds the design they give,
    deriving the dampings from their ratios as :mod:`wiperrs.reference` does."""

    tip_mass: float = reference.LIP_TIP_MASS
    lip_stiffness: float = reference.LIP_TIP_STIFFNESS
    damping_ratio: float = reference.DAMPING_RATIO
    coupling_stiffness: float = reference.COUPLING_STIFFNESS
    body_mass: float = reference.BODY_MASS
    bending_stiffness: float = reference.BODY_BENDING_STIFFNESS
    body_damping_ratio: float = reference.BODY_DAMPING_RATIO
    support_stiffness: float = reference.ARM_STIFFNESS
    arm_mass: float = reference.ARM_EFFECTIVE_MASS
    support_damping_ratio: float = reference.ARM_DAMPING_RATIO
    omega: float = reference.OMEGA

    def lip(self) -> Lip:
        """The lip tip: its damping ratio at its own frequency on the body, the coupling
        damper stiffness-proportional (one loss factor)."""
        damping = 2.0 * self.damping_ratio * math.sqrt(self.lip_stiffness * self.tip_mass)
        return Lip(mass=self.tip_mass, stiffness=self.lip_stiffness, damping=damping,
                   coupling_stiffness=self.coupling_stiffness,
                   coupling_damping=self.coupling_stiffness * damping / self.lip_stiffness)

    def body(self) -> Body:
        """The body: mass-proportional damping at its ratio for the first free-free bending
        mode, the arm's damping at its ratio for the blade translating on the arm."""
        # Written as wiperrs.reference writes BODY_DAMPING: the reference recipe gives the
        # reference body to the last bit.
        damping = (2.0 * self.body_damping_ratio * self.body_mass
                   * (4.7300408 / reference.LENGTH) ** 2
                   * math.sqrt(self.bending_stiffness / self.body_mass))
        support_damping = 2.0 * self.support_damping_ratio * math.sqrt(
            self.support_stiffness * (self.body_mass * reference.LENGTH + self.arm_mass))
        return Body(mass=self.body_mass, bending_stiffness=self.bending_stiffness,
                    damping=damping,
                    support_stiffness=self.support_stiffness,
                    support_damping=support_damping, arm_mass=self.arm_mass)

    def design(self, *, t_end: float, blade: Blade | None = None) -> Design:
        """The design at the nominal point on ``blade`` (default: the reference recipe's)."""
        chain = Recipe(omega=self.omega).design(t_end=t_end)
        return replace(chain, blade=chain.blade if blade is None else blade, lip=self.lip(),
                       body=self.body(), friction=Stribeck(*reference.MAKKAR),
                       dt=reference.TWO_LAYER_DT, sample_rate=reference.TWO_LAYER_SAMPLE_RATE)


#: Each varied field of :class:`TwoLayerRecipe`, its entry in :data:`wiperrs.reference.TABLE`,
#: a label and the unit (with the scale the label shows it in).
_VARIED = (
    ("tip_mass", "lip.tip_mass", "lip tip mass", "g/m", 1e3),
    ("lip_stiffness", "lip.stiffness", "lip stiffness", "N/m²", 1.0),
    ("damping_ratio", "lip.damping_ratio", "lip damping ratio", "%", 100.0),
    ("coupling_stiffness", "lip.coupling_stiffness", "coupling", "N", 1.0),
    ("body_mass", "body.mass", "body mass", "kg/m", 1.0),
    ("bending_stiffness", "body.bending_stiffness", "rail bending", "N m²", 1.0),
    ("body_damping_ratio", "body.damping_ratio", "body damping ratio", "%", 100.0),
    ("support_stiffness", "body.support_stiffness", "arm stiffness", "N/m", 1.0),
    ("arm_mass", "body.arm_mass", "arm mass", "kg", 1.0),
    ("support_damping_ratio", "body.support_damping_ratio", "arm damping ratio", "%", 100.0),
    ("omega", "omega", "omega", "rad/s", 1.0),
)


@dataclass(frozen=True)
class TwoLayerVariant:
    """A named change of the two-layer recipe and the source of its range."""

    name: str
    recipe: TwoLayerRecipe
    why: str


def two_layer_neighbourhood() -> list[TwoLayerVariant]:
    """The two-layer model's variants: each of its values at both ends of its range."""
    assert {f for f, *_ in _VARIED} <= {f.name for f in fields(TwoLayerRecipe)}
    out = []
    for field_name, entry_name, label, unit, scale in _VARIED:
        entry = reference.value(entry_name)
        if entry.range is None:  # pragma: no cover - every varied value has a range
            raise ValueError(f"{entry_name} has no range")
        for v in entry.range:
            recipe = TwoLayerRecipe(**{field_name: float(v)})
            out.append(TwoLayerVariant(f"{label} {v * scale:.3g} {unit}", recipe,
                                       f"{entry.status}: {entry.source}"))
    return out


@dataclass(frozen=True)
class TwoLayerStudy:
    """Findings 6–9 on the blade in motion, with its neighbourhood's verdicts, and the
    undamped body modes on the arm (lip tip as added mass)."""

    dynamics: DynamicsStudy
    findings: list[Finding]
    mode_frequencies: FloatArray  # Hz, lowest first
    mode_shapes: FloatArray  # (modes, nodes), each scaled to a largest value of 1
    lip_frequency: float  # Hz: the lip tip alone on a fixed body, sqrt(k_l / m_l) / 2 pi


#: Body modes reported and drawn: those below this frequency (Hz), the band the speed steps
#: excite and resolve (the sampling is 5 kHz).
MODE_BAND = 1500.0


def two_layer_study(contacts: ContactStudy, *, t_end: float,
                    progress: Progress) -> TwoLayerStudy:
    """The blade in motion on the chain's contacts: its speed steps, findings and modes."""
    design = TwoLayerRecipe().design(t_end=t_end, blade=contacts.blade)
    with validity.silenced():
        dyn = dynamics_study(design, contacts)
    findings = dynamics_findings(dyn)
    verdicts: dict[str, dict[int, tuple[bool, ...]]] = {}
    variants = two_layer_neighbourhood()
    for i, v in enumerate(variants):
        progress(f"blade in motion, variant {i + 1}/{len(variants)}: {v.name}")
        with validity.silenced():
            judged = dynamics_findings(dynamics_study(
                v.recipe.design(t_end=t_end, blade=contacts.blade), contacts))
        verdicts[v.name] = {f.number: tuple(c.holds for c in f.checks) for f in judged}
    findings = [f.with_variants({name: per[f.number] for name, per in verdicts.items()})
                for f in findings]
    assert design.body is not None
    freq, shapes = design.body.modes(design.blade, design.attachment, lip=design.lip)
    keep = freq < MODE_BAND
    shapes = shapes[keep]
    scaled = shapes / shapes[range(len(shapes)), abs(shapes).argmax(axis=1)][:, None]
    lip = design.lip
    return TwoLayerStudy(dyn, findings, freq[keep], scaled,
                         math.sqrt(lip.stiffness / lip.mass) / (2.0 * math.pi))
