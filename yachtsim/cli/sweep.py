"""`yachtsim sweep SWEEP.toml`: run every variant of a sweep file, on Dask; `--plot` a chart."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sweep", help="run a design study, a fleet or a Monte Carlo sweep (on Dask)",
        description="Run every variant of a sweep file (scenarios/sweeps/*.toml): a base boat "
        "or scenario, the task (polar, certificate, run) and the parameters to vary by their "
        "dotted names (rig.p_m, headsails[0].hlp_m, manoeuvres[0].t_s) as lists, ranges, a "
        "full factorial, a Latin hypercube or seeded random draws, or a fleet of boat files. "
        "Every variant is validated first. Runs on a local Dask cluster (one worker per core) "
        "or on an existing one (--scheduler); finished chunks go to a journal beside the "
        "output, so --resume continues an interrupted sweep. Writes one row per variant "
        "(Parquet or CSV, sorted by variant). Exit status 1 when a variant failed. "
        "`yachtsim sweep --plot RESULTS x=COLUMN y=COLUMN` draws a quick chart.",
        epilog="docs/sweep.md describes the sweep file.")
    p.add_argument("args", nargs="*", metavar="SWEEP.toml | x=COL y=COL",
                   help="the sweep file; with --plot: x=COLUMN [y=COLUMN[,COLUMN...]] "
                   "[by=COLUMN] (a column may be shortened to a unique prefix)")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="results file, .parquet or .csv (default runs/<sweep name>.parquet); "
                   "with --plot the PNG (default beside the results)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on this Dask scheduler (tcp://HOST:8786) instead of a local "
                   "cluster")
    p.add_argument("--workers", metavar="N", type=int, default=None,
                   help="worker processes of the local cluster (default: one per core)")
    p.add_argument("--serial", action="store_true",
                   help="run in this process, without Dask (for small sweeps and debugging)")
    p.add_argument("--chunk", metavar="N", type=int, default=None,
                   help="variants per Dask task (default: about 8 tasks per worker, at most 64)")
    p.add_argument("--resume", action="store_true",
                   help="continue an interrupted sweep from its journal (runs nothing done)")
    p.add_argument("--check", action="store_true",
                   help="validate the sweep file and every variant, run nothing")
    p.add_argument("--plot", metavar="RESULTS",
                   help="draw a chart of a results file (.parquet or .csv)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--force", action="store_true",
                   help="overwrite existing results (and discard an old journal)")
    p.set_defaults(func=run)


# -------------------------------------------------------------------------- progress
def _duration(s: float) -> str:
    s = max(0.0, s)
    if s < 60:
        return f"{s:.0f}s"
    if s < 3600:
        return f"{int(s // 60)}m{int(s % 60):02d}s"
    return f"{int(s // 3600)}h{int(s % 3600 // 60):02d}m"


class _Progress:
    """``done/total  rate  ETA  failed`` on one terminal line (stderr)."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.t0 = time.perf_counter()
        self.start_done: int | None = None
        self.shown = False

    def __call__(self, done: int, total: int, failed: int) -> None:
        if self.start_done is None:
            self.start_done = done
            self.t0 = time.perf_counter()
        if not self.enabled:
            return
        el = time.perf_counter() - self.t0
        new = done - self.start_done
        rate = new / el if el > 0 and new else 0.0
        eta = _duration((total - done) / rate) if rate else "?"
        fail = f"  {failed} failed" if failed else ""
        line = (f"\r{done}/{total} variants  {60 * rate:7.1f}/min  ETA {eta:>7}  "
                f"{_duration(el)} elapsed{fail}")
        sys.stderr.write(line.ljust(70))
        sys.stderr.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            sys.stderr.write("\r" + " " * 70 + "\r")
            sys.stderr.flush()
            self.shown = False


# -------------------------------------------------------------------------- the command
def run(args: argparse.Namespace) -> int:
    from yachtsim.forces.errors import UserError

    if args.plot:
        return _plot(args)
    if len(args.args) != 1:
        raise UserError("give one sweep file (yachtsim sweep SWEEP.toml); x=/y= go with --plot")
    if args.workers is not None and args.workers < 1:
        raise UserError(f"--workers = {args.workers}: must be at least 1")
    if args.chunk is not None and args.chunk < 1:
        raise UserError(f"--chunk = {args.chunk}: must be at least 1")
    if args.scheduler and args.workers is not None:
        raise UserError("--workers sets the size of the local cluster; a --scheduler's cluster "
                        "has its own workers")
    if args.serial and (args.scheduler or args.workers is not None):
        raise UserError("--serial runs in this process: it takes no --scheduler or --workers")
    if args.scheduler and "://" not in args.scheduler and ":" not in args.scheduler:
        raise UserError(f"--scheduler {args.scheduler}: give the scheduler's address, such as "
                        "tcp://HOST:8786")

    from yachtsim.sim.sweep import build_variants, load_sweep

    spec = load_sweep(_sweep_file(args.args[0]))
    variants = build_variants(spec)
    _print_warnings([(v.index, w) for v in variants for w in v.warnings], len(variants))
    output = _output_path(args, spec)
    if args.check:
        return _report_check(args, spec, variants, output)
    if not args.serial:
        from yachtsim.sim.sweep.engine import need_dask

        need_dask()
    return _execute(args, spec, variants, output)


def _print_warnings(said: list[tuple[int, str]], total: int, most: int = 5) -> None:
    """The loaders' warnings, one line per distinct message with the variants it concerns."""
    by: dict[str, list[int]] = {}
    for i, w in said:
        by.setdefault(w, []).append(i)
    for k, (w, idx) in enumerate(by.items()):
        if k == most:
            print(f"yachtsim: warning: ... and {len(by) - most} more (the warnings column of "
                  "the results has every variant's)", file=sys.stderr)
            break
        which = "every variant" if len(idx) == total else (
            f"variant {idx[0]}" if len(idx) == 1 else f"{len(idx)} variants ({idx[0]}, "
            f"{idx[1]}{', ...' if len(idx) > 2 else ''})")
        print(f"yachtsim: warning: {which}: {w}", file=sys.stderr)


def _sweep_file(text: str) -> str:
    """A path, or the name of a shipped sweep (``rig-height``: scenarios/sweeps/)."""
    if Path(text).exists():
        return text
    from yachtsim.scenarios import find_sweep

    found = find_sweep(text)
    if found is not None:
        return str(found)
    if "/" not in text and not text.endswith(".toml"):
        from yachtsim.forces.errors import UserError
        from yachtsim.scenarios import shipped_sweeps

        names = ", ".join(s.name for s in shipped_sweeps())
        raise UserError(f"{text!r}: no such sweep file or shipped sweep (shipped: {names})")
    return text


def _output_path(args: argparse.Namespace, spec: Any) -> Path:
    from yachtsim.cli.common import check_distinct_outputs, check_output_path
    from yachtsim.forces.errors import UserError
    from yachtsim.forces.files import make_output_folder
    from yachtsim.sim.sweep.journal import journal_dir
    from yachtsim.sim.sweep.results import FORMATS
    from yachtsim.sim.sweep.runner import outputs

    if args.output:
        output = Path(args.output)
    else:
        output = Path("runs") / f"{spec.name}.parquet"
    if output.suffix.lower() not in FORMATS:
        raise UserError(f"{output}: -o writes .parquet or .csv results")
    inputs = [str(spec.path)] + ([str(spec.base)] if spec.base else []) + \
        [str(p) for _, p in spec.fleet]
    check_distinct_outputs({"-o": str(output)}, inputs)
    if args.check:
        return output
    if not args.output:
        make_output_folder(output.parent)
    check_output_path(output, args.force, inputs)
    for extra in outputs(spec, output)[1:]:
        if extra.exists() and not (args.force or args.resume):
            raise UserError(f"{extra}: already exists; pass --force to overwrite it")
        if extra.resolve() in {Path(i).resolve() for i in inputs}:
            raise UserError(f"{extra}: would overwrite an input; choose another -o")
    if journal_dir(output).resolve() in {Path(i).resolve() for i in inputs}:
        raise UserError(f"{journal_dir(output)}: would overwrite an input; choose another -o")
    return output


def _describe(spec: Any, n: int) -> str:
    varied = ", ".join(spec.parameter_names)
    return (f"{spec.name}: task {spec.task}, design {spec.design}, {n} variants over "
            f"{varied} ({spec.path})")


def _report_check(args: argparse.Namespace, spec: Any, variants: list[Any],
                  output: Path) -> int:
    from yachtsim.cli.common import print_json

    if args.json:
        print_json({"sweep": str(spec.path), "name": spec.name, "task": spec.task,
                    "design": spec.design, "variants": len(variants),
                    "parameters": list(spec.parameter_names), "output": str(output),
                    "valid": True})
        return 0
    print(f"sweep     {_describe(spec, len(variants))}")
    print(f"valid     every variant passes the boat{' and scenario' if spec.task == 'run' else ''}"
          " checks; nothing was run")
    return 0


def _execute(args: argparse.Namespace, spec: Any, variants: list[Any], output: Path) -> int:
    from yachtsim.sim.sweep.engine import ChunkFailure, open_engine
    from yachtsim.sim.sweep.journal import journal_dir
    from yachtsim.sim.sweep.runner import execute

    _quiet_dask()
    progress = _Progress(enabled=sys.stderr.isatty() and not args.json)
    t0 = time.perf_counter()
    engine_info: dict[str, Any] = {}
    try:
        with open_engine(args.scheduler, args.workers, args.serial) as engine:
            engine_info = {"kind": engine.kind, "workers": engine.workers,
                           "address": engine.address, "dashboard": engine.dashboard}
            if engine.kind != "serial":
                where = (f"local Dask cluster, {engine.workers} workers" if engine.kind ==
                         "local" else f"Dask scheduler {engine.address}, {engine.workers} "
                         "worker threads")
                print(f"yachtsim sweep: {where}; dashboard "
                      f"{engine.dashboard or 'not available'}", file=sys.stderr)
            for note in engine.notes:
                print(f"yachtsim sweep: note: {note}", file=sys.stderr)
            result = execute(spec, variants, output, engine, resume=args.resume,
                             force=args.force, chunk=args.chunk, progress=progress)
    except KeyboardInterrupt:  # Ctrl-C, or SIGTERM / SIGHUP (the CLI raises it for those)
        progress.close()
        _left(journal_dir(output), len(variants))
        raise
    except ChunkFailure as exc:
        progress.close()
        print(f"yachtsim: error: a chunk of variants failed on the cluster: {exc}",
              file=sys.stderr)
        _left(journal_dir(output), len(variants))
        return 1
    finally:
        progress.close()
    wall = time.perf_counter() - t0
    _report(args, spec, result, engine_info, wall)
    return 1 if result.failed else 0


def _left(folder: Path, total: int) -> None:
    import json

    n = 0
    for p in folder.glob("v*.json"):
        try:
            n += len(json.loads(p.read_text()).get("outcomes", []))
        except (OSError, ValueError):
            pass
    print(f"yachtsim: {n} of {total} variants are in the journal {folder}; run the same "
          "command with --resume to continue", file=sys.stderr)


def _quiet_dask() -> None:
    """Dask's own log lines (connection closed at shutdown ...) are not for the user."""
    import logging

    for name in ("distributed", "tornado"):
        logging.getLogger(name).setLevel(logging.ERROR)


def _headline(spec: Any, table: Any) -> list[str]:
    cols = list(table.columns)
    if spec.task == "run":
        want = (["to_line_at_gun_m", "speed_at_gun_kn", "over_at_gun", "start_late_s"]
                if "to_line_at_gun_m" in cols else
                ["distance_lost_m", "time_lost_s", "peak_heel_deg", "passed"])
    elif spec.task == "manoeuvres":
        t = f"{12.0 if 12.0 in spec.options['tws_kn'] else spec.options['tws_kn'][0]:g}"
        want = [f"{k}_{f}@{t}" for k in spec.options["kinds"]
                for f in ("distance_lost_boat_lengths", "min_speed_pct")]
    else:
        tws = spec.options.get("tws_kn", [12.0])
        t = f"{12.0 if 12.0 in tws else tws[0]:g}"
        want = ["gph_s_per_nm", f"beat_vmg_kn@{t}", f"run_vmg_kn@{t}", "tod_all_purpose_s_per_nm"]
    return [c for c in want if c in cols][:4]


def _fmt(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.4g}" if abs(v) < 1e5 else f"{v:.6g}"
    s = str(v)
    return s if len(s) <= 18 else s[:15] + "..."


def _print_rows(names: list[str], rows: list[list[Any]]) -> None:
    cells = [[_fmt(v) for v in r] for r in rows]
    widths = [max([len(n)] + [len(r[i]) for r in cells]) for i, n in enumerate(names)]
    print("  " + "  ".join(n.rjust(w) for n, w in zip(names, widths, strict=True)))
    for r in cells:
        print("  " + "  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)))


def _report(args: argparse.Namespace, spec: Any, r: Any, engine: dict[str, Any],
            wall: float) -> None:
    from yachtsim.cli.common import print_json

    t = r.table
    n = t.n_rows
    rate = 60.0 * r.computed / wall if wall > 0 else 0.0
    if args.json:
        obj: dict[str, Any] = {
            "sweep": str(spec.path), "name": spec.name, "task": spec.task,
            "design": spec.design, "variants": n, "computed": r.computed,
            "from_journal": r.from_journal, "failed": len(r.failed),
            "failures": [{"variant": i, "error": e} for i, e in r.failed],
            "output": str(r.output), "columns": list(t.columns),
            "summary": str(r.summary_path) if r.summary_path else None,
            "files": [str(p) for p in r.files], "engine": engine, "wall_s": wall,
            "variants_per_minute": rate}
        if r.summary is not None:
            obj["summary_rows"] = r.summary.rows()
        print_json(obj)
        return
    print(f"sweep     {_describe(spec, n)}")
    journal = f", {r.from_journal} from the journal" if r.from_journal else ""
    print(f"done      {n} variants in {wall:.1f} s ({rate:.1f} per minute): {r.computed} "
          f"computed{journal}, {len(r.failed)} failed")
    for i, e in r.failed[:10]:
        print(f"failed    variant {i}: {e}")
    if len(r.failed) > 10:
        print(f"failed    ... and {len(r.failed) - 10} more (the error column has them all)")
    print(f"results   {r.output} ({n} rows, {len(t.columns)} columns)")
    if r.summary_path:
        print(f"summary   {r.summary_path}")
    if r.files:
        print(f"files     {len(r.files)} certificates in {r.files[0].parent}")
    heads = _headline(spec, t)
    if not heads:
        return
    if r.summary is not None:
        s = r.summary
        groups = [c for c in s.columns if c not in ("figure", "n", "mean", "sd", "min", "max")
                  and not c.startswith("p")]
        names = groups + ["figure", "n", "mean", "p5", "p50", "p95"]
        rows = [[row[c] for c in names] for row in s.rows() if row["figure"] in heads]
        print("random draws (ok variants):")
        _print_rows(names, rows)
        return
    names = [c for c in spec.parameter_names][:4] + heads
    rows = [[row[c] for c in names] for row in t.rows()[:25]]
    _print_rows(names, rows)
    if n > 25:
        print(f"  ... {n - 25} more rows in {r.output}")


# -------------------------------------------------------------------------- --plot
def _plot(args: argparse.Namespace) -> int:
    import re

    from yachtsim.cli.common import check_output_path
    from yachtsim.forces.errors import UserError
    from yachtsim.sim.sweep.plot import plot_png, resolve_column
    from yachtsim.sim.sweep.results import read_table

    opts: dict[str, str] = {}
    for a in args.args:
        key, eq, val = a.partition("=")
        if not eq or key not in ("x", "y", "by") or not val:
            raise UserError(f"--plot: {a!r}: give x=COLUMN, y=COLUMN[,COLUMN...] and "
                            "optionally by=COLUMN")
        opts[key] = val
    if "x" not in opts:
        raise UserError("--plot: give x=COLUMN (and y=COLUMN; x alone draws a histogram)")
    src = Path(args.plot)
    t = read_table(src)
    x = resolve_column(t, opts["x"], str(src))
    ys = [resolve_column(t, y, str(src)) for y in opts.get("y", "").split(",") if y]
    by = resolve_column(t, opts["by"], str(src)) if "by" in opts else None
    if args.output:
        out = Path(args.output)
    else:
        label = "-".join(re.sub(r"[^A-Za-z0-9._-]+", "_", c) for c in ys) or "histogram"
        out = src.with_name(f"{src.stem}-{label}-vs-{re.sub(r'[^A-Za-z0-9._-]+', '_', x)}.png")
    if out.suffix.lower() != ".png":
        raise UserError(f"{out}: the chart is a PNG file (name it .png)")
    if out.resolve() == src.resolve():
        raise UserError(f"{out}: would overwrite the results file")
    check_output_path(out, args.force, [src])
    title = t.meta.get("name", src.stem)
    plot_png(t, out, x, ys, by=by, title=title)
    if args.json:
        from yachtsim.cli.common import print_json

        print_json({"plot": str(out), "x": x, "y": ys, "by": by})
    else:
        print(f"plot      {out}")
    return 0
