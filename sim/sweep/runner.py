"""A sweep from start to finish: journal, engine, results table, summary and files.

:func:`execute` runs every variant not yet in the journal, then assembles the results
(sorted by variant index), writes them (and, for random draws, the summary table beside
them; for certificates, one text file per variant in a folder beside them), each to a
temporary name then renamed, and deletes the journal. Nothing is written under the final
names before every variant has an outcome.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from yachtsim.forces.files import make_output_folder, write_text_atomic
from yachtsim.sim.sweep.design import SAMPLED
from yachtsim.sim.sweep.engine import Engine, Progress, run_sweep
from yachtsim.sim.sweep.journal import Journal, fingerprint
from yachtsim.sim.sweep.results import Table, assemble, summary, write_table
from yachtsim.sim.sweep.spec import SweepSpec
from yachtsim.sim.sweep.variants import Variant


@dataclass
class SweepRun:
    table: Table
    computed: int  # variants run now
    from_journal: int  # variants read from the journal of an interrupted run
    failed: list[tuple[int, str]]  # (variant, error)
    output: Path
    summary: Table | None = None
    summary_path: Path | None = None
    files: list[Path] = field(default_factory=list)


def summary_path(output: Path) -> Path:
    return output.with_name(f"{output.stem}-summary{output.suffix}")


def files_dir(output: Path) -> Path:
    return output.with_name(f"{output.stem}-certificates")


def outputs(spec: SweepSpec, output: Path) -> list[Path]:
    """Every path a sweep writes (checked before it runs)."""
    out = [output]
    if spec.design in SAMPLED:
        out.append(summary_path(output))
    if spec.task == "certificate":
        out.append(files_dir(output))
    return out


def metadata(spec: SweepSpec, fp: str) -> dict[str, str]:
    import yachtsim

    return {"version": yachtsim.__version__, "sweep_file": str(spec.path),
            "name": spec.name, "task": spec.task, "design": spec.design,
            "variants": str(spec.n_variants), "fingerprint": fp, "sweep": spec.text}


def execute(spec: SweepSpec, variants: list[Variant], output: Path, engine: Engine, *,
            resume: bool = False, force: bool = False, chunk: int | None = None,
            progress: Progress | None = None) -> SweepRun:
    import yachtsim

    fp = fingerprint(spec, variants, yachtsim.__version__)
    journal = Journal.open(output, fp, resume=resume, force=force)
    wanted = {v.index for v in variants}
    done = {i: o for i, o in journal.done().items() if i in wanted}
    outcomes = run_sweep(engine, spec.task, spec.options, variants, done, chunk=chunk,
                         on_chunk=journal.write, progress=progress)
    table = assemble(spec, variants, outcomes, metadata(spec, fp))
    run = SweepRun(table=table, computed=len(outcomes) - len(done), from_journal=len(done),
                   failed=[(i, str(o.get("error"))) for i, o in sorted(outcomes.items())
                           if o["status"] != "ok"], output=output)
    if spec.design in SAMPLED:
        groups = [a.name for a in spec.axes if len(a.values) > 1]
        skip = {"variant", "sample", *spec.parameter_names}
        run.summary = summary(table, groups, skip)
        run.summary_path = write_table(run.summary, summary_path(output))
    if spec.task == "certificate":
        run.files = _write_files(spec, variants, outcomes, files_dir(output))
    write_table(table, output)
    journal.remove()
    return run


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("_") or "variant"


def _write_files(spec: SweepSpec, variants: list[Variant], outcomes: dict[int, Any],
                 folder: Path) -> list[Path]:
    """One certificate per variant: ``<boat file>.txt`` for a plain fleet, else
    ``<variant>[-<boat file>].txt``."""
    make_output_folder(folder)
    plain_fleet = bool(spec.fleet) and spec.parameter_names == ("boat",)
    width = len(str(max(len(variants) - 1, 0)))
    written = []
    for v in sorted(variants, key=lambda v: v.index):
        text = outcomes[v.index].get("files", {}).get("certificate")
        if text is None:
            continue
        stem = Path(str(v.params.get("boat", ""))).stem
        if plain_fleet:
            name = f"{_safe(stem)}.txt"
        else:
            name = f"{v.index:0{width}d}" + (f"-{_safe(stem)}" if spec.fleet else "") + ".txt"
        written.append(write_text_atomic(folder / name, text))
    return written
