"""Check a folder of models (``<model>/model.pnml`` + property files) in parallel, locally or on Dask.

The MCC lays its inputs out as one folder per model instance holding ``model.pnml`` and one
XML file per examination (``ReachabilityCardinality.xml``...). Each model is one task: its
net is read once and its properties share one exploration. Tasks run in local processes, or
on a Dask cluster when a scheduler address is given (dask imported here only, lazily). A
model whose files are bad gives a row with the one-line error; the others still run.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from pnrd_formal.errors import InputError, PnrdFormalError
from pnrd_formal.limits import MAX_MODELS


def find_models(folder: str | os.PathLike, pattern: str = "*.xml") -> list[tuple[str, str, tuple[str, ...]]]:
    """Return ``(model, model.pnml, property files)`` for every sub-folder that holds a ``model.pnml``."""
    root = Path(folder)
    if not root.is_dir():
        raise InputError("is not a folder", where=f"--folder {root}")
    out = []
    for n, sub in enumerate(sorted(p for p in root.iterdir() if p.is_dir())):
        if n >= MAX_MODELS:
            raise InputError(f"more than {MAX_MODELS} model folders", where=f"--folder {root}")
        net = sub / "model.pnml"
        if net.is_file():
            props = tuple(str(p) for p in sorted(sub.glob(pattern)) if p.is_file())
            out.append((sub.name, str(net), props))
    if not out:
        raise InputError("holds no <model>/model.pnml", where=f"--folder {root}")
    return out


def check_model(model: str, net_path: str, property_files: tuple[str, ...], method: str, timeout: float,
                max_states: int | None, max_bytes: int | None) -> dict[str, Any]:
    """Check every property file of one model; return plain data (picklable for processes and Dask)."""
    from pnrd_formal.check.methods import warm
    from pnrd_formal.check.portfolio import check_properties
    from pnrd_formal.check.properties import read_properties
    from pnrd_formal.pnml import read_pnml

    warm()  # each process (a local job, a Dask worker) loads the compiled kernels before any property's clock
    try:
        started = time.perf_counter()  # reading the net counts against the first file's properties, as in check
        net = read_pnml(net_path)
        rows = []
        for f in property_files:
            props = read_properties(f)
            for r in check_properties(net, props, method=method, timeout=timeout, max_states=max_states,
                                      max_bytes=max_bytes, started=started, total=timeout):
                rows.append({"model": model, "file": Path(f).name, **r.to_json()})
            started = None  # the next file's clock starts when it does
        return {"model": model, "error": "", "results": rows}
    except PnrdFormalError as exc:
        return {"model": model, "error": str(exc).replace("\n", " "), "results": []}


def run_folder(folder: str | os.PathLike, *, method: str, timeout: float, jobs: int = 1, scheduler: str | None = None,
               pattern: str = "*.xml", max_states: int | None = None, max_bytes: int | None = None,
               progress: Callable[[int, int, dict[str, Any]], None] | None = None) -> list[dict[str, Any]]:
    """Check every model of ``folder``; results in folder order, whatever order the tasks finished in."""
    models = find_models(folder, pattern)
    args = [(m, n, p, method, timeout, max_states, max_bytes) for m, n, p in models]
    done: dict[str, dict[str, Any]] = {}
    for k, out in enumerate(_execute(args, jobs, scheduler), 1):
        done[out["model"]] = out
        if progress is not None:
            progress(k, len(args), out)
    return [done[m] for m, _, _ in models]


def _execute(args: list[tuple], jobs: int, scheduler: str | None) -> Iterator[dict[str, Any]]:
    if scheduler:
        try:
            from distributed import Client, as_completed as dask_completed
        except ImportError:
            raise InputError("--scheduler needs dask.distributed (pip install 'pnrd-formal[cluster]')") from None
        try:
            client = Client(scheduler, timeout=10)
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"cannot reach the Dask scheduler: {exc}", where=f"--scheduler {scheduler}") from None
        try:
            futures = [client.submit(check_model, *a, pure=False) for a in args]
            for fut in dask_completed(futures):
                yield fut.result()
        finally:
            client.close()
        return
    if jobs <= 1 or len(args) == 1:
        for a in args:
            yield check_model(*a)
        return
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(check_model, *a) for a in args]
        for fut in as_completed(futures):
            yield fut.result()
