"""The journal of a sweep: finished chunks, kept beside the output until it is assembled.

``<output>.journal/`` holds ``sweep.json`` (the sweep's fingerprint: a hash of the sweep
file's parsed content, every variant, the base and fleet files and the software version)
and one ``v<first>-<last>.json`` per finished chunk (its variants' outcomes), each written to
a temporary name and renamed, so a kill at any moment leaves only whole files. A resumed
sweep reads every chunk file and runs only the variants in none of them.
"""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path
from typing import Any

from yachtsim.forces.errors import UserError
from yachtsim.forces.files import make_output_folder, write_text_atomic

FORMAT = "yachtsim-sweep-journal"


def journal_dir(output: Path) -> Path:
    return output.with_name(output.name + ".journal")


def fingerprint(spec: Any, variants: list[Any], version: str) -> str:
    """A hash of everything the results depend on (not of comments or file layout)."""
    import tomllib

    h = hashlib.sha256()
    content = {"version": version, "task": spec.task, "options": spec.options,
               "design": spec.design, "samples": spec.samples, "seed": spec.seed,
               "sweep": tomllib.loads(spec.text) if spec.text else None,
               "variants": [[v.index, v.params, v.sample] for v in variants]}
    h.update(json.dumps(content, sort_keys=True, default=str).encode())
    files = sorted({str(p) for p in ([spec.base] if spec.base else [])
                    + [p for _, p in spec.fleet]}
                   | {str(v.scenario.boat_path) for v in variants if v.scenario is not None})
    for f in files:
        h.update(f.encode())
        h.update(hashlib.sha256(Path(f).read_bytes()).digest())
    return h.hexdigest()


class Journal:
    """Chunk files of one sweep in ``folder`` (see the module docstring)."""

    def __init__(self, folder: Path, fp: str) -> None:
        self.folder = folder
        self.fp = fp

    @classmethod
    def open(cls, output: Path, fp: str, resume: bool, force: bool) -> Journal:
        """The journal for ``output``: a new one, or (``resume``) the one left by an
        interrupted run of the same sweep. An old journal without ``resume`` is an error
        unless ``force`` (then it is deleted and the sweep starts again)."""
        folder = journal_dir(output)
        meta = folder / "sweep.json"
        if folder.exists() and not folder.is_dir():
            raise UserError(f"{folder}: is a file; the sweep's journal folder goes there")
        if folder.exists():
            if not resume and not force:
                raise UserError(f"{folder}: the journal of an unfinished sweep; pass --resume "
                                "to continue it, or --force to start again")
            if not resume:
                cls._remove(folder)
            else:
                try:
                    old = json.loads(meta.read_text())
                except (OSError, ValueError):
                    old = {}
                if old.get("format") != FORMAT:
                    raise UserError(f"{folder}: not a sweep journal (no {meta.name}); move it "
                                    "away or pass --force without --resume")
                if old.get("fingerprint") != fp:
                    raise UserError(f"{folder}: the journal is of another sweep (the sweep "
                                    "file, its base or fleet files, or yachtsim changed since); "
                                    "pass --force without --resume to start again")
        elif resume:
            raise UserError(f"{folder}: no journal to resume (the sweep finished, or never "
                            "started); run it without --resume")
        make_output_folder(folder)
        if not meta.exists():
            write_text_atomic(meta, json.dumps({"format": FORMAT, "fingerprint": fp}) + "\n")
        return cls(folder, fp)

    @staticmethod
    def _remove(folder: Path) -> None:
        for p in folder.iterdir():
            if not (p.name == "sweep.json" or (p.name.startswith(("v", ".v"))
                                               and p.name.endswith((".json", ".part")))):
                raise UserError(f"{folder}: holds {p.name}, which is not a journal file; move "
                                "it away first")
        shutil.rmtree(folder)

    def done(self) -> dict[int, dict[str, Any]]:
        """Outcomes (as JSON objects) of every journaled variant, by index."""
        out: dict[int, dict[str, Any]] = {}
        for p in sorted(self.folder.glob("v*.json")):
            try:
                chunk = json.loads(p.read_text())
            except (OSError, ValueError):
                continue  # cannot happen with atomic writes; run those variants again
            for o in chunk.get("outcomes", []):
                out[int(o["index"])] = o
        return out

    def write(self, outcomes: list[dict[str, Any]]) -> None:
        idx = [int(o["index"]) for o in outcomes]
        name = f"v{min(idx):07d}-{max(idx):07d}.json"
        text = json.dumps({"outcomes": outcomes}, allow_nan=True, separators=(",", ":"))
        write_text_atomic(self.folder / name, text + "\n")

    def remove(self) -> None:
        """Delete the journal (once the results are written)."""
        self._remove(self.folder)
