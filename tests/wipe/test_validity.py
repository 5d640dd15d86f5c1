"""A wipe run's validity warnings (issue 21, item 2): WipeRun carries them, in memory, from a
store, reopened and resumed, equal to the envelope of its own samples, and simulate_wipe
issues them as a ValidityWarning."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from wiperrs import Blade, Surface, ValidityWarning, WipePattern, WipeRun, simulate_wipe, validity

SURFACE = Surface.reference()
PATTERN = WipePattern(math.radians(90.0), 45.0)
OPTS: dict[str, Any] = {"progress": False, "spectrum": False, "velocity": True, "chunk": 0.25}
#: The paper's chain through its first reversal: the heel travels 1.25 mm (the issue's case).
TRAVEL = r"lip travel 1\.25 mm at node 0 exceeds the 1 mm at which a lip flips over"


def _direct(run: WipeRun) -> tuple[str, ...]:
    """The envelope recomputed from the run's own samples, as simulate does it."""
    x, v, omega = np.asarray(run.x), np.asarray(run.v), np.asarray(run.omega)
    r = Blade.reference().radius[run.record]
    slip = omega[:, None] * r[None, :] - v
    # Reversed: against the conveyor, whichever way it runs.
    against = np.where(omega[:, None] < 0.0, -slip, slip)
    return validity.dynamics_warnings(x, against, run.record)


def test_the_reference_wipe_warns_of_its_lip_travel(tmp_path: Path) -> None:
    with pytest.warns(ValidityWarning, match=f"simulate_wipe: {TRAVEL}"):
        run = simulate_wipe(None, SURFACE, PATTERN, 1.5, **OPTS)
    assert run.warnings and "1.25 mm at node 0" in run.warnings[0]
    assert run.warnings == _direct(run)
    assert "validity warning" in repr(run)


def test_stored_reopened_and_resumed_runs_carry_the_whole_run_s_warnings(
        tmp_path: Path) -> None:
    with pytest.warns(ValidityWarning, match=TRAVEL):
        whole = simulate_wipe(None, SURFACE, PATTERN, 1.5, **OPTS)
    path = tmp_path / "r.wipe"
    with pytest.warns(ValidityWarning):
        part = simulate_wipe(None, SURFACE, PATTERN, 0.5, store=path, **OPTS)
    assert part.warnings == _direct(part) != whole.warnings  # half a second's own
    with pytest.warns(ValidityWarning, match=TRAVEL):
        resumed = simulate_wipe(None, SURFACE, PATTERN, 1.5, store=path, resume=True, **OPTS)
    # The resume goes on from the stored envelope: the whole run's, not its last second's.
    assert resumed.warnings == whole.warnings == WipeRun.open(path).warnings


def test_a_run_inside_the_envelope_has_none(recwarn: pytest.WarningsRecorder) -> None:
    run = simulate_wipe(None, SURFACE, PATTERN, 0.6, record=[150], **OPTS)
    assert run.warnings == () == _direct(run)
    assert not [w for w in recwarn if issubclass(w.category, ValidityWarning)]


def test_the_arc_s_contact_warnings_reach_the_run(tmp_path: Path) -> None:
    # A lip 20 times softer under 40 N is crushed at every angle: the contact table says
    # so, and so does every run on it, fresh or reopened.
    blade = Blade.reference().with_(foundation_stiffness=1250.0)
    path = tmp_path / "c.wipe"
    with pytest.warns(ValidityWarning) as caught:  # the contact solve's, then the run's
        run = simulate_wipe(None, SURFACE, PATTERN, 0.05, blade=blade, load=40.0, dt=5e-5,
                            store=path, n_angles=3, **OPTS)
    assert str(caught[-1].message).startswith("simulate_wipe: theta[0] = 0 deg: lip compre")
    crushed = [w for w in run.warnings if "lip is crushed" in w]
    assert len(crushed) == 3 and crushed[0].startswith("theta[0] = 0 deg: ")
    assert WipeRun.open(path).warnings == run.warnings
