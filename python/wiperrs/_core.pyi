# Types of the compiled extension wiperrs._core (checked against it by mypy.stubtest in CI).
import numpy as np
from numpy.typing import NDArray

__version__: str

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

def solve_contact(
    *,
    length: float,
    ei: float,
    connector_length: float,
    connector_stiffness_factor: float,
    foundation_stiffness: float,
    precurvature: NDArray[np.float64],
    screen_kind: str,
    screen: NDArray[np.float64],
    load: float,
    attachment: float,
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
