"""The stability of steady sliding for one design, or for any force distribution."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .. import _core
from .._common.checks import array1, integer_at_least, positive
from .._common.types import FloatArray
from ..dynamics.body import OWN_BODY, Body, DesignBody, check_body, check_support, with_body
from ..dynamics.friction import check_law
from ..dynamics.lip import Lip
from ..dynamics.simulate import check_omega, mismatch
from ..errors import InputError
from .stability import Stability, from_core

if TYPE_CHECKING:
    from ..contact.solve import Contact
    from ..design import Design
    from ..dynamics.friction import FrictionLaw


def _modes(modes: Any, n_nodes: int) -> int | None:
    """``None`` (all) or a count of rightmost modes: at most every eigenvalue of both layers
    of ``n_nodes`` nodes with every body mode kept, each pair counted once (``4 n``)."""
    return None if modes is None else integer_at_least("modes", modes, 1, 4 * n_nodes)


def _forces(normal_force: ArrayLike, radius: ArrayLike) -> tuple[FloatArray, FloatArray]:
    r = array1("radius", radius)
    if r.size < 1:
        raise InputError("radius must hold at least one node")
    if np.any(r < 0.0):
        raise InputError(f"radius[{int(np.argmax(r < 0.0))}] is invalid: allowed >= 0 m")
    n = array1("normal_force", normal_force)
    if n.size != r.size:
        raise InputError(mismatch(n.size, r.size))
    if np.any(n < 0.0):
        raise InputError(f"normal_force[{int(np.argmax(n < 0.0))}] is invalid: allowed >= 0 N")
    return n, r


def _node_length(node_length: float | None, r: FloatArray) -> float:
    if node_length is not None:
        return positive("node_length", node_length)
    if r.size < 2:
        raise InputError("node_length is required for a single node (m, > 0)")
    return float((r[-1] - r[0]) / (r.size - 1))


def body_args(body: object, support: object, n: int,
              ds: float) -> tuple[Body | None, tuple[float, float] | None]:
    """The body and its support, checked: a support is required with a body (where forces
    rather than a design are given) and refused without one."""
    b = check_body(body)
    if b is None:
        if support is not None:
            raise InputError("support is only for an analysis with a body (body = None)")
        return None, None
    if support is None:
        raise InputError("support = None is invalid with a body: give where the arm holds it, "
                         "(s_start, s_end) in m along the blade from the heel (for a design: "
                         "design.support())")
    return b, check_support(support, max(ds * (n - 1), ds))


def analyse_forces(normal_force: ArrayLike, radius: ArrayLike, omega: float, *, lip: Lip,
                   friction: FrictionLaw, node_length: float | None = None,
                   modes: int | None = None, body: Body | None = None,
                   support: tuple[float, float] | None = None) -> Stability:
    """The stability of steady sliding for any normal-force distribution.

    Parameters
    ----------
    normal_force
        Normal force on each node (N, >= 0).
    radius
        Distance of each node from the wiper spindle (m, >= 0): node ``i`` slides at
        ``omega * radius[i]``.
    omega
        Wiper angular velocity (rad/s, within +-50:
        :data:`wiperrs.dynamics.simulate.MAX_OMEGA`); the analysis depends on ``|omega|`` only.
    lip, friction
        The lip and the friction law (which must be one of the package's laws: their exact
        slope is what the analysis linearises with).
    node_length
        Blade length per node (m); required for one node, else the spacing of ``radius``.
    modes
        ``None``: every eigenvalue; ``k``: the ``k`` rightmost only (the fast path).
    body, support
        A :class:`~wiperrs.Body` carrying the lip (``None``: the paper's chain) and where the
        arm holds it, ``(s_start, s_end)`` in m along the blade from the heel (required with
        a body). With a body the analysis is of the two-layer blade as the integrators run
        it: ``lip`` is the lip tip on its hinge (:meth:`wiperrs.Lip.reference`), the body in
        its undamped modes below ``body.mode_cutoff`` (``math.inf``: every mode of the
        nodal body). The eigenvalues are those of both layers (one per lip node and kept
        mode and pair, each pair counted once), the mode shapes the lip's part,
        ``body_shape`` the body's nodal part, ``node_damping`` the lip's tie damping with
        friction. The rightmost modes come from shift-invert Arnoldi where an
        argument-principle count certifies them (``certified``), else from the dense solve
        of the whole spectrum (``solver == "dense"``). With the reference's 5 kHz cutoff
        (12 kept modes at 308 nodes) the count certifies a stable blade's and a moderately
        unstable one's rightmost modes in about 0.3 s; deep on the falling branch the
        lip's band is too ill-conditioned to count and the dense solve (order 640, about
        0.7 s) runs. With every mode kept the dense solve is of order 1232 (about 2.5 s).
        Refused beyond 320 nodes with every mode kept, or 640 nodes plus kept modes.

    Examples
    --------
    >>> import numpy as np, wiperrs
    >>> lip, law = wiperrs.Lip.paper_chain(), wiperrs.Stribeck.reference()
    >>> one = wiperrs.chatter.analyse_forces([0.03], [0.12], 1.0, lip=lip, friction=law,
    ...                                      node_length=0.65 / 307)
    >>> one.growth_rate.size, one.unstable
    (1, True)
    """
    if not isinstance(lip, Lip):
        raise InputError(f"lip must be a wiperrs.Lip, got {type(lip).__name__}")
    law = check_law(friction)
    n, r = _forces(normal_force, radius)
    w = check_omega("omega", omega)
    ds = _node_length(node_length, r)
    k = _modes(modes, r.size)
    b, extent = body_args(body, support, r.size, ds)
    out = _core.sliding_stability(lip=lip._spec(), friction=law._spec(), node_length=ds,
                                  radius=r, omega=w, normal_force=n, modes=k, shapes=True,
                                  body=None if b is None else b._spec(), support=extent)
    return from_core(out, omega=w, complete=k is None)


def analyse(design: Design, *, contact: Contact | None = None, omega: float | None = None,
            modes: int | None = None,
            body: Body | DesignBody | None = OWN_BODY) -> Stability:
    """The stability of steady sliding of a design's blade on its contact distribution: the
    paper's chain, or with :attr:`wiperrs.Design.body` the two-layer blade held over
    :meth:`wiperrs.Design.support`.

    Parameters
    ----------
    design
        The design (blade, screen, load, lip, body, friction, omega).
    contact
        Its contact solution (solved here if not given).
    omega
        Wiper angular velocity (rad/s); the design's by default.
    modes
        ``None``: every eigenvalue; ``k``: the ``k`` rightmost only.
    body
        The blade's body in place of the design's own (``None``: the paper's chain on a
        fixed base); left out, the design's (:func:`wiperrs.dynamics.body.with_body`).

    Examples
    --------
    >>> import wiperrs
    >>> st = wiperrs.chatter.analyse(wiperrs.Design.paper_chain(), modes=6)
    >>> st.growth_rate.size, st.unstable     # stable at the mean wiping speed
    (6, False)
    """
    design = with_body(design, body)
    from ..contact.solve import Contact, solve_contact
    from ..design import Design

    if not isinstance(design, Design):
        raise InputError(f"design must be a wiperrs.Design, got {type(design).__name__}")
    if contact is not None and not isinstance(contact, Contact):
        raise InputError("contact must be a wiperrs.Contact (from wiperrs.solve_contact) or "
                         f"None, got {type(contact).__name__}")
    c = contact if contact is not None else solve_contact(design.blade, design.screen,
                                                          design.load, design.attachment)
    if c.force.size != design.blade.n_nodes:
        raise InputError(f"contact has {c.force.size} nodes, the design's blade "
                         f"{design.blade.n_nodes}")
    w = design.omega if omega is None else omega
    body = design.body
    return analyse_forces(c.force, design.blade.radius, w, lip=design.lip,
                          friction=design.friction, node_length=design.blade.ds, modes=modes,
                          body=body, support=None if body is None else design.support())
