"""The ``wiperrs`` command.

Subcommands::

    wiperrs init     [PATH]                 write a commented example design file
    wiperrs contact  [DESIGN] [--set K=V]   static contact -> NPZ + CSV
    wiperrs simulate [DESIGN] [--set K=V]   contact, then the lip simulation -> NPZ
    wiperrs spectrum [SOURCE]               lip spectrum (of a design, a simulate NPZ or an
                                            accelerometer CSV); --measured CSV compares
    wiperrs optimise [DESIGN] --out BEST    optimise the blade (uniform friction by default)
                                            -> a design file of the optimised blade
    wiperrs demo     [--out DIR] [--quick]  the paper's study: figures and a report

``DESIGN`` is a TOML design file (see :mod:`wiperrs.design`; the reference design if
omitted); ``--set screen.curvature=0.4`` overrides one value by dotted name (the value is read
as TOML: ``--set blade.precurvature='"design"'`` or plain ``design`` for a string).
``--json`` prints a machine-readable summary on stdout instead of the human one (standard
JSON: a value that could not be computed is ``null``, never a bare ``NaN``). Output paths are
checked before anything runs: two outputs of one command may not be the same file, nor an
output one of its inputs, and an output's folder must exist (none is created; ``demo --out``
creates its folder, and removes it again if stopped before writing into it). Values outside
the ranges the study checked (:func:`wiperrs.validity.design_warnings`) are warnings on
stderr, listed first in the ``--json`` summary's ``warnings``. ``optimise`` stopped by Ctrl-C
writes nothing and exits 130, as every command does.

Exit status (one line on stderr for every failure, never a traceback; set
``WIPERRS_DEBUG=1`` to see one for an internal error):

- 0: done.
- 1: a run failed (the contact solve did not converge, the simulation became non-finite), an
  output file could not be written (I/O), or an internal error.
- 2: bad input or usage: the command line, a design file or input record that is missing,
  unreadable or invalid, a value out of its range, clashing output paths.
- 130: interrupted (Ctrl-C).
- 141: stdout was closed early (``wiperrs ... | head -1``): the command stops quietly, as Unix
  tools killed by SIGPIPE do (128 + 13).
"""

from __future__ import annotations

import argparse
import csv
import io
import math
import os
import sys
import tomllib
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import IO, Any, NoReturn

import numpy as np

from . import __version__, analysis, validity
from ._common import json as _json
from .errors import InputError, WiperrsError

__all__ = ["main"]


class _UsageError(Exception):
    """A command line argparse refused (exit status 2)."""


class _WriteError(Exception):
    """An output file could not be written (exit status 1: an I/O failure, not bad input)."""


#: The exit statuses (see the module docstring).
EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_BROKEN_PIPE = 0, 1, 2, 130, 141
_EPILOG = ("exit status: 0 done; 1 a run failed (no convergence, non-finite simulation), an "
           "output could not be written, or an internal error; 2 bad input or usage (command "
           "line, design file or record, a value out of range, clashing output paths); 130 "
           "interrupted (Ctrl-C); 141 stdout closed early (e.g. piped into head).")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        raise _UsageError(f"{message} (see '{self.prog} --help')")


# --- helpers --------------------------------------------------------------------------------


def _emit(args: argparse.Namespace, summary: dict[str, Any], lines: list[str]) -> None:
    notes = getattr(args, "design_notes", ())
    if notes:  # the design's values outside the reference ranges, before the results' own
        summary["warnings"] = [*notes, *summary.get("warnings", [])]
    if args.json:
        print(_json.dumps(summary, indent=2))
    else:
        for line in lines:
            print(line)
    # Written now, inside main(), so that a closed pipe (| head -1) is seen there (exit 141)
    # and not at interpreter exit as an "Exception ignored" message.
    sys.stdout.flush()


def _override(text: str) -> tuple[str, Any]:
    name, sep, raw = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise _UsageError(f"--set {text!r}: expected NAME=VALUE, e.g. --set screen.curvature=0.4")
    raw = raw.strip()
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw  # a bare word is a string
    except RecursionError:
        raise _UsageError(f"--set {name}: the value is nested too deep (design values are "
                          "numbers, strings or flat arrays)") from None
    return name, value


def _design(args: argparse.Namespace) -> Any:
    from .design import Design

    design = Design.reference() if args.design is None else Design.from_toml(args.design)
    overrides = dict(_override(text) for text in args.set or [])
    if overrides:
        try:
            design = design.with_overrides(overrides)
        except InputError as exc:
            raise InputError(f"--set: {exc}") from None
    # Values outside the ranges the study checked (physical ones; the others were refused):
    # one warning line each on stderr, and first in the JSON summary's warnings.
    args.design_notes = validity.design_warnings(design)
    _warn(args.design_notes)
    return design


def _write(path: Path, fill: Callable[[IO[bytes]], object]) -> Path:
    """Write a file through a temporary beside it, renamed into place when complete: a failed
    write leaves no truncated file and keeps whatever was there. An OSError is a _WriteError
    naming the path (exit status 1)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:  # into an existing folder only (_output checked it): none is made silently
        with tmp.open("wb") as fh:
            fill(fh)
        os.replace(tmp, path)
    except OSError as exc:
        _remove(tmp)
        raise _WriteError(f"{path}: cannot be written ({exc.strerror or exc})") from None
    except BaseException:
        _remove(tmp)
        raise
    return path


def _remove(path: Path) -> None:
    try:
        path.unlink(missing_ok=True)
    except OSError:  # its folder is not there (or not a folder): nothing to remove
        pass


def _save_npz(path: Path, **arrays: Any) -> Path:
    return _write(path, lambda fh: np.savez(fh, **arrays))


def _savefig(ax: Any, path: Path) -> Path:
    import matplotlib.pyplot as plt

    fig = ax.figure
    fig.set_layout_engine("constrained")  # keeps the axis labels inside the saved picture
    try:
        return _write(path, lambda fh: fig.savefig(fh, dpi=130, format=path.suffix[1:].lower()))
    finally:
        plt.close(fig)


def _output(option: str, value: str | None) -> Path | None:
    """An output path as given (None if not asked for): a file name, not a folder."""
    if value is None:
        return None
    path = Path(value)
    if not value.strip() or path.name in ("", ".", "..") or value.endswith(("/", os.sep)):
        raise _UsageError(f"{option} {value!r} is invalid: give a file name")
    if path.is_dir():
        raise _UsageError(f"{option} {value}: is a folder: give a file name")
    _folder_of(option, value, path)
    return path


def _folder_of(option: str, value: str, path: Path) -> None:
    """The output's folder must exist (none is created silently: a typo in a path would
    scatter folders) and be a folder (not a file on the way)."""
    folder = path.parent
    on_the_way = next((p for p in (folder, *folder.parents) if p.exists()), None)
    if on_the_way is not None and not on_the_way.is_dir():
        raise _UsageError(f"{option} {value}: {on_the_way} is a file, not a folder")
    if not folder.is_dir():
        raise _UsageError(f"{option} {value}: the folder {folder} does not exist: create it "
                          "first")


def _plot_format(option: str, path: Path | None) -> None:
    if path is None:
        return
    from matplotlib.figure import Figure

    kinds = Figure().canvas.get_supported_filetypes()
    if path.suffix[1:].lower() not in kinds:
        raise _UsageError(f"{option} {path}: unknown image type {path.suffix or '(none)'!r}: "
                          f"allowed {', '.join('.' + k for k in sorted(kinds))}")


def _distinct(outputs: dict[str, Path | None], inputs: Sequence[str | None]) -> None:
    """Refuse two outputs naming one file, or an output naming an input: each would be
    overwritten by the other (a CSV written over the NPZ, a design file by its results)."""
    seen: dict[Path, str] = {}
    for text in inputs:
        if text:
            seen.setdefault(Path(text).resolve(), f"the input {text}")
    for option, path in outputs.items():
        if path is None:
            continue
        key = path.resolve()
        if key in seen:
            raise _UsageError(f"{option} {path} is the same file as {seen[key]}: it would be "
                              "overwritten; give another name")
        seen[key] = f"{option} {path}"


def _use_agg() -> None:
    import matplotlib

    matplotlib.use("Agg")


def _design_text(design: Any) -> np.ndarray:
    return np.array(design.to_toml_string(comments=False))


# --- subcommands ----------------------------------------------------------------------------


def _cmd_init(args: argparse.Namespace) -> int:
    from .design import Design

    path = _output("PATH", args.path)
    assert path is not None
    if path.exists() and not args.force:
        raise _UsageError(f"{path} exists: pass --force to overwrite it")
    header = (
        "wiperrs design file: one study point, SI units (the reference design, written by\n"
        "`wiperrs init`). Edit any value; a missing key keeps the reference value; unknown\n"
        "keys are refused. Run it with `wiperrs contact|simulate|spectrum " f"{path.name}`,\n"
        "override one value with `--set screen.curvature=0.4`."
    )
    text = Design.reference().to_toml_string(comments=True, header=header)
    _write(path, lambda fh: fh.write(text.encode("utf-8")))
    _emit(args, {"written": str(path)}, [f"wrote {path}"])
    return 0


def _write_contact(contact: Any, design: Any, npz: Path, csv_path: Path | None) -> list[Path]:
    files = [_save_npz(
        npz, s=contact.s, force=contact.force, pressure=contact.pressure,
        initial_gap=contact.initial_gap, deflection=contact.deflection,
        in_contact=contact.in_contact, load=contact.load, attachment=contact.attachment,
        iterations=contact.iterations, design_toml=_design_text(design),
    )]
    if csv_path is not None:
        text = io.StringIO(newline="")
        writer = csv.writer(text)
        writer.writerow(["s_m", "force_N", "pressure_N_per_m", "initial_gap_m",
                         "deflection_m", "in_contact"])
        for row in zip(contact.s, contact.force, contact.pressure, contact.initial_gap,
                       contact.deflection, contact.in_contact, strict=True):
            writer.writerow([repr(float(x)) for x in row[:5]] + [int(bool(row[5]))])
        files.append(_write(csv_path, lambda fh: fh.write(text.getvalue().encode("utf-8"))))
    return files


def _warn(notes: Sequence[str]) -> None:
    """A result's validity warnings, one line each on stderr (the JSON summary lists them)."""
    for note in notes:
        print(f"wiperrs: warning: {note}", file=sys.stderr)


def _cmd_contact(args: argparse.Namespace) -> int:
    from .contact.solve import solve_contact
    from .design import contact_summary

    out = _output("--out", args.out)
    assert out is not None
    csv_path = None if args.no_csv else _output("--csv", args.csv) if args.csv is not None \
        else out.with_suffix(".csv")
    plot = _output("--plot", args.plot)
    _plot_format("--plot", plot)
    _distinct({"--out": out, "--csv": csv_path, "--plot": plot}, [args.design])
    design = _design(args)
    contact = solve_contact(design.blade, design.screen, design.load, design.attachment)
    _warn(contact.warnings)
    files = _write_contact(contact, design, out, csv_path)
    if plot is not None:
        _use_agg()
        files.append(_savefig(contact.plot(), plot))
    summary = contact_summary(contact)
    summary["warnings"] = list(contact.warnings)
    summary["files"] = [str(p) for p in files]
    _emit(args, summary, [
        f"contact: {design.load:g} N at {design.attachment:g} L, {design.blade.n_nodes} nodes, "
        f"{100 * summary['contact_fraction']:.0f} % in contact, {summary['iterations']} "
        "iterations",
        f"  lip pressure: heel {summary['heel_pressure_N_per_m']:.4g} N/m, centre "
        f"{summary['centre_pressure_N_per_m']:.4g} N/m, tip "
        f"{summary['tip_pressure_N_per_m']:.4g} N/m; uniformity (1 - cv) "
        f"{summary['pressure_uniformity']:.3f}",
        f"  force on each end tenth of the blade: heel {summary['heel_force_N']:.4g} N, tip "
        f"{summary['tip_force_N']:.4g} N",
        f"  wrote {', '.join(str(p) for p in files)}",
    ])
    return 0


def _run(args: argparse.Namespace) -> Any:
    from .design import run

    return run(_design(args), method=args.method)


def _cmd_simulate(args: argparse.Namespace) -> int:
    out = _output("--out", args.out)
    plot = _output("--plot", args.plot)
    _plot_format("--plot", plot)
    _distinct({"--out": out, "--plot": plot}, [args.design])
    assert out is not None
    result = _run(args)
    sim, contact, design = result.simulation, result.contact, result.design
    # Both stages' validity warnings: the contact's and the lip run's (travel, slip).
    notes = [*contact.warnings, *sim.warnings]
    _warn(notes)
    # The blade in motion also keeps its body's displacement and velocity (m, m/s).
    body = {} if sim.body_x is None else {"body_x": sim.body_x, "body_v": sim.body_v}
    files = [_save_npz(
        out, t=sim.t, x=sim.x, v=sim.v, nodes=sim.nodes, radius=sim.radius, s=contact.s,
        normal_force=contact.force, sample_rate=sim.sample_rate, dt=sim.dt,
        method=np.array(sim.method), design_toml=_design_text(design),
        warnings=np.array(notes, dtype=str), **body,
    )]
    if plot is not None:
        _use_agg()
        files.append(_savefig(sim.plot(), plot))
    summary = result.summary()
    summary["warnings"] = notes
    summary["files"] = [str(p) for p in files]
    _emit(args, summary, [
        f"simulate: {summary['samples']} samples x {summary['recorded_nodes']} nodes at "
        f"{summary['sample_rate_Hz']:g} Hz ({sim.method}, {summary['steps']} steps), "
        f"omega {design.omega:g} rad/s",
        f"  dominant frequency {summary.get('dominant_frequency_Hz', math.nan):.4g} Hz "
        f"(resolution {summary.get('spectral_resolution_Hz', math.nan):.3g} Hz); "
        f"peak-to-peak heel {1e3 * summary.get('first_node_peak_to_peak_m', math.nan):.4g} mm, "
        f"tip {1e3 * summary.get('last_node_peak_to_peak_m', math.nan):.4g} mm",
        f"  wrote {', '.join(str(p) for p in files)}",
    ])
    return 0


#: Start-up of a simulated speed step left out of its spectrum by default (s): four periods
#: of the lip's 41 Hz, past the step's first overshoot (as the study does).
SIMULATION_START_UP = 0.1


def _history_from(args: argparse.Namespace) -> tuple[np.ndarray, float, str]:
    """(history samples x nodes, sample rate, what it is) from the SOURCE argument."""
    from . import io

    source = args.source
    kind = "design" if source is None else Path(source).suffix.lower()
    if kind in (".csv", ".txt", ".tsv", ".dat"):
        if args.set:
            raise _UsageError("--set applies to a design, not to a measured record")
        rec = io.read_accelerometer(source)
        return _window(rec.t, rec.acceleration, args), rec.sample_rate, "measured acceleration"
    if kind == ".npz":
        if args.set:
            raise _UsageError("--set applies to a design, not to a saved simulation")
        try:
            with np.load(source, allow_pickle=False) as data:
                missing = [k for k in ("t", "x", "sample_rate") if k not in data.files]
                if missing:
                    raise InputError(f"{source}: not a 'wiperrs simulate' output (no "
                                     f"{', '.join(repr(k) for k in missing)})")
                t, x, fs = data["t"], data["x"], float(data["sample_rate"])
        except (OSError, ValueError) as exc:
            raise InputError(f"{source}: cannot be read as NPZ ({exc})") from None
    elif kind in ("design", ".toml"):
        args.design = source
        sim = _run(args).simulation
        t, x, fs = sim.t, sim.x, sim.sample_rate
    else:
        raise InputError(f"{source}: unknown kind of file: allowed a design (.toml), a "
                         "'wiperrs simulate' output (.npz) or an accelerometer record (.csv)")
    # A simulated step: leave out its start-up unless --t-start says otherwise.
    start = args.t_start if args.t_start is not None else min(SIMULATION_START_UP,
                                                               0.5 * float(t[-1]))
    x = _window(t, x, args, start)
    if args.quantity == "acceleration" or (args.quantity is None and args.measured):
        return analysis.acceleration(x, sample_rate=fs), fs, "simulated lip acceleration"
    return x, fs, "simulated lip displacement"


def _window(t: np.ndarray, x: np.ndarray, args: argparse.Namespace,
            start: float | None = None) -> np.ndarray:
    """The samples from ``start`` (default ``--t-start``; none given: all of them)."""
    t_start = args.t_start if start is None else start
    if t_start is None:
        return x
    keep = t >= t_start
    if int(keep.sum()) < 4:
        raise InputError(f"--t-start {t_start:g} leaves {int(keep.sum())} samples "
                         f"(the record ends at {t[-1]:g} s)")
    return np.asarray(x[keep])


def _peaks(peaks: list[analysis.Peak]) -> list[dict[str, float]]:
    return [{"frequency_Hz": p.frequency, "amplitude": p.amplitude,
             "prominence": p.prominence} for p in peaks]


def _cmd_spectrum(args: argparse.Namespace) -> int:
    from . import io

    out = _output("--out", args.out)
    plot = _output("--plot", args.plot)
    _plot_format("--plot", plot)
    _distinct({"--out": out, "--plot": plot}, [args.source, args.measured])
    assert out is not None
    x, fs, what = _history_from(args)
    spec = analysis.spectrum(x, sample_rate=fs, window=args.window)
    peaks = analysis.find_peaks(spec, n=args.peaks, f_max=args.f_max)
    summary: dict[str, Any] = {
        "quantity": what, "sample_rate_Hz": fs, "samples": spec.samples, "nodes": spec.nodes,
        "window": spec.window, "resolution_Hz": spec.resolution,
        "dominant_frequency_Hz": analysis.dominant_frequency(spec, f_max=args.f_max),
        "peaks": _peaks(peaks),
    }
    arrays: dict[str, Any] = {
        "frequency": spec.frequency, "amplitude": spec.amplitude,
        "node_amplitude": spec.node_amplitude, "resolution": spec.resolution,
        "sample_rate": fs, "window": np.array(spec.window), "quantity": np.array(what),
        "peak_frequency": np.array([p.frequency for p in peaks]),
        "peak_amplitude": np.array([p.amplitude for p in peaks]),
        "peak_prominence": np.array([p.prominence for p in peaks]),
    }
    lines = [f"spectrum of the {what}: {spec.samples} samples at {fs:g} Hz, {spec.nodes} "
             f"node(s), {spec.window} window, resolution {spec.resolution:.3g} Hz",
             "  peaks (Hz): " + (", ".join(f"{p.frequency:.4g}" for p in peaks) or "none")]
    comparison = None
    if args.measured:
        rec = io.read_accelerometer(args.measured)
        measured = analysis.spectrum(_window(rec.t, rec.acceleration, args),
                                     sample_rate=rec.sample_rate, window=args.window)
        comparison = analysis.compare_spectra(measured, spec, n_peaks=args.peaks,
                                              tolerance=args.tolerance, f_max=args.f_max)
        summary["comparison"] = {
            "measured": str(args.measured), "score": comparison.score,
            "dominant_error_Hz": comparison.dominant_error,
            "measured_peaks": _peaks(comparison.measured_peaks),
            "matches": [{"measured_Hz": m.measured.frequency,
                         "simulated_Hz": m.simulated.frequency, "error_Hz": m.error,
                         "tolerance_Hz": m.tolerance} for m in comparison.matches],
        }
        arrays.update(measured_frequency=measured.frequency,
                      measured_amplitude=measured.amplitude, score=comparison.score)
        lines.append(f"  against {args.measured}: score {comparison.score:.3f}, "
                     f"{len(comparison.matches)} of {len(comparison.measured_peaks)} measured "
                     f"peaks matched, dominant frequency error "
                     f"{comparison.dominant_error:+.3g} Hz")
    files = [_save_npz(out, **arrays)]
    if plot is not None:
        _use_agg()
        unit = "m/s²" if "acceleration" in what else "m"
        ax = (comparison.plot() if comparison is not None
              else spec.plot(f_max=args.f_max, unit=unit))
        files.append(_savefig(ax, plot))
    summary["files"] = [str(p) for p in files]
    lines.append(f"  wrote {', '.join(str(p) for p in files)}")
    _emit(args, summary, lines)
    return 0


def _names(option: str, text: str) -> list[str]:
    items = [x.strip() for x in text.split(",") if x.strip()]
    if not items:
        raise _UsageError(f"{option} {text!r}: expected a comma-separated list")
    return items


def _curvatures(text: str) -> list[float]:
    out = []
    for item in _names("--screens", text):
        try:
            out.append(float(item))
        except ValueError:
            raise _UsageError(f"--screens: {item!r} is not a curvature (1/m)") from None
    return out


def _cmd_optimise(args: argparse.Namespace) -> int:
    from .optimise import optimise_blade
    from .wipe.pattern import WipePattern

    out = _output("--out", args.out)
    assert out is not None
    plot = _output("--plot", args.plot)
    _plot_format("--plot", plot)
    _distinct({"--out": out, "--plot": plot}, [args.design])
    if args.screens is not None and args.wipe:
        raise _UsageError("give --screens or --wipe, not both")
    design = _design(args)
    wipe: dict[str, Any] = {}
    if args.wipe:
        from . import reference
        from .contact.surface import Surface

        wipe = {"surface": Surface.reference(),
                "pattern": WipePattern(reference.WIPE_ARC, reference.WIPE_CYCLES_PER_MINUTE)}
    knots: int | str = args.knots if args.knots == "element" else _int("--knots", args.knots)
    best = optimise_blade(
        design, objective=args.objective, vary=_names("--vary", args.vary), knots=knots,
        screens=_curvatures(args.screens) if args.screens is not None else None,
        max_iterations=args.max_iterations, worst_case=not args.mean,
        progress=sys.stderr.isatty() and not args.json, **wipe)
    if best.interrupted:
        # The API returns the best point so far on Ctrl-C; the command exits 130 as every
        # command does, writing nothing (a half-optimised design is not an answer).
        raise KeyboardInterrupt
    text = best.design.to_toml_string(header=(
        f"wiperrs optimise: {best.objective_name} over {len(best.cases)} case(s), vary "
        f"{', '.join(best.variables)}; {best.objective_before.max():.6g} -> "
        f"{best.objective:.6g}; {'converged' if best.converged else 'NOT converged'}: "
        f"{best.message}"))
    files = [_write(out, lambda fh: fh.write(text.encode()))]
    if plot is not None:
        _use_agg()
        files.append(_savefig(best.plot().axes[0], plot))
    per_case: list[dict[str, Any]] = [
        {"case": c, "before": float(b), "after": float(a), "lift_off_after": bool(f)}
        for c, b, a, f in zip(best.cases, best.objective_before, best.objective_after,
                              best.lift_off, strict=True)]
    summary: dict[str, Any] = {
        "objective": best.objective_name, "variables": list(best.variables),
        "converged": best.converged, "message": best.message,
        "iterations": best.iterations, "evaluations": best.evaluations,
        "cases": per_case,
        "objective_before": float(best.objective_before.max() if not args.mean
                                  else best.objective_before.mean()),
        "objective_after": best.objective, "attachment": best.design.attachment,
        "load_N": best.design.load, "files": [str(p) for p in files],
    }
    lines = [f"optimise: {best.objective_name} over {len(best.cases)} case(s), vary "
             f"{', '.join(best.variables)}: {summary['objective_before']:.4g} -> "
             f"{best.objective:.4g} ({'converged' if best.converged else 'NOT converged'} "
             f"after {best.iterations} iterations: {best.message})"]
    lines += [f"  {c['case']}: {c['before']:.4g} -> {c['after']:.4g}"
              + ("  (lifts off)" if c["lift_off_after"] else "")
              for c in per_case[:12]]
    if len(best.cases) > 12:
        lines.append(f"  ... and {len(best.cases) - 12} more cases")
    lines.append(f"  wrote {', '.join(str(p) for p in files)}")
    if (best.objective_name == "uniform-friction" and "attachment" not in best.variables
            and "returning the base" in best.message):
        # The plain default returns the base blade: say which command gets further.
        lines.append("  hint: uniform friction needs the attachment to move: "
                     "--vary precurvature,attachment")
    _emit(args, summary, lines)
    return 0 if best.converged else EXIT_FAILED


def _int(option: str, text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise _UsageError(f"{option} {text!r}: expected an integer or 'element'") from None


def _cmd_demo(args: argparse.Namespace) -> int:
    try:
        from .study.demo import run_demo
    except ImportError:  # pragma: no cover - the study module ships with the package
        raise WiperrsError("the demo is not available: wiperrs.study.run_demo is missing") \
            from None

    if not args.out.strip():
        raise _UsageError("--out '' is invalid: give a folder")
    if Path(args.out).exists() and not Path(args.out).is_dir():
        raise _UsageError(f"--out {args.out}: is a file: give a folder")
    _use_agg()

    def progress(message: str) -> None:
        print(f"wiperrs demo: {message}", file=sys.stderr, flush=True)

    result = run_demo(Path(args.out), quick=args.quick,
                      progress=None if args.json else progress)
    findings = [{"number": f.number, "holds": bool(f.holds), "statement": f.statement,
                 "holds_in_variants": f.robustness[0], "variants": f.robustness[1]}
                for f in result.findings]
    moving = {f["number"]: f for f in result.results["blade_in_motion"]["findings"]}
    summary = {"out": str(result.out), "quick": bool(args.quick), "seconds": result.seconds,
               "files": [str(p) for p in result.files], "findings": findings,
               "blade_in_motion": [{k: moving[n][k] for k in ("number", "holds",
                                                               "holds_in_variants", "variants")}
                                   for n in sorted(moving)]}
    held = sum(1 for f in result.findings if f.holds)
    held_moving = sum(1 for f in moving.values() if f["holds"])
    lines = [f"demo: {held} of {len(findings)} findings hold on the paper's chain, "
             f"{held_moving} of {len(moving)} dynamic ones on the blade in motion; "
             f"{len(result.files)} files in {result.out} ({result.seconds:.1f} s; see report.md)"]
    for f in findings:
        line = (f"  finding {f['number']}: {'holds' if f['holds'] else 'does NOT hold'} "
                f"(holds in {f['holds_in_variants']} of {f['variants']} variants)")
        if f["number"] in moving:
            m = moving[f["number"]]
            line += (f"; blade in motion: {'holds' if m['holds'] else 'does NOT hold'} "
                     f"({m['holds_in_variants']} of {m['variants']})")
        lines.append(line)
    _emit(args, summary, lines)
    return 0


# --- the parser -----------------------------------------------------------------------------


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="wiperrs", description="Windscreen-wiper blade contact and lip "
                     "vibration (see 'wiperrs COMMAND --help').", epilog=_EPILOG)
    parser.add_argument("--version", action="version", version=f"wiperrs {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    sub.required = True

    def common(p: argparse.ArgumentParser, *, design: bool = True) -> None:
        if design:
            p.add_argument("design", nargs="?", default=None, metavar="DESIGN",
                           help="TOML design file (default: the reference design)")
        p.add_argument("--set", action="append", metavar="NAME=VALUE",
                       help="override one design value by dotted name, e.g. "
                       "screen.curvature=0.4 (repeatable)")
        p.add_argument("--json", action="store_true",
                       help="print a machine-readable summary (JSON) on stdout")

    p = sub.add_parser("init", epilog=_EPILOG, help="write a commented example design file")
    p.add_argument("path", nargs="?", default="wiperrs.toml", help="where (wiperrs.toml)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=_cmd_init)

    p = sub.add_parser("contact", epilog=_EPILOG, help="static contact of a design -> NPZ and CSV")
    common(p)
    p.add_argument("-o", "--out", default="contact.npz", help="NPZ file (contact.npz)")
    p.add_argument("--csv", default=None, help="CSV of the distributions (NPZ name, .csv)")
    p.add_argument("--no-csv", action="store_true", help="write no CSV")
    p.add_argument("--plot", default=None, metavar="PNG", help="also plot the pressure")
    p.set_defaults(func=_cmd_contact)

    p = sub.add_parser("simulate", epilog=_EPILOG, help="contact then the lip simulation -> NPZ")
    common(p)
    p.add_argument("-o", "--out", default="simulation.npz", help="NPZ file (simulation.npz)")
    p.add_argument("--method", choices=("rk4", "dopri5"), default="rk4",
                   help="integrator (rk4)")
    p.add_argument("--plot", default=None, metavar="PNG", help="also plot heel/centre/tip")
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser("spectrum", epilog=_EPILOG,
                       help="amplitude spectrum of the lip (or of a measurement)")
    p.add_argument("source", nargs="?", default=None, metavar="SOURCE",
                   help="design (.toml, default the reference), 'wiperrs simulate' output "
                   "(.npz) or accelerometer record (.csv)")
    common(p, design=False)
    p.add_argument("--quantity", choices=("displacement", "acceleration"), default=None,
                   help="of a simulation: displacement (default) or acceleration (default "
                   "with --measured)")
    p.add_argument("--measured", default=None, metavar="CSV",
                   help="accelerometer record to compare with (peak alignment score)")
    p.add_argument("--t-start", type=float, default=None, metavar="S",
                   help="drop the samples before this time (s); default for a simulation: "
                   "its start-up, the first 0.1 s (or half the run if shorter)")
    p.add_argument("--window", default="hann", help="window (hann)")
    p.add_argument("--peaks", type=int, default=5, help="how many peaks to list (5)")
    p.add_argument("--f-max", type=float, default=None, metavar="HZ", help="upper frequency")
    p.add_argument("--tolerance", type=float, default=None, metavar="HZ",
                   help="peak matching tolerance (default 5 %% of the measured frequency)")
    p.add_argument("--method", choices=("rk4", "dopri5"), default="rk4",
                   help="integrator when SOURCE is a design (rk4)")
    p.add_argument("-o", "--out", default="spectrum.npz", help="NPZ file (spectrum.npz)")
    p.add_argument("--plot", default=None, metavar="PNG", help="also plot the spectrum")
    p.set_defaults(func=_cmd_spectrum)

    p = sub.add_parser("optimise", epilog=_EPILOG,
                       help="optimise the blade -> a design file (exit 1 if not converged)")
    common(p)
    p.add_argument("-o", "--out", default="optimised.toml",
                   help="design file of the optimised blade (optimised.toml)")
    p.add_argument("--objective", default="uniform-friction",
                   choices=("uniform-friction", "uniform-pressure", "min-growth"),
                   help="what to make uniform or small (uniform-friction)")
    p.add_argument("--vary", default="precurvature",
                   help="comma-separated: precurvature, ei, attachment, load (precurvature)")
    p.add_argument("--knots", default="12", help="knots per profile, or 'element' (12)")
    p.add_argument("--screens", default=None, metavar="K1,K2,...",
                   help="screen curvatures to judge on (1/m; default the design's screen)")
    p.add_argument("--wipe", action="store_true",
                   help="judge through the wipe: the reference surface and wipe pattern")
    p.add_argument("--mean", action="store_true",
                   help="minimise the mean over the cases, not the worst")
    p.add_argument("--max-iterations", type=int, default=200, metavar="N",
                   help="optimiser iterations at most (200)")
    p.add_argument("--plot", default=None, metavar="PNG", help="also plot before/after")
    p.set_defaults(func=_cmd_optimise)

    p = sub.add_parser("demo", epilog=_EPILOG, help="the paper's study on the reference design")
    p.add_argument("--out", default="wiperrs-demo", help="output folder (wiperrs-demo)")
    p.add_argument("--quick", action="store_true", help="coarser, shorter runs")
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=_cmd_demo)
    return parser


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def _quiet_stdout() -> None:
    """Point stdout at /dev/null, so that flushing it at exit does not fail again on the
    closed pipe (Python's own advice for SIGPIPE)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):  # not a real file (captured in tests)
        pass


def _fail(message: str) -> None:
    try:
        print(f"wiperrs: error: {message}", file=sys.stderr)
    except OSError:  # stderr closed too: the status says it
        pass


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``wiperrs`` command; returns the exit status: 0 done, 1 a failed run or
    write, 2 bad input or usage, 130 interrupted, 141 stdout closed (see the module
    docstring)."""
    import warnings

    from .errors import ValidityWarning

    parser = _parser()
    try:
        with warnings.catch_warnings():
            # The commands print a result's validity warnings themselves, one line each.
            warnings.simplefilter("ignore", ValidityWarning)
            args = parser.parse_args(argv)
            status: int = args.func(args)
        return status
    except (_UsageError, InputError) as exc:
        _fail(_one_line(exc))
        return EXIT_BAD_INPUT
    except WiperrsError as exc:
        _fail(f"{type(exc).__name__}: {_one_line(exc)}")
        return EXIT_FAILED
    except _WriteError as exc:
        _fail(_one_line(exc))
        return EXIT_FAILED
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_BROKEN_PIPE
    except OSError as exc:
        where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
        _fail(f"{where}{exc.strerror or _one_line(exc)}")
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("wiperrs: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except MemoryError:
        _fail("out of memory (a smaller design or a shorter run may fit)")
        return EXIT_FAILED
    except Exception as exc:
        if os.environ.get("WIPERRS_DEBUG"):
            raise
        print(f"wiperrs: internal error: {type(exc).__name__}: {_one_line(exc)} (set "
              "WIPERRS_DEBUG=1 for the traceback)", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
