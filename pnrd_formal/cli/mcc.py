"""``pnrd-formal mcc``: run one examination as the Model Checking Contest runs a tool, printing only its lines.

The examination, input folder and confinement come from the contest's environment
(``BK_EXAMINATION``, ``BK_INPUT``, ``BK_TIME_CONFINEMENT``, ``BK_MEMORY_CONFINEMENT``) or
from flags, which win. The work runs in a child process (``--worker``) whose lines are
relayed as they come; this process holds the confinement: at the time limit, or when the
child's memory (with its own children) passes the limit, it stops the child, so every answer
printed before stands and nothing arrives late. Memory is the tree's physical memory
(:func:`pnrd_formal.child.tree_pss`: the pages a forked solver child shares with the worker count
once), read as the cheaper RSS sum while that stays under the limit. The library decides
(:func:`pnrd_formal.check.contest.examine`); this module parses, confines and relays.
"""

from __future__ import annotations

import argparse
import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

from pnrd_formal.cli.common import positive_float, positive_int, print_json
from pnrd_formal.errors import InputError
from pnrd_formal.limits import MCC_MEMORY_MIB, MCC_TIME_LIMIT_S

#: seconds the child gets less than the time limit (its last answers must get through), and how often memory is read
_MARGIN_S = 1.0
_POLL_S = 0.02  # a fast allocation (a CTL fixpoint's arrays) passes the limit by less between two reads
#: the store's share of the memory limit left after the process's own baseline (the rest: formulas, solvers)
_STORE_SHARE = 0.85


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("mcc", help="run one Model Checking Contest examination as the contest does (BK_* variables)",
                       description="Run one examination of the Model Checking Contest on an instance folder "
                                   "(model.pnml and the examination's XML), under the contest's time and memory "
                                   "confinement, printing only the contest's lines: FORMULA <id> TRUE|FALSE|<n> "
                                   "TECHNIQUES ..., STATE_SPACE ..., CANNOT_COMPUTE, DO_NOT_COMPETE.")
    p.add_argument("--examination", metavar="NAME", help="StateSpace, ReachabilityDeadlock, QuasiLiveness, "
                   "StableMarking, Liveness, OneSafe, ReachabilityCardinality, ReachabilityFireability, UpperBounds, "
                   "CTLCardinality, CTLFireability, LTL* (default: $BK_EXAMINATION)")
    p.add_argument("--input", metavar="DIR", help="the instance folder (default: $BK_INPUT when it is a folder with "
                                                  "model.pnml, else the current folder)")
    p.add_argument("--time-limit", type=positive_float, metavar="S",
                   help=f"seconds for the whole run (default: $BK_TIME_CONFINEMENT, else {MCC_TIME_LIMIT_S:g})")
    p.add_argument("--max-memory", type=positive_int, metavar="MiB",
                   help=f"memory of the whole run (default: $BK_MEMORY_CONFINEMENT, else {MCC_MEMORY_MIB})")
    p.add_argument("--timeout", type=positive_float, metavar="S",
                   help="seconds per property (default: an even share of the time left, unused time passed on)")
    p.add_argument("--max-states", type=positive_int, metavar="N", help="most markings the explicit search stores")
    p.add_argument("--json", action="store_true", help="one JSON document with the lines, instead of the lines")
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--ready-fd", type=int, default=None, help=argparse.SUPPRESS)
    p.set_defaults(func=run)


def _env_number(name: str, value: str | None, kind: type, default: float) -> float:
    if value is None or value.strip() == "":
        return default
    from pnrd_formal.limits import MAX_MEM_MB, check_timeout

    if kind is float:
        return check_timeout(value.strip(), where=name)
    try:
        n = int(value.strip())
    except ValueError:
        raise InputError(f"{value.strip()[:40]!r} is not a whole number of MB", where=name) from None
    if n <= 0 or n > MAX_MEM_MB:
        raise InputError(f"{n} MB is not in 1..{int(MAX_MEM_MB)}", where=name)
    return n


def _settings(args: argparse.Namespace) -> tuple[str, Path, float, int]:
    exam = args.examination or os.environ.get("BK_EXAMINATION", "").strip()
    if not exam:
        raise InputError("no examination: give --examination NAME or set BK_EXAMINATION")
    from pnrd_formal.check.contest import EXAMINATIONS

    if exam not in EXAMINATIONS:
        raise InputError(f"unknown examination {exam!r} (the contest's: {', '.join(EXAMINATIONS)})",
                         where="--examination" if args.examination else "BK_EXAMINATION")
    if args.input:
        folder = Path(args.input)
        where = "--input"
    else:
        bk = os.environ.get("BK_INPUT", "")
        folder = Path(bk) if bk and (Path(bk) / "model.pnml").is_file() else Path.cwd()
        where = "the instance folder"
    if not folder.is_dir():
        raise InputError(f"{folder} is not a folder", where=where)
    if not (folder / "model.pnml").is_file():
        raise InputError(f"no model.pnml in {folder}", where=where)
    seconds = args.time_limit or _env_number("BK_TIME_CONFINEMENT", os.environ.get("BK_TIME_CONFINEMENT"), float,
                                             MCC_TIME_LIMIT_S)
    mib = args.max_memory or int(_env_number("BK_MEMORY_CONFINEMENT", os.environ.get("BK_MEMORY_CONFINEMENT"), int,
                                             MCC_MEMORY_MIB))
    if mib > 1 << 20:
        raise InputError(f"--max-memory {mib} MiB is over 1 TiB")
    return exam, folder, float(seconds), int(mib)


def run(args: argparse.Namespace) -> int:
    exam, folder, seconds, mib = _settings(args)
    if args.worker:
        return _work(args, exam, folder, seconds, mib)
    return _confine(args, exam, folder, seconds, mib)


def _confine(args: argparse.Namespace, exam: str, folder: Path, seconds: float, mib: int) -> int:
    from pnrd_formal.check.contest import EXAMINATIONS, is_coloured
    from pnrd_formal.child import tree_pss, tree_rss

    import psutil

    # the limit counts from this process's own start (its imports included), as the contest's clock does
    t0 = time.monotonic() - max(0.0, time.time() - psutil.Process().create_time())
    if EXAMINATIONS[exam] is None or is_coloured(folder):  # no worker for an examination not taken part in
        if args.json:
            from pnrd_formal.schemas import document

            print_json(document("mcc", examination=exam, input=str(folder), time_limit_s=seconds, max_memory_mib=mib,
                                lines=["DO_NOT_COMPETE"], seconds=round(time.monotonic() - t0, 6),
                                peak_memory_bytes=0, stopped=None))
        else:
            print("DO_NOT_COMPETE", flush=True)
        return 0
    hard = t0 + seconds
    cmd = [sys.executable, "-m", "pnrd_formal", "mcc", "--worker", "--examination", exam, "--input", str(folder),
           "--time-limit", repr(max(0.05, seconds - _MARGIN_S)), "--max-memory", str(mib)]
    if args.timeout:
        cmd += ["--timeout", repr(args.timeout)]
    if args.max_states:
        cmd += ["--max-states", str(args.max_states)]
    ready_r, ready_w = os.pipe()
    cmd += ["--ready-fd", str(ready_w)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, start_new_session=True, pass_fds=(ready_w,))
    os.close(ready_w)
    ready_at = None
    lines: list[str] = []
    stopped = ""
    buf = b""
    fd = proc.stdout.fileno()
    limit = mib << 20
    peak = 0
    while True:
        now = time.monotonic()
        if now >= hard:
            stopped = f"time limit ({seconds:g} s)"
            break
        ready, _, _ = select.select([fd] + ([ready_r] if ready_at is None else []), [], [], min(_POLL_S, hard - now))
        if ready_r in ready:
            os.read(ready_r, 16)
            ready_at = time.monotonic() - t0
        if fd in ready:
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                break
            buf += chunk
            *done, buf = buf.split(b"\n")
            for raw in done:
                line = raw.decode("utf-8", "replace").strip()
                if line:
                    lines.append(line)
                    if not args.json:
                        print(line, flush=True)
        rss = tree_rss(proc.pid)
        if rss > limit:  # RSS counts a forked child's pages shared with the worker twice: the physical figure decides
            rss = tree_pss(proc.pid)
        peak = max(peak, rss)
        if rss > limit:
            stopped = f"memory limit ({mib} MiB)"
            break
    if stopped:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    code = proc.wait()
    os.close(ready_r)
    if stopped and not any(line.startswith(("STATE_SPACE", "FORMULA", "CANNOT", "DO_NOT")) for line in lines):
        lines.append("CANNOT_COMPUTE")
        if not args.json:
            print("CANNOT_COMPUTE", flush=True)
    if args.json:
        from pnrd_formal.schemas import document

        print_json(document("mcc", examination=exam, input=str(folder), time_limit_s=seconds, max_memory_mib=mib,
                            lines=lines, seconds=round(time.monotonic() - t0, 6), peak_memory_bytes=peak,
                            stopped=stopped or None))
    if code == 2 and not stopped:
        return 2  # bad input: the worker printed its one line on stderr
    # one line for the log (the contest reads stdout only): what the start-up cost and how the run ended
    start = "not ready" if ready_at is None else f"ready after {ready_at:.2f} s"
    print(f"pnrd-formal mcc: {exam}: {start}; {len(lines)} line(s) in {time.monotonic() - t0:.2f} s"
          + (f"; stopped at the {stopped}" if stopped else ""), file=sys.stderr)
    return 0


def _work(args: argparse.Namespace, exam: str, folder: Path, seconds: float, mib: int) -> int:
    """The child: warm the kernels, size the store from what is left of the memory limit, answer."""
    import psutil

    from pnrd_formal.check import contest

    deadline = time.perf_counter() + seconds
    from pnrd_formal.check.methods import warm

    warm()  # numba and every compiled kernel: most of the baseline the store's share is taken from
    base = psutil.Process().memory_info().rss
    if args.ready_fd is not None:  # tell the confining process that the start-up is over
        os.write(args.ready_fd, b"r")
        os.close(args.ready_fd)
    store = max(16 << 20, int(((mib << 20) - base) * _STORE_SHARE))

    def emit(line: str) -> None:
        sys.stdout.write(line + "\n")
        sys.stdout.flush()

    contest.examine(folder, exam, deadline=deadline, max_bytes=store, max_states=args.max_states,
                    per_property=args.timeout, emit=emit)
    return 0
