"""Command line: ``python -m engine ...`` (also installed as ``steerwing``).

    python -m engine run DESIGN.json [--out FILE] [--indent N]
    python -m engine validate DESIGN.json
    python -m engine presets [--json]
    python -m engine import-vsp FILE.csv [--component NAME] [--structure PRESET]
    python -m engine trade MATRIX [--out PREFIX] [--processes N | --broker URL] [--aero-loads rigid|elastic]
    python -m engine verify WING.json [--element-size IN] [--modes N] [--buckling CASE [--factors N]]

JSON design in, JSON results out.  Any failure prints exactly one line on stderr,
starting with ``error: ``, and exits with status 2 (never a traceback).  Results outside
the linear range (``warnings`` of the results) are printed on stderr as ``warning: ``
lines; the exit status stays 0.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Sequence

from engine import design as design_files

EXIT_OK = 0
EXIT_ERROR = 2
_BUCKLING_ELEMENT_SIZE = 3.0     # in; verify --buckling default (engine/fem/wing_buckling.py)

_EPILOG = """\
design files: JSON, units in, lbf, psi, lb/in^3, angles in degrees; see README.md.
examples:
  python -m engine validate panel.json
  python -m engine run panel.json --indent 2 --out results.json
  python -m engine presets
errors: one line on stderr starting with "error: ", exit status 2."""


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    """argparse that reports usage errors as one line instead of usage + message."""

    def error(self, message):  # noqa: D401 - argparse API
        raise _UsageError(f"{message} (see '{self.prog} --help')")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m engine",
                description="steerwing engine: validate and run design files (JSON in, JSON out).",
                epilog=_EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    r = sub.add_parser("run", help="run the analyses of a design file, print results as JSON",
                       description="Validate DESIGN.json, run its analyses (engine.run) and print "
                                   "the results as JSON on stdout (NaN/inf written as null).")
    r.add_argument("design", metavar="DESIGN.json", help="design file (JSON)")
    r.add_argument("--out", metavar="FILE", help="write the results to FILE instead of stdout")
    r.add_argument("--indent", metavar="N", type=int, default=None,
                   help="pretty-print with N spaces of indentation (default: compact)")

    v = sub.add_parser("validate", help="check a design file; print its canonical JSON and hash",
                       description="Validate DESIGN.json. On success print two lines: the "
                                   "canonical JSON (every field, sorted keys, compact) and its "
                                   "sha256 design hash (the cache key).")
    v.add_argument("design", metavar="DESIGN.json", help="design file (JSON)")

    s = sub.add_parser("presets", help="list the laminate presets (and design presets)",
                       description="List the named laminates usable as "
                                   "\"laminate\": {\"preset\": NAME} and any design presets.")
    s.add_argument("--json", action="store_true", help="print the presets' plies as JSON")

    t = sub.add_parser("trade", help="run a trade matrix of sizing cases; write CSV and JSON tables",
                       description="Run every case of MATRIX (a matrix file, or a preset name such as "
                                   "henson-table-6-3) in parallel processes and write the trade table "
                                   "as CSV and JSON (case, laminate, variables, constraints, weights, "
                                   "max constraint per type, active set, iterations, time, converged).")
    t.add_argument("matrix", metavar="MATRIX", help="matrix file (JSON) or preset name")
    t.add_argument("--out", metavar="PREFIX", default=None, help="output prefix (default: the matrix name)")
    t.add_argument("--processes", metavar="N", type=int, default=None, help="worker processes (default 2)")
    t.add_argument("--broker", metavar="URL", default=None,
                   help="run the cases on the Celery workers of this Redis broker (redis://host:6379/0, "
                        "rediss:// for TLS; one task per case, see README 'Running on several machines') "
                        "instead of local processes")
    t.add_argument("--aero-loads", choices=("rigid", "elastic"), default=None,
                   help="override the matrix's vortex-lattice loads: rigid (fixed) or elastic (the "
                        "coupled wing solved at every design)")

    vf = sub.add_parser("verify", help="compare the Ritz wing with its CalculiX shell twin (needs ccx)",
                        description="Build the CalculiX shell model of a wing design (S8R skins on the "
                                    "airfoil surfaces, shell webs, beam caps), run it, and compare it with "
                                    "the Ritz equivalent plate: frequencies matched by mode shape (MAC), tip "
                                    "deflections per load case, masses and run times, as JSON.  With "
                                    "--buckling CASE: a whole-wing *BUCKLE of the twin under that load case "
                                    "against the Ritz skin-panel factors (lowest factors, where they are).")
    vf.add_argument("design", metavar="WING.json", help="wing design file (JSON)")
    vf.add_argument("--element-size", metavar="IN", type=float, default=None,
                    help="FE element size in inches (default 6, 3 for a converged answer; with --buckling "
                         f"default {_BUCKLING_ELEMENT_SIZE:g}: at least ~6 elements across the critical panel)")
    vf.add_argument("--modes", metavar="N", type=int, default=10, help="number of modes (default 10)")
    vf.add_argument("--buckling", metavar="CASE", default=None,
                    help="buckle under the design load case CASE (its name) or 'rigid aero loads' (the "
                         "trimmed rigid lattice loads of the design's flight) instead of the modal comparison")
    vf.add_argument("--factors", metavar="N", type=int, default=5,
                    help="with --buckling: number of buckling factors and Ritz panels listed (default 5)")
    vf.add_argument("--indent", metavar="N", type=int, default=1)

    g = sub.add_parser("import-vsp", help="build a wing design file from an OpenVSP DegenGeom CSV",
                       description="Read an OpenVSP DegenGeom CSV export (files from before and after "
                                   "OpenVSP 3.35), take one lifting surface and print a wing design "
                                   "file: its planform (segments, chords, sweep, twist, t/c, camber "
                                   "per station) with the structure, load cases and analyses of a "
                                   "preset (default henson-tow-steered-wing) so that it runs as is.")
    g.add_argument("csv", metavar="FILE.csv", help="DegenGeom CSV file")
    g.add_argument("--component", metavar="NAME", default=None,
                   help="lifting-surface component name (default: the first one that is not a mirror copy)")
    g.add_argument("--structure", metavar="PRESET", default="henson-tow-steered-wing",
                   help="wing design preset whose structure, load cases and analyses are used")
    g.add_argument("--indent", metavar="N", type=int, default=1, help="JSON indentation (default 1)")
    return p


# -- results -> JSON ---------------------------------------------------------

def jsonable(obj):
    """Plain JSON data from results: numpy arrays/scalars, dataclasses, tuples, paths.

    Non-finite floats become None (JSON null); complex numbers {"re": ..., "im": ...}.
    """
    if obj is None or isinstance(obj, (str, bool)):
        return obj
    if isinstance(obj, int):
        return obj
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, set, frozenset)):
        return [jsonable(v) for v in obj]
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, complex):
        return {"re": jsonable(obj.real), "im": jsonable(obj.imag)}
    tolist = getattr(obj, "tolist", None)  # numpy arrays and scalars
    if callable(tolist):
        return jsonable(tolist())
    to_dict = getattr(obj, "to_dict", None)
    if callable(to_dict):
        return jsonable(to_dict())
    if hasattr(obj, "__fspath__"):
        return str(obj)
    raise TypeError(f"cannot convert {type(obj).__name__} to JSON")


def _dump(obj, indent) -> str:
    return json.dumps(jsonable(obj), indent=indent, allow_nan=False)


# -- commands ----------------------------------------------------------------

def _cmd_run(args) -> int:
    design = design_files.read_json(args.design)
    import engine  # lazily: the engine's numerics are imported only to run

    run = getattr(engine, "run", None)
    if run is None:
        raise RuntimeError("engine.run is not available")
    try:
        results = run(design)
    except design_files.SpecError:
        raise
    except Exception as e:  # noqa: BLE001 - reported as one line
        raise _Internal(e) from e
    try:
        text = _dump(results, args.indent)
    except Exception as e:  # noqa: BLE001
        raise _Internal(e) from e
    _emit(text, args.out)
    for w in results.get("warnings") or []:
        print(f"warning: {_one_line(str(w))}", file=sys.stderr)
    return EXIT_OK


def _cmd_validate(args) -> int:
    design = design_files.load(args.design)
    print(design_files.canonical_json(design))
    print(design_files.design_hash(design))
    return EXIT_OK


def _cmd_presets(args) -> int:
    from engine.design import presets

    if args.json:
        print(json.dumps({n: presets.laminate(n) for n in presets.laminate_names()}, indent=2))
        return EXIT_OK
    print("laminate presets (\"laminate\": {\"preset\": NAME, \"ply_thickness\": in}):")
    for name in presets.laminate_names():
        plies = presets.LAMINATES[name]
        t = sum(p["thickness"] for p in plies)
        print(f"  {name:<6} {presets.DESCRIPTIONS.get(name, ''):<36} "
              f"{len(plies)} plies, {t:.4g} in")
    designs = presets.design_names()
    if designs:
        print("design presets:")
        for name in designs:
            print(f"  {name}")
    return EXIT_OK


def _cmd_import_vsp(args) -> int:
    from engine.design import presets
    from engine.geometry.vsp import import_vsp

    try:
        base = presets.load_design(args.structure)
    except KeyError as e:
        raise design_files.SpecError("--structure", args.structure, str(e.args[0])) from None
    try:
        skeleton = import_vsp(args.csv, component=args.component)
    except (OSError, design_files.SpecError):
        raise
    except ValueError as e:  # DegenGeomError and malformed content: one line naming the line
        return _fail(str(e))
    design = {k: v for k, v in base.items() if k not in ("name", "planform", "notes")}
    design.update(skeleton)
    design["notes"] = f"planform imported from {args.csv}; structure from preset {args.structure}"
    design_files.from_dict(design)  # what we print must validate
    print(json.dumps(jsonable(design), indent=args.indent))
    return EXIT_OK


def _cmd_verify(args) -> int:
    import shutil
    if shutil.which("ccx") is None:
        return _fail("verify needs the CalculiX solver 'ccx' on the PATH (Debian: apt-get install calculix-ccx)")
    design = design_files.read_json(args.design)
    if design_files.from_dict(design).kind != "wing":
        raise design_files.SpecError("kind", design.get("kind"), "verify compares wing designs ('kind': 'wing')")
    size = args.element_size
    if size is None:
        size = _BUCKLING_ELEMENT_SIZE if args.buckling is not None else 6.0
    if not (math.isfinite(size) and size > 0):
        raise design_files.SpecError("--element-size", size, "an element size > 0 in")
    if args.buckling is not None:
        if not 1 <= args.factors <= 50:
            raise design_files.SpecError("--factors", args.factors, "a number of buckling factors from 1 to 50")
        from engine.fem.wing_buckling import compare_buckling
        run = (lambda: compare_buckling(design, size, case=args.buckling, n_factors=args.factors))  # noqa: E731
    else:
        from engine.fem.compare import compare
        run = (lambda: compare(design, size, n_modes=args.modes))  # noqa: E731
    try:
        out = run()
    except design_files.SpecError:
        raise
    except Exception as e:  # noqa: BLE001
        raise _Internal(e) from e
    print(_dump(out, args.indent))
    return EXIT_OK


def _cmd_trade(args) -> int:
    from engine.design.matrix import load_matrix
    from engine.sizing import trade
    matrix = load_matrix(args.matrix)
    if args.aero_loads:
        matrix["aero_loads"] = args.aero_loads
        for case in matrix.get("cases", []):
            case.pop("aero_loads", None)
    t0 = time.perf_counter()

    def progress(done, total, row):
        w = row.get("weight_total_lb")
        print(f"[{done}/{total}] case {row.get('case')}: "
              + (f"{w:.1f} lb" if isinstance(w, float) else "failed")
              + f", {'converged' if row.get('converged') else 'NOT converged'}"
              + f", {row.get('time_s', 0):.1f} s", file=sys.stderr, flush=True)
    if args.broker is not None:
        if args.processes is not None:
            return _fail("--processes and --broker exclude each other (with --broker the workers run the cases)")
        from engine import cluster
        try:
            rows = cluster.run_matrix(matrix, args.broker, progress)
        except (cluster.ClusterError, cluster.Cancelled) as e:
            return _fail(str(e))
    else:
        rows = trade.run_matrix(matrix, args.processes, progress)
    prefix = args.out or Path(str(args.matrix)).stem
    csv_path, json_path = trade.write_outputs(rows, prefix)
    print(trade.to_csv(rows), end="")
    print(f"wrote {csv_path} and {json_path} in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    return EXIT_OK


def _emit(text: str, out) -> None:
    if out:
        try:
            with open(out, "w", encoding="utf-8") as fh:
                fh.write(text + "\n")
        except OSError as e:
            raise _Unwritable(f"cannot write {out!r}: {e.strerror or e}") from None
    else:
        sys.stdout.write(text + "\n")
        sys.stdout.flush()


class _Internal(Exception):
    """An exception raised inside the engine (not the user's input)."""

    def __init__(self, exc: BaseException):
        self.exc = exc
        super().__init__(f"internal: {type(exc).__name__}: {exc}")


class _Unwritable(Exception):
    pass


_COMMANDS = {"run": _cmd_run, "validate": _cmd_validate, "presets": _cmd_presets,
             "import-vsp": _cmd_import_vsp, "trade": _cmd_trade,
             "verify": _cmd_verify}


def _one_line(msg: str) -> str:
    return " ".join(str(msg).split())


def _fail(msg: str) -> int:
    print(f"error: {_one_line(msg)}", file=sys.stderr)
    return EXIT_ERROR


def _design_folder(args) -> None:
    """Airfoil files named in a design file are read from that file's folder (unless
    STEERWING_DATA_DIR says otherwise), never from anywhere else."""
    design = getattr(args, "design", None)
    if design and not os.environ.get("STEERWING_DATA_DIR"):
        os.environ["STEERWING_DATA_DIR"] = str(Path(design).resolve().parent)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status (0 success, 2 any error)."""
    try:
        args = _parser().parse_args(argv)
    except _UsageError as e:
        return _fail(str(e))
    except SystemExit as e:  # --help
        return e.code if isinstance(e.code, int) else EXIT_OK
    previous = os.environ.get("STEERWING_DATA_DIR")
    try:
        _design_folder(args)
        return _COMMANDS[args.command](args)
    except design_files.SpecError as e:
        return _fail(str(e))
    except FileNotFoundError as e:
        return _fail(f"cannot read {e.filename!r}: no such file")
    except IsADirectoryError as e:
        return _fail(f"cannot read {e.filename!r}: is a directory")
    except OSError as e:
        if isinstance(e, BrokenPipeError):
            return EXIT_ERROR
        return _fail(f"cannot read {getattr(e, 'filename', '') or ''!r}: {e.strerror or e}")
    except (_Internal, _Unwritable) as e:
        return _fail(str(e))
    except KeyboardInterrupt:
        return _fail("interrupted")
    except Exception as e:  # noqa: BLE001 - never a traceback
        return _fail(f"internal: {type(e).__name__}: {e}")
    finally:
        if previous is None:
            os.environ.pop("STEERWING_DATA_DIR", None)
        else:
            os.environ["STEERWING_DATA_DIR"] = previous
