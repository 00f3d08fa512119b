"""``pnrd-formal check --net FILE.pnml --properties FILE.xml``: answer MCC reachability properties.

Also ``--state-space`` (the MCC StateSpace examination) and ``--folder DIR`` (every
``<model>/model.pnml`` with its property files, in parallel processes or on Dask). The
library (:mod:`pnrd_formal.check`) decides; this module parses, calls and formats.
"""

from __future__ import annotations

import argparse
import sys
import time

from pnrd_formal.cli.common import positive_int, print_json, timeout_seconds
from pnrd_formal.errors import InputError


def register(sub: argparse._SubParsersAction) -> None:
    from pnrd_formal.check.methods import CHOICES

    p = sub.add_parser("check", help="answer MCC reachability properties (EF/AG) of any P/T net, with evidence",
                       description="Answer the Model Checking Contest's reachability properties (EF and AG over "
                                   "token counts, fireability, deadlock) on a PNML net: TRUE/FALSE with evidence "
                                   "re-checked (a replayed firing sequence, an exact certificate, a re-checked "
                                   "invariant, a complete exploration) or UNKNOWN with the reason.")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--net", metavar="FILE.pnml", help="the net (PNML P/T net)")
    src.add_argument("--folder", metavar="DIR", help="a folder of <model>/model.pnml with property files beside")
    # the bridge (docs/bridge.md): a planning task's goal on its net; a net's EF properties by a planner
    src.add_argument("--domain", metavar="D.pddl", help="a PDDL domain (with --problem): is there a plan? (the goal "
                                                        "on the task's net; a TRUE's trace is a validated plan)")
    p.add_argument("--problem", metavar="P.pddl", help="the PDDL problem (with --domain)")
    p.add_argument("--planner", metavar="NAME", help="with --net --properties: answer the EF/AG properties with "
                                                     "this planner on the net's PDDL encoding (plans replayed as "
                                                     "witnesses): pyperplan, fast-downward, fast-downward-opt, "
                                                     "symk-opt")
    p.add_argument("--bound", type=positive_int, metavar="K", help="with --planner: the token bound the PDDL "
                                                                   "encoding assumes when none is proved")
    p.add_argument("--max-ground", type=positive_int, metavar="N", help="with --domain: refuse a task that could "
                                                                        "ground into more than N actions")
    p.add_argument("--max-nodes", type=positive_int, metavar="N", help="with --domain: refuse a net of more than "
                                                                       "N places + transitions")
    p.add_argument("--properties", metavar="FILE.xml", help="MCC property-set file (with --net)")
    p.add_argument("--state-space", action="store_true", help="report the StateSpace examination instead")
    p.add_argument("--method", choices=CHOICES, default="auto", help="auto (portfolio, default) or one method")
    p.add_argument("--timeout", type=timeout_seconds, default=60.0, metavar="S",
                   help="seconds for the whole command, reading the files included (default 60): the properties "
                        "share it, each the time left over the properties left; with --folder, per property file "
                        "of a model; with --state-space, the enumeration")
    p.add_argument("--max-states", type=positive_int, default=None, metavar="N",
                   help="most markings the explicit search stores (default 20,000,000)")
    p.add_argument("--max-memory", type=positive_int, default=1024, metavar="MiB",
                   help="memory of the explicit search's store and table (default 1024 MiB)")
    p.add_argument("--format", choices=("text", "mcc"), default="text", help="text rows (default) or MCC lines")
    p.add_argument("--json", action="store_true", help="one JSON record per property")
    p.add_argument("--html", metavar="FILE", help="with --net --properties: also write a page of the verdicts, "
                                                 "witness traces replayed and drawn on the net (docs/draw.md)")
    p.add_argument("--jobs", type=positive_int, default=1, metavar="N", help="local processes for --folder")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler for --folder (pip install "
                                                          "'pnrd-formal[cluster]')")
    p.add_argument("--pattern", default="*.xml", metavar="GLOB", help="property files in each model folder")
    p.set_defaults(func=run)


def _max_bytes(args: argparse.Namespace) -> int:
    if args.max_memory > 1 << 20:
        raise InputError(f"--max-memory {args.max_memory} MiB is over 1 TiB")
    return args.max_memory << 20


def _evidence_text(rec: dict) -> str:
    ev = rec["evidence"]
    if rec["verdict"] == "UNKNOWN":
        return rec["reason"]
    text = ev["summary"]
    if ev["trace"]:
        shown = " ".join(ev["trace"][:12]) + (" ..." if len(ev["trace"]) > 12 else "")
        text += f": {shown}"
    return text


def _mcc_line(rec: dict) -> str:
    from pnrd_formal.check.contest import formula_line

    return formula_line(rec)


def _verdict_text(rec: dict) -> str:
    if rec["verdict"] == "VALUE":
        return str(rec["value"])
    return rec["verdict"]


def _print_rows(records: list[dict], fmt: str) -> None:
    if fmt == "mcc":
        for r in records:
            print(_mcc_line(r))
        return
    width = max([len(r["id"]) for r in records] + [2])
    for r in records:
        print(f"{r['id']:<{width}}  {_verdict_text(r):<7}  {r['method']:<20}  {r['seconds']:8.3f} s  "
              f"{_evidence_text(r)}")


def run(args: argparse.Namespace) -> int:
    from pnrd_formal.check.methods import warm
    from pnrd_formal.fileio import check_regular_file

    if args.html and (args.folder or args.state_space):
        raise InputError("--html is for --net with --properties", where="--html")
    for path, what in ((args.net, "PNML file"), (args.properties, "property file")):
        if path is not None:  # a name that is no file is refused before the kernels load (or compile)
            check_regular_file(path, what=what)
    # Decision: bad input is refused before the compiled kernels load, so it is one line even on a first
    # run that compiles them; the kernels' load stays outside every property's clock (docs/check.md).
    if args.folder:
        from pnrd_formal.check.batch import find_models

        if args.properties or args.state_space:
            raise InputError("--folder takes its property files from each model folder "
                             "(no --properties/--state-space)")
        find_models(args.folder, args.pattern)  # the folder checked (and refused) before the kernels load
        warm()
        return _run_folder(args)
    if args.domain or args.planner or args.problem:
        from pnrd_formal.cli.check_bridge import run_bridge

        warm()
        return run_bridge(args, _print_rows, _max_bytes)
    from pnrd_formal.pnml import read_pnml

    if args.state_space:
        if args.properties:
            raise InputError("--state-space takes no --properties")
        from pnrd_formal.check.explicit import state_space
        from pnrd_formal.limits import CHECK_MAX_STATES as MAX_STATES

        net = read_pnml(args.net)
        warm()
        res = state_space(net, timeout=args.timeout, max_states=args.max_states or MAX_STATES,
                          max_bytes=_max_bytes(args))
        if args.json:
            from pnrd_formal.schemas import document

            print_json(document("check", state_space=res.to_json()))
        elif args.format == "mcc":
            from pnrd_formal.check.contest import state_space_lines

            for line in state_space_lines(res.to_json()):
                print(line)
        elif res.complete:
            print(f"{net.name}: {res.states:,} states, {res.transitions:,} transitions, at most "
                  f"{res.max_tokens_in_place:,} token(s) in one place and {res.max_tokens_in_marking:,} in one "
                  f"marking ({res.seconds:.3f} s, {res.memory_bytes / 2**20:.1f} MiB)")
        else:
            lb = res.lower_bounds
            print(f"{net.name}: state space {res.reason}; at least {lb.states:,} state(s), {lb.transitions:,} "
                  f"transition(s), {lb.max_tokens_in_place:,} token(s) in one place and {lb.max_tokens_in_marking:,} "
                  "in one marking (lower bounds from the markings stored)")
        return 0
    if not args.properties:
        raise InputError("check --net needs --properties FILE.xml (or --state-space)")
    if args.html:
        from pnrd_formal.cli.draw import check_output_folder

        check_output_folder(args.html, "--html")
    from pnrd_formal.check.portfolio import check_properties
    from pnrd_formal.check.properties import read_properties

    started = time.perf_counter()  # the files are read within the properties' time
    props = read_properties(args.properties)  # the file is checked whole before any work
    net = read_pnml(args.net)
    started += warm()  # the kernels' load (or first compile) is not part of any property's time
    show = not args.json and sys.stderr.isatty()

    def progress(r) -> None:
        if show:
            sys.stderr.write(f"\r{r.id}: {r.verdict.value} ")
            sys.stderr.flush()

    results = check_properties(net, props, method=args.method, timeout=args.timeout, max_states=args.max_states,
                               max_bytes=_max_bytes(args), started=started, total=args.timeout, progress=progress)
    if show:
        sys.stderr.write("\r\033[K")
    records = [r.to_json() for r in results]
    if args.html:
        from pnrd_formal.cli.common import write_text_atomic
        from pnrd_formal.draw.report_page import verdicts_page

        write_text_atomic(args.html, verdicts_page(f"check {net.name}", records, net=net,
                                                   subtitle=f"pnrd-formal check --properties {args.properties}"))
    if args.json:
        from pnrd_formal.schemas import document

        print_json(document("check", results=records))
    else:
        _print_rows(records, args.format)
    return 0


def _run_folder(args: argparse.Namespace) -> int:
    from pnrd_formal.check.batch import run_folder

    def progress(k: int, n: int, out: dict) -> None:
        answered = sum(r["verdict"] != "UNKNOWN" for r in out["results"])
        note = f"error: {out['error']}" if out["error"] else f"{answered}/{len(out['results'])} answered"
        sys.stderr.write(f"[{k}/{n}] {out['model']}: {note}\n")
        sys.stderr.flush()

    outs = run_folder(args.folder, method=args.method, timeout=args.timeout, jobs=args.jobs, scheduler=args.scheduler,
                      pattern=args.pattern, max_states=args.max_states, max_bytes=_max_bytes(args),
                      progress=None if args.json else progress)
    records = [r for o in outs for r in o["results"]]
    if args.json:
        from pnrd_formal.schemas import document

        print_json(document("check", models=[{"model": o["model"], "error": o["error"]} for o in outs],
                            results=records))
        return 0
    for o in outs:
        if o["error"]:
            print(f"{o['model']}: error: {o['error']}")
    if records:
        _print_rows(records, args.format)
    return 0
