"""Thread races on shared objects: many Python threads sharing one blade (and its solver
cache), one friction law, one design, with the interpreter switching threads every
microsecond. Every concurrent result must equal, bit for bit, the serial one; nothing may
raise; the per-blade solver cache must stay within its bound."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from typing import Any

import faultlib as fl
import numpy as np
import pytest

import wiperrs
from wiperrs import Blade, Design, Lip, Screen, Stribeck, simulate, solve_contact
from wiperrs.contact import solve as solve_module

# The races use short, arbitrary runs; what they check is bit-identity, not the lip model.
pytestmark = pytest.mark.filterwarnings("ignore::wiperrs.errors.ValidityWarning")

THREADS = 8


@contextmanager
def switching_every_microsecond() -> Iterator[None]:
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:
        yield
    finally:
        sys.setswitchinterval(old)


def _race(name: str, jobs: list[Callable[[], Any]],
          same: Callable[[Any, Any], bool]) -> None:
    """Run the jobs serially, then all at once on THREADS threads; record and assert that
    every concurrent result equals its serial one."""
    serial = [job() for job in jobs]
    with switching_every_microsecond(), ThreadPoolExecutor(THREADS) as pool:
        futures = [pool.submit(job) for job in jobs]
        errors = [f.exception() for f in futures]
    raised = [e for e in errors if e is not None]
    if raised:
        fl.record("threads", name, f"{len(jobs)} jobs", fl.Outcome(
            "unclean error", f"{type(raised[0]).__name__}: {raised[0]}"))
        raise AssertionError(f"{len(raised)} concurrent calls raised: {raised[0]!r}")
    differ = sum(not same(f.result(), s) for f, s in zip(futures, serial, strict=True))
    fl.record("threads", name, f"{len(jobs)} jobs", fl.Outcome(
        "valid result" if differ == 0 else "silent garbage", f"{differ} differ"))
    assert differ == 0, f"{differ} of {len(jobs)} concurrent results differ from serial ones"


def _contact_equal(a: Any, b: Any) -> bool:
    return bool(np.array_equal(a.force, b.force) and np.array_equal(a.deflection, b.deflection)
                and np.array_equal(a.iterations, b.iterations))


def test_concurrent_solves_on_one_blade_equal_serial_ones() -> None:
    blade = Blade.reference()
    rng = np.random.default_rng(5)
    attachments = rng.choice(np.linspace(0.35, 0.65, 40), 320)  # more than the cache holds
    curvatures = rng.uniform(0.2, 0.8, 320)
    jobs = [lambda a=float(a), k=float(k): solve_contact(blade, Screen.arc(k), 15.0, a)
            for a, k in zip(attachments, curvatures, strict=True)]
    _race("solve_contact, shared blade and cache", jobs, _contact_equal)
    assert len(blade.__dict__["_solvers"]) <= solve_module._SOLVERS_PER_BLADE


def test_concurrent_batches_equal_serial_ones() -> None:
    blade = Blade.reference()
    screens = [Screen.arc(k) for k in np.linspace(0.2, 0.8, 24)]
    jobs = [lambda k=k: wiperrs.solve_contact_many(blade, screens[k:k + 8], 15.0, 0.5,
                                                   n_threads=1 + k % 2)
            for k in range(16)]
    _race("solve_contact_many, shared blade", jobs, _contact_equal)


def test_concurrent_simulations_with_one_law_equal_serial_ones() -> None:
    law, lip = Stribeck.reference(), Lip.paper_chain()
    r = np.linspace(0.1, 0.2, 9)

    def job(k: int) -> Any:
        return simulate(np.full(9, 0.05 + 0.01 * k), r, 1.0, 0.05, lip=lip, friction=law,
                        dt=1e-4, sample_rate=1000.0, energy=True)

    jobs = [lambda k=k: job(k) for k in range(24)]
    _race("simulate, shared law and lip", jobs,
          lambda a, b: bool(np.array_equal(a.x, b.x) and np.array_equal(a.v, b.v)))
    mus = [lambda k=k: law.mu(np.linspace(-1, 1, 101) * k) for k in range(32)]
    _race("Stribeck.mu, shared law", mus, lambda a, b: bool(np.array_equal(a, b)))


@pytest.mark.parametrize("executor", [False, True])
def test_concurrent_sweeps_on_one_design_equal_serial_ones(executor: bool) -> None:
    base = Design.paper_chain().with_overrides({"blade.n_nodes": 31, "t_end": 0.05})

    def job(k: int) -> Any:
        grid = {"load": [10.0 + k, 15.0 + k], "attachment": [0.45, 0.55]}
        if not executor:
            return wiperrs.sweep(base, grid=grid, progress=False, n_threads=1)
        with ThreadPoolExecutor(2) as pool:
            return wiperrs.sweep(base, grid=grid, executor=pool, progress=False)

    jobs = [lambda k=k: job(k) for k in range(6)]
    _race(f"sweep{' on executors' if executor else ''}, shared design", jobs,
          lambda a, b: bool(a.equals(b)))
