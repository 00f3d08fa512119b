"""Run a function in a forked child with a hard deadline (planners and solver calls that may overrun their timeout).

Shared by the planner registry (isolated planners such as z3), the unified-planning engines, the
bridge's planners and the checker's Z3 methods. :func:`run_in_child` is the mechanism: the child
sends one value through a pipe; when none arrives within ``wait`` seconds the child is killed (by
``kill``, default SIGKILL of the process alone). :func:`run` is the checker's form of it: a
function's return value (or its exception) back from the child, the child's address space
capped, and every failure to answer a :class:`ChildFailed` with the reason, never a result.

Decision: ``fork`` rather than ``spawn``. A spawned child would re-import the toolkit and Z3
and unpickle the net (about a second on a contest model); a forked one starts in milliseconds
with the net already in memory.
"""

from __future__ import annotations

import multiprocessing
import os
import time
import traceback
from collections.abc import Callable, Sequence
from typing import Any

from pnrd_formal.limits import CHILD_GRACE_S


def run_in_child(target: Callable[..., None], args: Sequence[Any], *, wait: float,
                 kill: Callable[[Any], None] | None = None) -> tuple[Any | None, int | None]:
    """Fork, call ``target(conn, *args)``, return ``(value sent or None, child's exit code)``.

    ``wait`` must be a finite number of seconds (``poll`` overflows on 1e308 and hangs on inf).
    """
    import math

    if not (isinstance(wait, (int, float)) and math.isfinite(wait) and wait >= 0):
        raise ValueError(f"wait must be a finite number of seconds, got {wait!r}")
    ctx = multiprocessing.get_context("fork")
    recv, send = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=target, args=(send, *args), daemon=True)
    proc.start()
    send.close()
    got = None
    try:
        if recv.poll(wait):
            try:
                got = recv.recv()
            except EOFError:
                got = None
    finally:
        if proc.is_alive():
            (kill or (lambda p: p.kill()))(proc)
        proc.join()
        recv.close()
    return got, proc.exitcode


class ChildFailed(Exception):
    """The child gave no answer: killed at the deadline, out of memory, or crashed (the message says which)."""


def _address_space() -> int:
    """Bytes of virtual memory this process holds now (``/proc/self/statm``), or 0 where unknown."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return 0


def _answer(conn, fn: Callable[..., Any], args: tuple, kwargs: dict, max_bytes: int | None) -> None:
    """The child's side of :func:`run`: cap the address space, call ``fn``, send ("ok", value) or what went wrong."""
    try:
        if max_bytes is not None:
            import resource

            held = _address_space()
            if held:
                limit = held + max_bytes
                resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        result: tuple = ("ok", fn(*args, **kwargs))
    except MemoryError:
        result = ("memory", f"out of memory (limit {max_bytes:,} bytes above the parent's)")
    except BaseException as exc:  # noqa: BLE001 - every failure goes back to the parent as data
        result = ("raised", exc, "".join(traceback.format_exception_only(type(exc), exc)).strip())
    try:
        conn.send(result)
    except Exception as exc:  # noqa: BLE001 - an unpicklable value or exception: send its text
        conn.send(("raised", None, f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()
        os._exit(0)  # no atexit handlers, no flushing of the parent's inherited buffers


def run(fn: Callable[..., Any], *args: Any, deadline: float, max_bytes: int | None = None, **kwargs: Any) -> Any:
    """Return ``fn(*args, **kwargs)`` computed in a forked child, or raise :class:`ChildFailed`.

    The child is killed at ``deadline`` (a :func:`time.perf_counter` instant: the clock is
    system-wide on Linux, so parent and child agree) plus :data:`~pnrd_formal.limits.CHILD_GRACE_S`;
    its address space is what the parent held at the fork plus ``max_bytes`` (``RLIMIT_AS``), so
    an allocation past it fails in the child, never in the parent. An exception raised in the
    child is raised again here.
    """
    wait = max(0.0, deadline - time.perf_counter()) + CHILD_GRACE_S
    t0 = time.perf_counter()
    got, code = run_in_child(_answer, (fn, args, kwargs, max_bytes), wait=wait)
    if got is None:
        if time.perf_counter() - t0 >= wait:
            raise ChildFailed(f"killed at the deadline ({wait:.1f} s, grace included)")
        raise ChildFailed(f"the child ended without an answer (exit code {code}; out of memory or a crash in the "
                          "solver)")
    if got[0] == "ok":
        return got[1]
    if got[0] == "memory":
        raise ChildFailed(got[1])
    if isinstance(got[1], BaseException):
        raise got[1]
    raise ChildFailed(f"the child raised {got[2]}")


def _tree(pid: int) -> list:
    import psutil

    try:
        proc = psutil.Process(pid)
        return [proc, *proc.children(recursive=True)]
    except psutil.Error:
        return []


def tree_rss(pid: int) -> int:
    """Resident bytes of process ``pid`` and all its children (0 once it is gone): cheap, and never below
    :func:`tree_pss`; a forked child's pages shared with its parent count in both."""
    import psutil

    total = 0
    for p in _tree(pid):
        try:
            total += p.memory_info().rss
        except psutil.Error:
            pass
    return total


def _pss(p) -> int:
    """One process's proportional set size from ``/proc/<pid>/smaps_rollup`` (its RSS where that cannot be read)."""
    import psutil

    try:
        with open(f"/proc/{p.pid}/smaps_rollup") as fh:
            for line in fh:
                if line.startswith("Pss:"):
                    return int(line.split()[1]) << 10
    except (OSError, ValueError, IndexError):
        pass
    try:
        return p.memory_info().rss
    except psutil.Error:
        return 0


def tree_pss(pid: int) -> int:
    """Physical bytes process ``pid`` and all its children hold (0 once it is gone): each resident page shared by k
    processes counted 1/k, so the copy-on-write pages of a forked child (:func:`run`) count once, not once in the
    parent and again in the child as their RSS does. What a machine's memory limit sees; a confinement measures this."""
    return sum(_pss(p) for p in _tree(pid))
