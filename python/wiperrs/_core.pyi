# Types of the compiled extension wiperrs._core (checked against it by mypy.stubtest in CI).
import numpy as np
from numpy.typing import NDArray

__version__: str
