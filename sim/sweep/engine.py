"""Running a sweep's variants: in this process, on a local Dask cluster, or on a cluster.

Variants are grouped into chunks (one Dask task each, so the scheduling overhead per variant
stays small); each finished chunk goes to the journal at once; the outcomes are collected by
variant index, so neither the number of workers nor the order in which chunks finish can
change a result. A variant's own failure is part of its outcome (:mod:`.tasks`); a chunk
that fails as a whole (a worker that died, a worker without yachtsim) stops the sweep, with
the journal kept for ``--resume``.

Without an address the engine starts a :class:`distributed.LocalCluster` on 127.0.0.1 (one
single-threaded worker process per core by default); with one it connects a
:class:`distributed.Client` to that scheduler. Dask's workers run with one BLAS / OpenMP
thread (its default), and every variant's random numbers come from the variant, not from the
worker (:mod:`.design`).
"""

from __future__ import annotations

import logging
import os
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

from yachtsim.forces.errors import UserError
from yachtsim.sim.sweep.tasks import compute_chunk

MAX_CHUNK = 64
CONNECT_TIMEOUT_S = 10.0
WORKERS_TIMEOUT_S = 60.0

Progress = Callable[[int, int, int], None]  # (done, total, failed)


class ChunkFailure(RuntimeError):
    """A chunk failed as a whole (not one of its variants): the sweep stops there."""


def need_dask() -> None:
    """One clear line when dask.distributed is not installed."""
    try:
        import dask  # noqa: F401
        import distributed  # noqa: F401
    except ImportError as exc:
        raise UserError(f"yachtsim sweep needs dask.distributed ({exc.name} is not installed): "
                        "pip install 'dask[distributed]'") from None


def auto_chunk(n: int, workers: int) -> int:
    """Variants per chunk: about 8 chunks per worker (load balance, little to redo after a
    kill), at most :data:`MAX_CHUNK` variants."""
    return max(1, min(MAX_CHUNK, n // max(1, 8 * workers)))


def chunks_of(items: list[Any], size: int) -> list[list[Any]]:
    return [items[i:i + size] for i in range(0, len(items), size)]


def worker_info() -> dict[str, str]:
    """What a worker runs (checked before a sweep goes to a cluster)."""
    import numpy
    import scipy

    import yachtsim

    return {"yachtsim": yachtsim.__version__, "numpy": numpy.__version__,
            "scipy": scipy.__version__}


@dataclass
class Engine:
    """Where chunks run. ``kind``: ``serial``, ``local`` (a LocalCluster) or ``scheduler``."""

    kind: str
    workers: int
    client: Any = None
    address: str | None = None
    dashboard: str | None = None
    notes: list[str] = field(default_factory=list)

    def run(self, task: str, options: dict[str, Any], chunks: list[list[Any]]
            ) -> Iterator[list[dict[str, Any]]]:
        """Each chunk's outcomes (JSON objects), in the order the chunks finish."""
        if self.client is None:
            for c in chunks:
                yield compute_chunk(task, options, c)
            return
        from distributed import as_completed

        futures = [self.client.submit(compute_chunk, task, options, c, pure=False)
                   for c in chunks]
        try:
            for fut in as_completed(futures):
                try:
                    yield fut.result()
                except Exception as exc:  # noqa: BLE001 - a worker or the network failed
                    raise ChunkFailure(f"{type(exc).__name__}: {exc}") from exc
        finally:
            self.client.cancel([f for f in futures if not f.done()])


@contextmanager
def open_engine(scheduler: str | None = None, workers: int | None = None,
                serial: bool = False) -> Iterator[Engine]:
    """An :class:`Engine` for the sweep (closed on exit, also on Ctrl-C)."""
    if serial:
        yield Engine("serial", 1)
        return
    need_dask()
    from distributed import Client

    if scheduler is None:
        from distributed import LocalCluster

        n = workers or os.cpu_count() or 1
        try:
            import bokeh  # noqa: F401 - the dashboard needs it

            dash: str | None = "127.0.0.1:8787"
        except ImportError:
            dash = None
        with warnings.catch_warnings():  # port 8787 taken: Dask picks another, said below
            warnings.filterwarnings("ignore", message=".*already in use")
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address=dash,
                                   silence_logs=logging.ERROR)
        try:
            client = Client(cluster)
            try:
                eng = Engine("local", n, client, cluster.scheduler_address,
                             client.dashboard_link if dash else None)
                if dash is None:
                    eng.notes.append("no dashboard: it needs bokeh (pip install bokeh)")
                yield eng
            finally:
                client.close()
        finally:
            cluster.close()
        return
    try:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
    except (OSError, TimeoutError, ValueError) as exc:
        raise UserError(f"--scheduler {scheduler}: cannot connect ({type(exc).__name__}: "
                        f"{exc})") from None
    try:
        try:
            client.wait_for_workers(1, timeout=WORKERS_TIMEOUT_S)
        except (TimeoutError, OSError) as exc:
            raise UserError(f"--scheduler {scheduler}: no worker joined within "
                            f"{WORKERS_TIMEOUT_S:g} s ({type(exc).__name__})") from None
        eng = Engine("scheduler", _n_threads(client), client, scheduler,
                     _dashboard(client))
        _check_workers(eng)
        yield eng
    finally:
        client.close()


def _n_threads(client: Any) -> int:
    info = client.scheduler_info()
    return max(1, sum(int(w.get("nthreads", 1)) for w in info.get("workers", {}).values()))


def _dashboard(client: Any) -> str | None:
    try:
        services = client.scheduler_info().get("services", {})
    except Exception:  # noqa: BLE001
        return None
    return client.dashboard_link if "dashboard" in services else None


def _check_workers(eng: Engine) -> None:
    """Every worker must run this yachtsim (else results would mix versions)."""
    mine = worker_info()
    try:
        theirs = eng.client.run(worker_info)
    except Exception as exc:  # noqa: BLE001 - e.g. yachtsim not installed on a worker
        raise UserError(f"--scheduler {eng.address}: the workers cannot run yachtsim "
                        f"({type(exc).__name__}: {exc}); install yachtsim {mine['yachtsim']} "
                        "on every worker") from None
    for addr, info in sorted(theirs.items()):
        if info.get("yachtsim") != mine["yachtsim"]:
            raise UserError(f"--scheduler {eng.address}: worker {addr} runs yachtsim "
                            f"{info.get('yachtsim')}, this is {mine['yachtsim']}; install one "
                            "version everywhere")
        for lib in ("numpy", "scipy"):
            if info.get(lib) != mine[lib]:
                eng.notes.append(f"worker {addr} has {lib} {info.get(lib)} (here "
                                 f"{mine[lib]}): results may differ in the last digits")


def run_sweep(engine: Engine, task: str, options: dict[str, Any], variants: list[Any],
              done: dict[int, dict[str, Any]], *, chunk: int | None = None,
              on_chunk: Callable[[list[dict[str, Any]]], None] | None = None,
              progress: Progress | None = None) -> dict[int, dict[str, Any]]:
    """Run every variant not in ``done`` (journaled outcomes by index); return all outcomes
    by index. ``on_chunk`` gets each finished chunk (the journal writes it)."""
    out = dict(done)
    todo = [v for v in variants if v.index not in out]
    size = chunk or auto_chunk(len(todo), engine.workers)
    total = len(variants)
    failed = sum(1 for o in out.values() if o["status"] != "ok")
    if progress is not None:
        progress(len(out), total, failed)
    for outcomes in engine.run(task, options, chunks_of(todo, size)):
        if on_chunk is not None:
            on_chunk(outcomes)
        for o in outcomes:
            out[int(o["index"])] = o
            failed += o["status"] != "ok"
        if progress is not None:
            progress(len(out), total, failed)
    return out
