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
) -> tuple[
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.bool_],
    NDArray[np.uint64],
]: ...
def friction_mu(
    *, kind: str, params: NDArray[np.float64], v: NDArray[np.float64]
) -> NDArray[np.float64]: ...
def friction_slope_bounds(*, kind: str, params: NDArray[np.float64]) -> tuple[float, float]: ...
def stability_limit(
    *,
    mass: float,
    stiffness: float,
    damping: float,
    coupling_stiffness: float,
    coupling_damping: float,
    node_length: float,
    n_nodes: int,
    friction_kind: str,
    friction_params: NDArray[np.float64],
    max_force: float,
) -> tuple[float, float, float, float]: ...
def simulate(
    *,
    mass: float,
    stiffness: float,
    damping: float,
    coupling_stiffness: float,
    coupling_damping: float,
    node_length: float,
    friction_kind: str,
    friction_params: NDArray[np.float64],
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
    rtol: float,
    atol: float,
    energy: bool,
) -> tuple[
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]] | None,
    int,
    int,
    str,
]: ...
def wipe_advance(
    *,
    mass: float,
    stiffness: float,
    damping: float,
    coupling_stiffness: float,
    coupling_damping: float,
    node_length: float,
    friction_kind: str,
    friction_params: NDArray[np.float64],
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
    step: int,
    x: NDArray[np.float64],
    v: NDArray[np.float64],
    samples: int,
) -> tuple[
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    NDArray[np.float64],
    int,
    str,
]: ...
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
    n_threads: int | None = None,
) -> list[
    tuple[
        tuple[str, str] | None,
        NDArray[np.float64] | None,
        NDArray[np.float64] | None,
        NDArray[np.float64] | None,
    ]
]: ...
