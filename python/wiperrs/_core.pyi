# Types of the compiled extension wiperrs._core (checked against it by mypy.stubtest in CI).
from typing import final

import numpy as np
from numpy.typing import NDArray

__version__: str

@final
class ContactSolver:
    def __new__(
        cls,
        *,
        length: float,
        n_nodes: int,
        ei: float,
        connector_length: float,
        connector_stiffness_factor: float,
        foundation_stiffness: float,
        attachment: float,
        ei_profile: NDArray[np.float64] | None = None,
    ) -> ContactSolver: ...
    def solve(
        self,
        *,
        precurvature: NDArray[np.float64],
        screen_kind: str,
        screen: NDArray[np.float64],
        load: float,
    ) -> tuple[
        NDArray[np.float64],
        NDArray[np.float64],
        NDArray[np.float64],
        NDArray[np.float64],
        NDArray[np.bool_],
        int,
    ]: ...
    def gradient(
        self,
        dj_dforce: NDArray[np.float64],
        dj_dcompression: NDArray[np.float64] | None = None,
    ) -> dict[str, NDArray[np.float64] | float]:
        """dJ/d(design) of an objective of the last solve's nodal forces (and signed lip
        compressions), given dJ/dN (and dJ/dd) per node: precurvature, screen, initial_gap
        (per node), ei (per element), attachment, load."""
    def compression_jacobian(self) -> dict[str, NDArray[np.float64]]:
        """d(compression_i)/d(design) of the last solve, one row per node: precurvature
        (nodes x nodes), ei (nodes x elements), attachment and load (per node)."""

def solve_contact_many(
    *,
    length: float,
    ei: float,
    connector_length: float,
    connector_stiffness_factor: float,
    foundation_stiffness: float,
    precurvature: NDArray[np.float64],
    screen_kind: str,
    screens: NDArray[np.float64],
    load: float,
    attachment: float,
    n_threads: int | None = None,
    ei_profile: NDArray[np.float64] | None = None,
) -> tuple[
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.bool_],
    NDArray[np.uint64],
]: ...
def stability_limit(
    *,
    lip: LipSpec,
    friction: FrictionSpec,
    node_length: float,
    n_nodes: int,
    max_force: NDArray[np.float64],
    body: BodySpec | None = None,
    support: tuple[float, float] | None = None,
) -> tuple[float, float, float, float]:
    """The estimated RK4 stability limit: (dt_max, omega_max, rate, zeta_max); with a body,
    of the two-layer blade held over `support`. `max_force`: each node's largest normal
    force (N), as `simulate` bounds it."""

def body_modes(
    *,
    body: BodySpec,
    support: tuple[float, float],
    lip_mass: float,
    n_nodes: int,
    node_length: float,
    count: int | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The undamped modes of a body held over `support` with a lip of `lip_mass` kg/m riding
    on it: (frequencies (Hz), mass-normalised shapes [modes, nodes]), the lowest `count`
    (None: all)."""

@final
class SimulationOutput:
    """The samples of one run, in the arrays the core wrote them into (no copy)."""

    @property
    def t(self) -> NDArray[np.float64]:
        """Sample times (s), shape (samples,)."""
    @property
    def x(self) -> NDArray[np.float64] | None:
        """Displacements (m), shape (samples, recorded nodes); None when not recorded."""
    @property
    def v(self) -> NDArray[np.float64] | None:
        """Velocities (m/s), same shape; None when not recorded."""
    @property
    def energy(
        self,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]] | None:
        """(friction_work, dissipated, stored) per sample (J), or None."""
    @property
    def record(self) -> list[int]:
        """The recorded node indices."""
    @property
    def steps(self) -> int:
        """Accepted steps."""
    @property
    def rejected(self) -> int:
        """Rejected steps (dopri5)."""
    @property
    def isa(self) -> str:
        """The instruction set the kernels ran on."""
    @property
    def body_x(self) -> NDArray[np.float64] | None:
        """Body displacements (m), shape (samples, recorded nodes); None without a body."""
    @property
    def body_v(self) -> NDArray[np.float64] | None:
        """Body velocities (m/s), same shape; None without a body."""
    @property
    def body_modes(self) -> int:
        """Body modes the run kept (0 without a body)."""

def simulate(
    *,
    lip: LipSpec,
    friction: FrictionSpec,
    node_length: float,
    radius: NDArray[np.float64],
    forces: NDArray[np.float64],
    force_times: NDArray[np.float64] | None,
    omega_kind: str,
    omega_values: NDArray[np.float64],
    omega_times: NDArray[np.float64] | None,
    omega_spacing: float | None,
    x0: NDArray[np.float64],
    v0: NDArray[np.float64],
    method: str,
    t_end: float,
    dt: float,
    sample_rate: float,
    record: list[int] | None,
    record_x: bool,
    record_v: bool,
    rtol: float,
    atol: float,
    energy: bool,
    max_steps: int,
    body: BodySpec | None = None,
    support: tuple[float, float] | None = None,
    body_x0: NDArray[np.float64] | None = None,
    body_v0: NDArray[np.float64] | None = None,
) -> SimulationOutput:
    """One simulation of the lip chain, written into fresh NumPy arrays (GIL released,
    Ctrl-C stops it)."""

@final
class LipSpec:
    """The lip's per-length properties as one value (kg/m, N/m^2, N s/m^2, N, N s)."""

    def __new__(
        cls,
        *,
        mass: float,
        stiffness: float,
        damping: float,
        coupling_stiffness: float,
        coupling_damping: float,
    ) -> LipSpec: ...
    @property
    def mass(self) -> float: ...
    @property
    def stiffness(self) -> float: ...
    @property
    def damping(self) -> float: ...
    @property
    def coupling_stiffness(self) -> float: ...
    @property
    def coupling_damping(self) -> float: ...

@final
class BodySpec:
    """The body's properties as one value (kg/m, N m^2, N s/m^2, N/m, N s/m, kg) and the
    highest body mode the integrators keep (Hz)."""

    def __new__(
        cls,
        *,
        mass: float,
        bending_stiffness: float,
        damping: float,
        support_stiffness: float,
        support_damping: float,
        arm_mass: float,
        mode_cutoff: float,
    ) -> BodySpec: ...
    @property
    def mass(self) -> float: ...
    @property
    def bending_stiffness(self) -> float: ...
    @property
    def damping(self) -> float: ...
    @property
    def support_stiffness(self) -> float: ...
    @property
    def support_damping(self) -> float: ...
    @property
    def arm_mass(self) -> float: ...
    @property
    def mode_cutoff(self) -> float: ...

@final
class FrictionSpec:
    """A friction law by kind ("makkar", "coulomb", "exponential") and parameters, checked
    when built (InputError)."""

    def __new__(cls, *, kind: str, params: list[float]) -> FrictionSpec: ...
    @property
    def kind(self) -> str: ...
    @property
    def params(self) -> list[float]: ...
    def mu(self, v: NDArray[np.float64]) -> NDArray[np.float64]:
        """``mu(v)`` at each slip velocity (m/s)."""
    def slope(self, v: NDArray[np.float64]) -> NDArray[np.float64]:
        """The exact slope ``mu'(v)`` (s/m) at each slip velocity."""
    def slope_bounds(self) -> tuple[float, float]:
        """Rigorous bounds (lo, hi) of ``mu'(v)`` over all v."""
    @property
    def regularised_below(self) -> float:
        """Slip speed (m/s) below which ``mu'`` depends on the regularisation."""

@final
class WipeChunk:
    """One chunk of a wipe run. Each array attribute is a fresh NumPy copy."""

    @property
    def rows(self) -> int:
        """Samples in the chunk (one more in the first chunk: the t = 0 sample)."""
    @property
    def t(self) -> NDArray[np.float64]:
        """Sample times (s), ``k dt`` with ``k`` the step index, shape (rows,)."""
    @property
    def theta(self) -> NDArray[np.float64]:
        """Wipe angle at each sample (rad), shape (rows,)."""
    @property
    def omega(self) -> NDArray[np.float64]:
        """Wipe speed at each sample (rad/s), shape (rows,)."""
    @property
    def x(self) -> NDArray[np.float64]:
        """Displacement of the recorded nodes (m), shape (rows, recorded)."""
    @property
    def v(self) -> NDArray[np.float64]:
        """Velocity of the recorded nodes (m/s), shape (rows, recorded)."""
    @property
    def body_x(self) -> NDArray[np.float64] | None:
        """With a body: its displacement at the recorded nodes (m), shape (rows, recorded);
        None without one."""
    @property
    def body_v(self) -> NDArray[np.float64] | None:
        """With a body: its velocity at the recorded nodes (m/s), likewise."""
    @property
    def step(self) -> int:
        """Steps taken since t = 0 at the chunk's end."""
    @property
    def q_end(self) -> NDArray[np.float64] | None:
        """With a body: its exact modal coordinates at the chunk's end (one per kept mode);
        None without one."""
    @property
    def p_end(self) -> NDArray[np.float64] | None:
        """With a body: its exact modal velocities at the chunk's end."""
    @property
    def x_end(self) -> NDArray[np.float64]:
        """The exact displacement of every node at the chunk's end (m), shape (nodes,)."""
    @property
    def v_end(self) -> NDArray[np.float64]:
        """The exact velocity of every node at the chunk's end (m/s), shape (nodes,)."""

@final
class WipeStepper:
    """A wipe run's validated integrator and exact state, built once per run."""

    def __new__(
        cls,
        *,
        lip: LipSpec,
        friction: FrictionSpec,
        node_length: float,
        radius: NDArray[np.float64],
        motion_kind: str,
        motion_start: float,
        motion_arc: float,
        motion_period: float,
        motion_table: NDArray[np.float64],
        arc_angles: NDArray[np.float64],
        arc_forces: NDArray[np.float64],
        dt: float,
        sample_rate: float,
        record: list[int] | None,
        step: int = 0,
        x: NDArray[np.float64] | None = None,
        v: NDArray[np.float64] | None = None,
        body: BodySpec | None = None,
        support: tuple[float, float] | None = None,
        q: NDArray[np.float64] | None = None,
        p: NDArray[np.float64] | None = None,
    ) -> WipeStepper:
        """With ``body`` (and its ``support``, m from the heel) the lip is the tip on the
        moving body; ``q``, ``p`` restore the body's saved modal state (None: at rest)."""
    def advance(self, samples: int) -> WipeChunk:
        """Advance by ``samples`` output samples (GIL released; Ctrl-C raises
        KeyboardInterrupt mid-chunk and leaves the stepper at the last completed chunk; a
        chunk too large for memory raises InputError before anything is allocated)."""
    def check_chunk(self, samples: int) -> None:
        """Raise InputError (naming the size and how to reduce it) when a chunk of
        ``samples`` would not fit in memory."""
    @property
    def step(self) -> int:
        """Steps taken since t = 0."""
    @property
    def steps_per_sample(self) -> int:
        """RK4 steps per output sample."""
    @property
    def columns(self) -> int:
        """Recorded nodes."""
    @property
    def body_modes(self) -> int:
        """Body modes the run keeps (0 without a body)."""
    @property
    def isa(self) -> str:
        """The instruction set the kernels run on."""

@final
class FinishedStrokes:
    """The strokes one chunk finished."""

    def __len__(self) -> int: ...
    @property
    def index(self) -> NDArray[np.int64]:
        """Stroke numbers (0 = the first, from t = 0)."""
    @property
    def samples(self) -> NDArray[np.int64]:
        """Samples in each stroke."""
    @property
    def direction(self) -> NDArray[np.int64]:
        """+1 on the outward stroke, -1 on the return."""
    @property
    def t_start(self) -> NDArray[np.float64]:
        """Reversal time opening each stroke (s)."""
    @property
    def t_end(self) -> NDArray[np.float64]:
        """Reversal time closing each stroke (s)."""
    @property
    def mean(self) -> NDArray[np.float64]:
        """Mean displacement per stroke and recorded node (m), shape (strokes, recorded)."""
    @property
    def rms(self) -> NDArray[np.float64]:
        """RMS about the stroke mean (m), same shape."""
    @property
    def p2p(self) -> NDArray[np.float64]:
        """Peak-to-peak displacement (m), same shape."""

@final
class WipeReducer:
    """A run's streamed reductions: per-stroke statistics and the running Welch spectrum."""

    def __new__(
        cls,
        *,
        columns: int,
        period: float,
        outer_reversal: float,
        strokes: bool,
        nperseg: int,
        sample_rate: float,
        state: dict[str, NDArray[np.float64]] | None = None,
    ) -> WipeReducer: ...
    def update(self, chunk: WipeChunk) -> FinishedStrokes:
        """Feed a chunk's samples (GIL released); returns the strokes it finished."""
    def state(self) -> dict[str, NDArray[np.float64]]:
        """The exact state as named 1-D float64 arrays (``strokes.*``, ``welch.*``)."""
    def psd(self) -> tuple[NDArray[np.float64], int] | None:
        """The mean PSD per recorded node, shape (recorded, frequencies), and the segment
        count; None without a spectrum."""

def run_designs(
    *,
    blades: NDArray[np.float64],
    precurvature: NDArray[np.float64],
    screen_kinds: list[str],
    screens: NDArray[np.float64],
    loads: NDArray[np.float64],
    attachments: NDArray[np.float64],
    heel_radii: NDArray[np.float64],
    lips: NDArray[np.float64],
    friction_kinds: list[str],
    friction_params: list[list[float]],
    omegas: NDArray[np.float64],
    t_ends: NDArray[np.float64],
    dts: NDArray[np.float64],
    sample_rates: NDArray[np.float64],
    record: list[int],
    metrics: bool = True,
    keep_trajectory: bool = False,
    n_threads: int | None = None,
    ei_profiles: NDArray[np.float64] | None = None,
    bodies: NDArray[np.float64] | None = None,
) -> list[
    tuple[
        tuple[str, str] | None,
        NDArray[np.float64] | None,
        NDArray[np.float64] | None,
        NDArray[np.float64] | None,
        tuple[tuple[float, float, float], tuple[float, float, float], float, float] | None,
    ]
]:
    """Contact then dynamics for each design, in parallel (GIL released, Ctrl-C stops it):
    per design (error, force, t, x, metrics); metrics = (p2p, rms at heel/centre/tip in m,
    dominant frequency in Hz, heel settling time in s). ``bodies`` (designs x 9: mass,
    bending_stiffness, damping, support_stiffness, support_damping, arm_mass, mode_cutoff,
    support start and end in m; a row of NaN: the paper's chain) gives designs a body; x is
    then the lip tip's."""

@final
class StabilityOutput:
    """One analysis of steady sliding, as NumPy arrays (modes by growth rate, descending)."""

    @property
    def growth_rate(self) -> NDArray[np.float64]:
        """Growth rate of each mode (1/s)."""
    @property
    def frequency(self) -> NDArray[np.float64]:
        """Frequency of each mode (Hz; 0 for a real eigenvalue)."""
    @property
    def damping_ratio(self) -> NDArray[np.float64]:
        """Damping ratio of each mode."""
    @property
    def error_bound(self) -> NDArray[np.float64]:
        """Inclusion radius of each eigenvalue (1/s; NaN from the dense solver)."""
    @property
    def shapes(self) -> NDArray[np.complex128] | None:
        """Mode shapes, modes x nodes (largest component 1), or None."""
    @property
    def body_shapes(self) -> NDArray[np.complex128] | None:
        """The two-layer blade's body part of each mode (scaled with the lip's), or None."""
    @property
    def steady_state(self) -> NDArray[np.float64]:
        """Steady-sliding displacement per node (m)."""
    @property
    def friction_slope(self) -> NDArray[np.float64]:
        """mu'(V_i) per node (s/m)."""
    @property
    def node_damping(self) -> NDArray[np.float64]:
        """c + mu'(V_i) N_i per node (N s/m)."""
    @property
    def negative_damping(self) -> NDArray[np.bool_]:
        """Nodes with c + mu' N < 0."""
    @property
    def regularised(self) -> NDArray[np.bool_]:
        """Nodes in the law's regularised regime."""
    @property
    def regularised_below(self) -> float:
        """Slip speed below which the law is regularised (m/s)."""
    @property
    def solver(self) -> str:
        """"aberth", "dense" or "shift-invert"."""
    @property
    def certified(self) -> bool:
        """Whether the reported eigenvalues are certified."""

def sliding_stability(
    *,
    lip: LipSpec,
    friction: FrictionSpec,
    node_length: float,
    radius: NDArray[np.float64],
    omega: float,
    normal_force: NDArray[np.float64],
    modes: int | None = None,
    shapes: bool = True,
    body: BodySpec | None = None,
    support: tuple[float, float] | None = None,
) -> StabilityOutput:
    """The linear stability of steady sliding (GIL released, Ctrl-C stops it); with a body
    and its support, of the two-layer blade."""

def sliding_stability_many(
    *,
    lips: list[LipSpec],
    frictions: list[FrictionSpec],
    node_lengths: NDArray[np.float64],
    radius: NDArray[np.float64],
    omegas: NDArray[np.float64],
    normal_force: NDArray[np.float64],
    modes: int,
    n_threads: int | None = None,
    bodies: list[BodySpec | None] | None = None,
    supports: list[tuple[float, float] | None] | None = None,
) -> list[StabilityOutput | tuple[str, str]]:
    """Many analyses in parallel; each case gives its result or its own error. ``bodies``
    and ``supports`` (1 or one per case, together): each case's body (None: the chain)."""

def sliding_sensitivity(
    *,
    lip: LipSpec,
    friction: FrictionSpec,
    node_length: float,
    radius: NDArray[np.float64],
    omega: float,
    normal_force: NDArray[np.float64],
) -> tuple[
    float, float, NDArray[np.float64], NDArray[np.float64], float, float, float
]:
    """Sensitivities of the rightmost eigenvalue: (growth, frequency, d growth / d N,
    d frequency / d N, d growth / d omega, d frequency / d omega, separation)."""
