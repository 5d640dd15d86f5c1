"""One study point: a :class:`Design` holds everything a contact solve plus a lip simulation
needs; TOML in and out; overrides by dotted name; :func:`run` solves and simulates it.

A design file has up to six tables::

    [blade]     # wiperrs.Blade fields; precurvature = "design" (the default), a number or
                # one number per node
    [screen]    # curvature = number or one per node, or heights = one per node
    [lip]       # wiperrs.Lip fields (per unit length of blade)
    [body]      # wiperrs.Body fields: the blade in motion; absent = the paper's chain
    [friction]  # law = "stribeck" (Makkar), "coulomb" or "exponential_stribeck", and its
                # coefficients
    [run]       # load, attachment, omega, t_end, dt, sample_rate

A file with a ``[body]`` table describes the blade in motion and its missing keys keep the
values of :meth:`Design.reference`; a file without one describes the paper's chain, and its
missing keys keep those of :meth:`Design.paper_chain` (a lip on a fixed body is the blade's
body on the lip spring, not the lip tip: the two models' lips differ).

Unknown tables and keys are refused, naming the key and the allowed ones; every value is
validated by the class it goes to. ``wiperrs init`` writes a commented example.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from . import cases, reference, validity
from ._common import present
from ._common import toml as _toml
from ._common.checks import in_open_interval, positive, sample_count, steps_per_sample
from ._common.files import path_argument
from ._common.types import FloatArray
from .contact.blade import Blade, reference_precurvature
from .contact.measures import END_FRACTION
from .contact.screen import Screen
from .contact.solve import Contact, check_load, solve_contact
from .dynamics.body import OWN_BODY, Body, DesignBody, support_extent, with_body
from .dynamics.friction import (
    ALIASES,
    LAWS,
    FrictionLaw,
    Stribeck,
    check_law,
    law_class,
    law_name,
)
from .dynamics.lip import Lip
from .dynamics.simulate import Method, Simulation, check_omega, simulate
from .errors import InputError

__all__ = ["FRICTION_LAWS", "Design", "RunResult", "run"]

#: Friction laws by their name in a design file (``[friction] law = ...``).
FRICTION_LAWS = LAWS

#: Scalar fields of a design, written in the ``[run]`` table.
RUN_KEYS = ("load", "attachment", "omega", "t_end", "dt", "sample_rate")
TABLES = ("blade", "screen", "lip", "body", "friction", "run")
_SCREEN_KEYS = ("curvature", "heights")
#: ``precurvature = "design"``: the profile :meth:`wiperrs.Blade.reference` uses
#: (:func:`wiperrs.design_precurvature` at the nominal point of :mod:`wiperrs.reference`),
#: for the blade's own length, node count, EI and connector.
DESIGNED = "design"

#: The paper chain's run: its 41 Hz lip allows RK4 steps of 1e-4 s.
_PAPER_CHAIN_RUN = {
    "load": cases.NOMINAL_LOAD,
    "attachment": cases.NOMINAL_ATTACHMENT,
    "omega": reference.OMEGA,
    "t_end": 1.0,
    "dt": 1.0e-4,
    "sample_rate": 2000.0,
}
#: The blade in motion's: the light lip tip needs 5e-6 s (see :mod:`wiperrs.reference`), and
#: its modes reach past 1 kHz.
_REFERENCE_RUN = {
    **_PAPER_CHAIN_RUN,
    "dt": reference.TWO_LAYER_DT,
    "sample_rate": reference.TWO_LAYER_SAMPLE_RATE,
}

#: One-line documentation of every key, written as comments by ``wiperrs init``.
KEY_DOCS: dict[str, str] = {
    "blade": "The blade (wiperrs.Blade). s = 0 is the heel (nearest the spindle), s = L the tip.",
    "blade.length": "blade length L (m)",
    "blade.n_nodes": "number of equally spaced lip nodes (the paper uses 308)",
    "blade.ei": "bending stiffness of the spring-steel backbone EI (N m^2)",
    "blade.connector_length": "length of the arm connector, centred on the attachment (m)",
    "blade.connector_stiffness_factor": "EI multiplier over the connector (>= 1)",
    "blade.foundation_stiffness": "Winkler stiffness of the rubber lip k_f (N/m^2)",
    # The recipe's point from wiperrs.reference, so the comment follows the values.
    "blade.precurvature": ('unloaded blade curvature (1/m): "design" (the reference recipe: '
                           f"uniform pressure at {reference.NOMINAL_LOAD:g} N\non a "
                           f"{reference.NOMINAL_CURVATURE:g} 1/m screen, attachment "
                           f"{reference.NOMINAL_ATTACHMENT:g}, no end bias), a number, or one "
                           "number per node"),
    "blade.heel_radius": "distance from the wiper spindle to the heel (m)",
    "screen": ("The screen along the blade line: curvature = a number or one per node (1/m, "
               "positive convex),\nor heights = one per node (m, positive towards the blade)."),
    "screen.curvature": "screen curvature along the blade line (1/m)",
    "screen.heights": "screen height under each node (m)",
    "lip": ("The lip (wiperrs.Lip), per unit length of blade: with a [body], the lip tip tied "
            "to the body;\nwithout, the paper's chain (the blade body on the lip spring)."),
    "lip.mass": "lip mass (kg/m)",
    "lip.stiffness": ("lip stiffness to its rest position (to the body, with one) in the wiping "
                      "direction (N/m^2)"),
    "lip.damping": "lip damping (N s/m^2)",
    "lip.coupling_stiffness": "stiffness coupling neighbouring nodes (N; a node pair sees it / ds)",
    "lip.coupling_damping": "damping coupling neighbouring nodes (N s)",
    "body": ("The body that carries the lip (wiperrs.Body): the rail bending in the screen's "
             "plane, held by the arm\nover the connector. Leave the table out for the paper's "
             "chain."),
    "body.mass": "body mass: rail, rubber back, spoiler (kg/m)",
    "body.bending_stiffness": "bending stiffness in the screen's plane B (N m^2)",
    "body.damping": "body damping to ground (N s/m^2)",
    "body.support_stiffness": "the arm's lateral stiffness at the blade K_a (N/m)",
    "body.support_damping": "the arm's lateral damping at the blade C_a (N s/m)",
    "body.arm_mass": "the arm's effective mass at the blade m_a (kg)",
    "body.mode_cutoff": "highest body mode the integrators keep (Hz; numerical, not physics)",
    "friction": ('Friction law mu(slip velocity): law = "stribeck" (Makkar: '
                 "g1 (tanh(g2 v) - tanh(g3 v)) + g4 tanh(g5 v) + g6 v),\n"
                 '"coulomb" (mu_c, v_reg) or "exponential_stribeck" (mu_s, mu_c, v_s, delta, '
                 "viscous, v_reg)."),
    "friction.law": "which law",
    "friction.g1": "Stribeck peak coefficient",
    "friction.g2": "Stribeck peak rise (s/m)",
    "friction.g3": "Stribeck peak fall (s/m)",
    "friction.g4": "Coulomb level",
    "friction.g5": "Coulomb rise (s/m)",
    "friction.g6": "viscous slope (s/m)",
    "friction.mu_c": "Coulomb (kinetic) coefficient",
    "friction.mu_s": "static coefficient",
    "friction.v_s": "Stribeck speed (m/s)",
    "friction.delta": "Stribeck exponent",
    "friction.viscous": "viscous coefficient (s/m)",
    "friction.v_reg": "smooth-sign regularisation speed (m/s)",
    "run": "The study point: arm load and where it acts, wiping speed, time grid.",
    "run.load": "arm load (N)",
    "run.attachment": "attachment point as a fraction of the length from the heel, in (0, 1)",
    "run.omega": "wiping angular speed (rad/s), a step at t = 0",
    "run.t_end": "simulated time (s)",
    "run.dt": "RK4 time step (s)",
    "run.sample_rate": "output samples per second (1/dt must be a whole multiple of it)",
}


def _friction_doc(given: Mapping[str, Any], base: Mapping[str, Any],
                  prefix: str) -> tuple[Any, dict[str, Any]]:
    """The ``[friction]`` table's law class and its coefficients (the base's where the law is
    the same), every key checked against the law."""
    friction_in = dict(given)
    law = friction_in.pop("law", base["law"])
    law_cls = law_class(law, where=f"{prefix}[friction] ")
    law = ALIASES.get(law, law)
    allowed = _field_names(law_cls)
    for key in friction_in:
        if key not in allowed:
            raise InputError(f"{prefix}[friction] unknown key {key!r} for law {law!r}: "
                             f"allowed law, {', '.join(allowed)}")
    _check_types(f"{prefix}[friction] ", friction_in, ())
    base_friction = dict(base)
    same_law = base_friction.pop("law") == law
    friction_doc = {**(base_friction if same_law else {}), **friction_in}
    missing = [f.name for f in dataclasses.fields(law_cls)
               if f.default is dataclasses.MISSING
               and f.default_factory is dataclasses.MISSING and f.name not in friction_doc]
    if missing:
        raise InputError(f"{prefix}[friction] law {law!r} needs {', '.join(missing)} "
                         f"(its keys: {', '.join(allowed)})")
    return law_cls, friction_doc


def check_run(values: Mapping[str, Any]) -> dict[str, float]:
    """The ``[run]`` scalars (:data:`RUN_KEYS`) validated, alone and together (the time grid:
    ``dt <= t_end``, a whole number of steps per sample, at least one sample)."""
    out = {
        "load": check_load(values["load"]),
        "attachment": in_open_interval("attachment", values["attachment"], 0.0, 1.0),
        "omega": check_omega("omega", values["omega"]),
        "t_end": positive("t_end", values["t_end"]),
        "dt": positive("dt", values["dt"]),
        "sample_rate": positive("sample_rate", values["sample_rate"]),
    }
    if out["dt"] > out["t_end"]:
        raise InputError(f"dt = {out['dt']} is invalid: allowed <= t_end = {out['t_end']}")
    steps_per_sample(out["dt"], out["sample_rate"])
    sample_count("t_end", out["t_end"], out["sample_rate"])
    return out


def _field_names(cls: type) -> list[str]:
    return [f.name for f in dataclasses.fields(cls) if f.init]


def _designed_precurvature(values: Mapping[str, Any]) -> FloatArray | None:
    """The pre-curvature :meth:`wiperrs.Blade.reference` uses, for a blade with these
    length, node count, EI and connector; None for a profiled (per-element) EI, which the
    rule is not written for."""
    if np.ndim(values["ei"]) != 0:
        return None
    return reference_precurvature(
        length=values["length"], n_nodes=values["n_nodes"], ei=values["ei"],
        connector_length=values["connector_length"],
        connector_stiffness_factor=values["connector_stiffness_factor"],
        foundation_stiffness=values["foundation_stiffness"])


def _plain_fields(obj: Any) -> dict[str, Any]:
    """A dataclass's init fields as plain values (``math.inf`` stays a float)."""
    return {name: _plain(getattr(obj, name)) for name in _field_names(type(obj))}


def _plain(value: Any) -> Any:
    """A value as TOML can hold it (numpy arrays and scalars to lists and floats)."""
    if isinstance(value, np.ndarray):
        return [float(x) for x in value.ravel()]
    if isinstance(value, np.floating):
        return float(value)
    if isinstance(value, np.integer):
        return int(value)
    return value


def _check_types(where: str, table: Mapping[str, Any], strings: tuple[str, ...]) -> None:
    """Refuse booleans, tables and (except for `strings` keys) strings where numbers belong."""
    for key, value in table.items():
        items = value if isinstance(value, list) else [value]
        for item in items:
            if isinstance(item, (bool, np.bool_)):
                raise InputError(f"{where}{key} = {str(item).lower()} is invalid: allowed a "
                                 "number")
            if isinstance(item, (dict, list)):
                raise InputError(f"{where}{key} is invalid: allowed a number or a flat array "
                                 "of numbers")
            if isinstance(item, str) and key not in strings:
                raise InputError(f"{where}{key} = {item!r} is invalid: allowed a number")


@dataclass(frozen=True)
class Design:
    """Everything one study point needs: blade, screen, arm load and attachment, lip,
    friction, wiping speed and the time grid.

    Parameters
    ----------
    blade, screen
        The blade and the screen along its line (:class:`wiperrs.Blade`,
        :class:`wiperrs.Screen`; a per-node screen must match ``blade.n_nodes``).
    load
        Arm load (N, > 0).
    attachment
        Attachment point as a fraction of the length from the heel, in (0, 1).
    lip
        Per-length lip properties (:class:`wiperrs.Lip`): the lip tip tied to the body, or
        with ``body=None`` the paper's chain node.
    friction
        Friction law (:class:`wiperrs.Stribeck`, :class:`wiperrs.Coulomb` or
        :class:`wiperrs.ExponentialStribeck`).
    omega
        Wiping angular speed (rad/s, within +-50: :data:`wiperrs.dynamics.simulate.MAX_OMEGA`),
        a step at ``t = 0``.
    t_end
        Simulated time (s, > 0, at least one sample interval).
    dt
        RK4 time step (s, > 0, <= ``t_end``).
    sample_rate
        Output samples per second (> 0); ``1 / dt`` must be a whole multiple of it.
    body
        The body that carries the lip (:class:`wiperrs.Body`), held by the arm over the
        blade's connector centred on the attachment; ``None``: the paper's chain (a fixed
        body).
    """

    blade: Blade
    screen: Screen
    load: float
    attachment: float
    lip: Lip
    friction: FrictionLaw
    omega: float
    t_end: float
    dt: float
    sample_rate: float
    body: Body | None = None

    #: The component fields, each a table of a design file.
    COMPONENTS: ClassVar[tuple[str, ...]] = ("blade", "screen", "lip", "body", "friction")

    def __post_init__(self) -> None:
        for name, cls in (("blade", Blade), ("screen", Screen), ("lip", Lip)):
            if not isinstance(getattr(self, name), cls):
                raise InputError(f"{name} must be a wiperrs.{cls.__name__}, got "
                                 f"{type(getattr(self, name)).__name__}")
        if self.body is not None and not isinstance(self.body, Body):
            raise InputError(f"body must be a wiperrs.Body or None, got "
                             f"{type(self.body).__name__}")
        check_law(self.friction)
        for name, value in check_run({k: getattr(self, k) for k in RUN_KEYS}).items():
            object.__setattr__(self, name, value)
        self.screen.resolve(self.blade.n_nodes)
        if self.body is not None:
            self.support()

    def support(self) -> tuple[float, float]:
        """Where the arm holds the body: the connector's extent ``(s_start, s_end)`` (m from
        the heel), centred on the attachment (:func:`wiperrs.dynamics.body.support_extent`)."""
        return support_extent(self.blade, self.attachment)

    # --- construction -------------------------------------------------------------------

    def __repr__(self) -> str:
        return (f"Design(\n  blade={self.blade!r},\n  screen={self.screen!r},\n  lip={self.lip!r},"
                f"\n  body={self.body!r},"
                f"\n  friction={self.friction!r},\n  load={self.load:g} N, attachment="
                f"{self.attachment:g}, omega={self.omega:.4g} rad/s, t_end={self.t_end:g} s, "
                f"dt={self.dt:g} s, sample_rate={self.sample_rate:g} Hz)")

    @classmethod
    def reference(cls) -> Design:
        """The nominal named case on the reference blade, in motion: its body carries the lip
        tip (:meth:`wiperrs.Body.reference`, :meth:`wiperrs.Lip.reference`).

        :meth:`wiperrs.Blade.reference` on a screen of curvature
        :data:`wiperrs.cases.NOMINAL_CURVATURE` (0.1 1/m), 10 N at the centre (attachment
        0.5), :meth:`wiperrs.Stribeck.reference`, a step to the mean wiping speed of a 45
        cycles/min wipe over 90 degrees (2.36 rad/s), 1 s simulated with RK4 steps of 5e-6 s
        (the light lip tip's limit), sampled at 5000 Hz. Every value and its source is in
        :mod:`wiperrs.reference`. The paper's single-layer chain is :meth:`paper_chain`.

        Examples
        --------
        >>> import wiperrs
        >>> design = wiperrs.Design.reference()
        >>> design.blade.n_nodes, design.body is not None
        (308, True)
        >>> design.replace("load", 20.0).load
        20.0
        >>> design.replace("screen.curvature", 0.4).screen.curvature
        0.4
        """
        return cls(
            blade=Blade.reference(),
            screen=Screen.arc(cases.NOMINAL_CURVATURE),
            lip=Lip.reference(),
            body=Body.reference(),
            friction=Stribeck.reference(),
            **_REFERENCE_RUN,
        )

    @classmethod
    def paper_chain(cls) -> Design:
        """The nominal case as the paper models it: a single-layer chain of lip nodes on a
        fixed body (``body = None``), each node the blade body per metre on the lip spring
        (:meth:`wiperrs.Lip.paper_chain`), RK4 steps of 1e-4 s sampled at 2000 Hz; blade,
        screen, load, friction and speed as :meth:`reference`.

        Use it to reproduce the paper's model (its single node, its chain); use
        :meth:`reference` for what a blade does (which part moves, at which frequency).

        Examples
        --------
        >>> import wiperrs
        >>> chain = wiperrs.Design.paper_chain()
        >>> chain.body is None, chain.lip.mass, chain.dt
        (True, 0.15, 0.0001)
        """
        return cls(
            blade=Blade.reference(),
            screen=Screen.arc(cases.NOMINAL_CURVATURE),
            lip=Lip.paper_chain(),
            body=None,
            friction=Stribeck.reference(),
            **_PAPER_CHAIN_RUN,
        )

    @classmethod
    def from_dict(cls, doc: Mapping[str, Any], *, base: Design | None = None,
                  source: str = "") -> Design:
        """A design from nested tables as in a design file (see the module docstring).

        Parameters
        ----------
        doc
            ``{"blade": {...}, "screen": {...}, "lip": {...}, "body": {...},
            "friction": {...}, "run": {...}}``; missing tables and keys keep the values of
            ``base``.
        base
            The design supplying missing values: by default :meth:`reference` for a document
            with a ``body`` table, :meth:`paper_chain` for one without.
        source
            A name for messages (a file path).

        Raises
        ------
        InputError
            An unknown table or key (the message names it and lists the allowed ones), or a
            value its class refuses (the message names the table and the key).
        """
        prefix = f"{source}: " if source else ""
        if not isinstance(doc, Mapping):
            raise InputError(f"{prefix}a design must be a table of tables, got "
                             f"{type(doc).__name__}")
        unknown = [k for k in doc if k not in TABLES]
        if unknown:
            raise InputError(f"{prefix}unknown table [{unknown[0]}]: allowed "
                             f"{', '.join(f'[{t}]' for t in TABLES)}")
        for table, content in doc.items():
            if not isinstance(content, Mapping):
                raise InputError(f"{prefix}{table} must be a table ([{table}]), got "
                                 f"{type(content).__name__}")
        if base is None:
            base = cls.reference() if "body" in doc else cls.paper_chain()
        here = base.to_dict()

        def check_keys(table: str, allowed: list[str], extra: str = "") -> None:
            for key in doc.get(table, {}):
                if key not in allowed:
                    raise InputError(f"{prefix}[{table}] unknown key {key!r}: allowed "
                                     f"{', '.join(allowed)}{extra}")

        def build(table: str, make: Any, values: Mapping[str, Any]) -> Any:
            try:
                return make(values)
            except InputError as exc:
                raise InputError(f"{prefix}[{table}] {exc}") from None
            except TypeError as exc:  # a missing required field
                raise InputError(f"{prefix}[{table}] {exc}") from None

        # blade
        blade_keys = _field_names(Blade)
        check_keys("blade", blade_keys)
        blade_in = dict(doc.get("blade", {}))
        _check_types(f"{prefix}[blade] ", blade_in, ("precurvature",))
        blade_doc = {**here["blade"], **blade_in}

        def make_blade(values: Mapping[str, Any]) -> Blade:
            pre = values["precurvature"]
            if isinstance(pre, str):
                if pre != DESIGNED:
                    raise InputError(f"precurvature = {pre!r} is invalid: allowed "
                                     f"{DESIGNED!r}, a number or one number per node")
                # The blade's other fields first (the rule needs them valid), then the rule.
                probe = Blade(**{**values, "precurvature": 0.0})
                pre = _designed_precurvature({f: getattr(probe, f) for f in _field_names(Blade)})
                if pre is None:
                    raise InputError(f"precurvature = {DESIGNED!r} needs a scalar ei (the "
                                     "rule is written for one backbone EI); with ei given "
                                     "per element give the precurvature per node")
            return Blade(**{**values, "precurvature": pre})

        blade = build("blade", make_blade, blade_doc)

        # screen: curvature or heights, one replacing the other
        check_keys("screen", list(_SCREEN_KEYS))
        screen_in = dict(doc.get("screen", {}))
        _check_types(f"{prefix}[screen] ", screen_in, ())
        screen_doc = screen_in if screen_in else here["screen"]
        screen = build("screen", lambda vals: Screen(**vals), screen_doc)

        # lip
        check_keys("lip", _field_names(Lip))
        lip_in = dict(doc.get("lip", {}))
        _check_types(f"{prefix}[lip] ", lip_in, ())
        lip = build("lip", lambda vals: Lip(**vals), {**here["lip"], **lip_in})

        # body: present in the document or the base, else none (the paper's chain)
        check_keys("body", _field_names(Body))
        body_in = dict(doc.get("body", {}))
        _check_types(f"{prefix}[body] ", body_in, ())
        body_base = here.get("body", dict(_plain_fields(Body.reference())))
        body = (build("body", lambda vals: Body(**vals), {**body_base, **body_in})
                if "body" in doc or "body" in here else None)

        # friction: the law's own coefficients
        law_cls, friction_doc = _friction_doc(doc.get("friction", {}), here["friction"], prefix)
        friction = build("friction", lambda vals: law_cls(**vals), friction_doc)

        # run
        check_keys("run", list(RUN_KEYS))
        run_in = dict(doc.get("run", {}))
        _check_types(f"{prefix}[run] ", run_in, ())
        try:
            run_doc = check_run({**here["run"], **run_in})
        except InputError as exc:  # named by its table, as the type checks above name it
            raise InputError(f"{prefix}[run] {exc}") from None
        try:
            return cls(blade=blade, screen=screen, lip=lip, body=body, friction=friction,
                       **run_doc)
        except InputError as exc:
            raise InputError(f"{prefix}{exc}") from None

    @classmethod
    def from_toml(cls, path: str | Path, *, base: Design | None = None) -> Design:
        """Read a design file (see the module docstring; missing values from ``base``, the
        reference design by default).

        Raises
        ------
        InputError
            ``path`` is not a path; the file cannot be read, is larger than
            :data:`wiperrs._common.toml.MAX_BYTES` (64 MiB) or is not valid TOML (the message
            has the line and column), or :meth:`from_dict` refuses its content; messages start
            with the path.

        Warns
        -----
        ValidityWarning
            A value outside the range :data:`wiperrs.reference.TABLE` states
            (:func:`wiperrs.validity.design_warnings`): physical, but not what the study
            checked.
        """
        p = path_argument("path", path)
        doc = _toml.read(p)
        design = cls.from_dict(doc, base=base, source=str(p))
        # Typed values beyond the ranges the study checked (an omega in degrees per second
        # that is still a physical speed): a ValidityWarning naming each.
        validity.warn(validity.design_warnings(design), str(p))
        return design

    # --- output -------------------------------------------------------------------------

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """The design as nested tables of plain values (what :meth:`to_toml` writes and
        :meth:`from_dict` reads back to an equal design)."""
        b = self.blade
        blade: dict[str, Any] = {}
        for name in _field_names(Blade):
            blade[name] = _plain(getattr(b, name))
        pre = b.precurvature_array()
        designed = _designed_precurvature(blade)
        if designed is not None and np.array_equal(pre, designed):
            blade["precurvature"] = DESIGNED
        elif np.all(pre == pre[0]):
            blade["precurvature"] = float(pre[0])
        screen: dict[str, Any] = {
            self.screen.kind: _plain(getattr(self.screen, self.screen.kind))}
        lip = {name: _plain(getattr(self.lip, name)) for name in _field_names(Lip)}
        friction: dict[str, Any] = {"law": law_name(self.friction)}
        friction.update({name: _plain(getattr(self.friction, name))
                         for name in _field_names(type(self.friction))})
        run = {name: float(getattr(self, name)) for name in RUN_KEYS}
        out = {"blade": blade, "screen": screen, "lip": lip, "friction": friction, "run": run}
        if self.body is not None:
            out = {"blade": blade, "screen": screen, "lip": lip,
                   "body": dict(_plain_fields(self.body)), "friction": friction, "run": run}
        return out

    def to_toml_string(self, *, comments: bool = True, header: str | None = None) -> str:
        """The design file text (commented with each key's meaning and unit by default)."""
        top = ("wiperrs design: one study point (SI units). Missing keys keep the reference\n"
               "design's values; `wiperrs contact|simulate|spectrum FILE` runs it.")
        return _toml.dumps(self.to_dict(), header=top if header is None else header,
                           comments=KEY_DOCS if comments else None)

    def to_toml(self, path: str | Path, *, comments: bool = True) -> Path:
        """Write the design file (see :meth:`to_toml_string`); returns the path. ``path`` must
        be a ``str`` or an ``os.PathLike`` (an integer would be taken as a file descriptor)."""
        p = path_argument("path", path)
        try:
            p.write_text(self.to_toml_string(comments=comments), encoding="utf-8")
        except OSError as exc:
            raise InputError(f"{p}: cannot be written ({exc.strerror or exc})") from None
        return p

    # --- overrides ----------------------------------------------------------------------

    def parameter_names(self) -> list[str]:
        """The dotted names :meth:`replace` accepts for this design (its friction law's
        coefficients among them); ``"run.load"`` is accepted for ``"load"`` and so on."""
        return _names(type(self.friction))

    def replace(self, name: str, value: Any) -> Design:
        """A copy with one parameter changed, by dotted name, validated.

        ``design.replace("screen.curvature", 0.4)``, ``replace("load", 20.0)`` (or
        ``"run.load"``), ``replace("blade.n_nodes", 101)`` (a ``"design"`` pre-curvature is
        designed again for the new node count), ``replace("friction.g1", 0.3)``; whole
        components too: ``replace("lip", Lip(...))``. Setting ``screen.curvature`` drops
        ``screen.heights`` and the reverse; setting ``friction.law`` to another law drops the
        old law's coefficients (give the new ones in the same :meth:`with_overrides` call, or
        replace ``"friction"`` with a law object).

        Raises
        ------
        InputError
            An unknown name (the message lists the valid ones) or a refused value.
        """
        return self.with_overrides({name: value})

    def with_overrides(self, overrides: Mapping[str, Any]) -> Design:
        """A copy with several parameters changed by dotted name (see :meth:`replace`),
        validated together (so ``{"friction.law": "coulomb", "friction.mu_c": 0.2}`` works).

        Whole components (``"blade"``, ``"screen"``, ``"lip"``, ``"friction"`` with an
        object) are set first, then ``friction.law``, then the other names in order.
        """
        if not isinstance(overrides, Mapping):
            raise InputError(f"overrides must be a mapping of name to value, got "
                             f"{type(overrides).__name__}")
        components: dict[str, Any] = {}
        dotted: list[tuple[str, str, str, Any]] = []
        for name, value in overrides.items():
            if not isinstance(name, str):
                raise InputError(f"a parameter name must be a str, got {type(name).__name__}")
            key = name[4:] if name.startswith("run.") else name
            if key in self.COMPONENTS:
                components[key] = value
            elif key in RUN_KEYS:
                dotted.append((name, "run", key, value))
            else:
                table, _, field = key.partition(".")
                dotted.append((name, table, field, value))
        out = dataclasses.replace(self, **components) if components else self
        if not dotted:
            return out
        doc = out.to_dict()
        dotted.sort(key=lambda item: (item[1], item[2]) != ("friction", "law"))
        for name, table, field, value in dotted:
            if table == "friction" and field == "law":
                doc["friction"] = {"law": value}
                continue
            if table == "run":
                doc["run"][field] = value
                continue
            valid = out._names_for(doc)
            if table == "body" and "body" not in doc and f"body.{field}" in valid:
                raise InputError(f"{name} cannot be set: this design has no body (the paper's "
                                 "chain); give it one first, e.g. replace('body', "
                                 "wiperrs.Body.reference()) with a lip tip (Lip.reference())")
            if f"{table}.{field}" not in valid:
                raise unknown_parameter(name, valid)
            if table == "screen":
                doc["screen"] = {field: value}
            else:
                doc[table][field] = value
        return Design.from_dict(doc, base=out)

    def _names_for(self, doc: Mapping[str, Mapping[str, Any]]) -> list[str]:
        law = doc["friction"].get("law")
        if isinstance(law, str) and ALIASES.get(law, law) in LAWS:
            return _names(LAWS[ALIASES.get(law, law)])
        return _names(type(self.friction))


def unknown_parameter(name: Any, valid: list[str]) -> InputError:
    """The error for a dotted name that is not a design parameter, listing the valid names as
    a user types them (``run.load``, as in ``--set run.load=20``; the bare ``load`` works
    too)."""
    typed = [f"run.{n}" if n in RUN_KEYS else n for n in valid]
    return InputError(f"unknown design parameter {name!r}: valid names are "
                      f"{', '.join(dict.fromkeys(typed))} (the run.* names may also be given "
                      "without 'run.')")


def _names(law: type) -> list[str]:
    names = [f"blade.{n}" for n in _field_names(Blade)]
    names += [f"screen.{n}" for n in _SCREEN_KEYS]
    names += [f"lip.{n}" for n in _field_names(Lip)]
    names += [f"body.{n}" for n in _field_names(Body)]
    names += ["friction.law"] + [f"friction.{n}" for n in _field_names(law)]
    return names + list(RUN_KEYS)


@dataclass(frozen=True, eq=False)
class RunResult:
    """The contact and the simulation of one design (see :func:`run`).

    Attributes
    ----------
    design
        The design run.
    contact
        Its static contact (:func:`wiperrs.solve_contact`).
    simulation
        The lip simulation driven by the contact forces (:func:`wiperrs.simulate`).
    """

    design: Design
    contact: Contact
    simulation: Simulation

    def summary(self) -> dict[str, Any]:
        """A few numbers describing the run (plain floats, JSON-ready)."""
        return {**contact_summary(self.contact), **simulation_summary(self.simulation)}

    def __repr__(self) -> str:
        d = self.design
        header = (f"<wiperrs.RunResult: load {present.num(d.load)} N at attachment "
                  f"{present.num(d.attachment)}, screen {present.screen_text(d.screen)}, omega "
                  f"{present.num(d.omega)} rad/s, {present.num(d.t_end)} s>")
        return "\n".join([header, "contact:", present.indent(repr(self.contact)),
                          "simulation:", present.indent(repr(self.simulation))])


def run(design: Design, *, method: Method = "rk4", record: Any = None,
        energy: bool = False, body: Body | DesignBody | None = OWN_BODY) -> RunResult:
    """Solve a design's contact, then simulate its lip driven by those contact forces.

    Parameters
    ----------
    design
        The study point.
    method, record, energy
        Passed to :func:`wiperrs.simulate` (integrator, nodes kept, energy balance).

    body
        The blade's body in place of the design's own (``None``: the paper's chain on a
        fixed base); left out, the design's (:func:`wiperrs.dynamics.body.with_body`).

    Returns
    -------
    RunResult

    Examples
    --------
    >>> import wiperrs
    >>> with wiperrs.validity.silenced():   # no ValidityWarning; the result keeps its notes
    ...     result = wiperrs.run(wiperrs.Design.reference().replace("t_end", 0.05))
    >>> result.simulation.warnings[0].startswith("slip reverses")   # the heel sticks
    True
    >>> round(float(result.contact.force.sum()), 9)    # the arm load (N)
    10.0
    >>> float(result.simulation.t[-1]), result.simulation.x.shape[1]
    (0.05, 308)
    """
    design = with_body(design, body)
    if not isinstance(design, Design):
        raise InputError(f"design must be a wiperrs.Design, got {type(design).__name__}")
    contact = solve_contact(design.blade, design.screen, design.load, design.attachment)
    simulation = simulate(
        contact.force, design.blade.radius, design.omega, design.t_end, lip=design.lip,
        friction=design.friction, dt=design.dt, sample_rate=design.sample_rate,
        method=method, record=record, energy=energy, body=design.body,
        support=None if design.body is None else design.support(),
    )
    return RunResult(design=design, contact=contact, simulation=simulation)


def contact_summary(contact: Contact) -> dict[str, Any]:
    """Plain numbers of a contact solve (used by :meth:`RunResult.summary` and the CLI):
    heel/centre/tip pressure at the point (N/m) and force over the stated end fraction of the
    length (N, ``end_fraction``); ``pressure_uniformity`` is :func:`wiperrs.analysis.uniformity`
    of the lip pressure (1 - its coefficient of variation)."""
    from . import analysis

    force = contact.force
    out: dict[str, Any] = {
        "load_N": float(contact.load),
        "attachment": float(contact.attachment),
        "force_sum_N": float(force.sum()),
        "heel_pressure_N_per_m": contact.heel_pressure,
        "centre_pressure_N_per_m": contact.centre_pressure,
        "tip_pressure_N_per_m": contact.tip_pressure,
        "max_pressure_N_per_m": float(contact.pressure.max()),
        "end_fraction": END_FRACTION,
        "heel_force_N": contact.heel_force,
        "centre_force_N": contact.centre_force,
        "tip_force_N": contact.tip_force,
        "contact_fraction": contact.contact_fraction,
        "iterations": int(contact.iterations),
    }
    out["pressure_uniformity"] = (analysis.uniformity(contact.pressure) if force.mean() > 0
                                  else math.nan)
    return out


def simulation_summary(sim: Simulation) -> dict[str, Any]:
    """Plain numbers of a lip simulation: size, whole-blade dominant frequency, heel and tip
    amplitudes (used by :meth:`RunResult.summary` and the CLI)."""
    from . import analysis

    out: dict[str, Any] = {
        "samples": int(sim.t.shape[0]),
        "recorded_nodes": int(sim.nodes.shape[0]),
        "sample_rate_Hz": float(sim.sample_rate),
        "t_end_s": float(sim.t[-1]),
        "steps": int(sim.steps),
    }
    if sim.t.shape[0] >= 4 and sim.nodes.shape[0] > 0:
        spec = analysis.spectrum(sim.x, sample_rate=sim.sample_rate)
        out["dominant_frequency_Hz"] = spec.dominant_frequency
        out["spectral_resolution_Hz"] = spec.resolution
        for label, col in (("first", 0), ("last", -1)):
            node = int(sim.nodes[col])
            x = sim.x[:, col]
            out[f"{label}_node"] = node
            out[f"{label}_node_peak_to_peak_m"] = float(x.max() - x.min())
            out[f"{label}_node_rms_m"] = analysis.rms(sim.t, x)
    return out
