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
