"""``pnrd-formal experiment planners``: every planner on every instance, resumable, local or Dask."""

from __future__ import annotations

import argparse

from pnrd_formal.errors import InputError
from pnrd_formal.quote import quote

from pnrd_formal.cli.common import int_in, name_list, print_json, timeout_seconds
from pnrd_formal.limits import MAX_RANDOM_BLOCKS, MAX_RANDOM_INSTANCES, MAX_WORKERS


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("planners", help="run planners on an instance set (resumable CSV, plots, table)",
                       description="Run every planner on every instance. Rows are appended to OUT/results.csv "
                                   "as runs finish; re-running the same command resumes without redoing rows.")
    p.add_argument("--instances", metavar="DIR|random:N:COUNT:SEED",
                   help="blocks instances: a folder of PDDL problems (e.g. the IPC-2000 set) or uniform random ones")
    p.add_argument("--tasks", metavar="DIR", help="general PDDL tasks: a folder with domain.pddl and problems, or a "
                                                 "folder of such folders (docs/bridge.md)")
    p.add_argument("--nets", metavar="DIR", help="net questions: <model>/model.pnml with MCC property files")
    p.add_argument("--examinations", type=name_list, default=["ReachabilityFireability", "ReachabilityDeadlock"],
                   help="with --nets: property files to read (default ReachabilityFireability,ReachabilityDeadlock)")
    p.add_argument("--per-model", type=int_in(1, 10**6, "--per-model"), metavar="K",
                   help="with --nets: the first K properties of each file")
    p.add_argument("--bound", type=int_in(1, 10**6, "--bound"), metavar="K",
                   help="with --nets: tokens a place the planners' encoding assumes when the checker proves no bound")
    p.add_argument("--planners", type=name_list, default=["bfs"],
                   help="comma-separated entrants: planner names and the checker's methods check:auto, "
                        "check:explicit, check:parikh, check:best-first, check:walk, check:state-equation, check:bmc, check:induction "
                        "(default: bfs)")
    p.add_argument("--timeout", type=timeout_seconds, default=60.0, help="seconds per run (default 60, at most a week)")
    p.add_argument("--max-blocks", type=int_in(1, 10**9, "--max-blocks"), default=MAX_RANDOM_BLOCKS, metavar="N",
                   help=f"refuse instances of more than N blocks (default {MAX_RANDOM_BLOCKS:,}; docs/limits.md)")
    p.add_argument("--max-instances", type=int_in(1, 10**9, "--max-instances"), default=MAX_RANDOM_INSTANCES,
                   metavar="N", help=f"refuse more than N instances (default {MAX_RANDOM_INSTANCES:,})")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (results.csv, plots, summary.md)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler address (default: local processes)")
    p.add_argument("--workers", type=int_in(1, MAX_WORKERS, "--workers"), help="local worker processes (default: one per core)")
    p.add_argument("--json", action="store_true", help="print the per-planner table as JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from pnrd_formal.experiments.instances import load_instances
    from pnrd_formal.experiments.planners import run_planner_experiment, summarise, write_report

    from pnrd_formal.experiments.planners import entrant_names
    from pnrd_formal.experiments.tasks import load_nets, load_tasks
    from pnrd_formal.fileio import check_output_dir

    planners = args.planners
    names = entrant_names()
    for name in planners:  # before any instance is drawn or any file made
        if name not in names:
            raise InputError(f"unknown planner {quote(name)} (choose from {', '.join(names)})", where="--planners")
    if not (args.instances or args.tasks or args.nets):
        raise InputError("give --instances, --tasks or --nets", where="experiment planners")
    out = check_output_dir(args.out, what="--out")
    instances: list = []
    if args.instances:
        instances += load_instances(args.instances, max_blocks=args.max_blocks, max_instances=args.max_instances)
    if args.tasks:
        instances += load_tasks(args.tasks, max_instances=args.max_instances)
    if args.nets:
        instances += load_nets(args.nets, args.examinations, max_instances=args.max_instances,
                               per_model=args.per_model, bound=args.bound)
    title = " + ".join(x for x in (args.instances, args.tasks, args.nets) if x)
    run_ = run_planner_experiment(instances, planners, args.timeout, out, scheduler=args.scheduler,
                                  workers=args.workers, progress=not args.json)
    names = {i.name for i in instances}
    rows = [r for r in run_.rows if r["planner"] in planners and r["instance"] in names]
    written = write_report(rows, planners, out, title)
    table = summarise(rows, planners)
    if args.json:
        from pnrd_formal.schemas import document

        print_json(document("experiment planners", ran=run_.ran, reused=run_.reused, planners=table,
                            files=[str(run_.csv_path), *(str(f) for f in written)]))
        return 0
    print(f"{len(instances)} instance(s) x {len(planners)} planner(s): ran {run_.ran}, reused {run_.reused} "
          f"from {run_.csv_path}")
    print(f"{'planner':<20} {'runs':>5} {'solved':>7} {'optimal':>8} {'no-plan':>8} {'invalid':>8} {'timeout':>8} "
          f"{'time(s)':>9}")
    for t in table:
        print(f"{t['planner']:<20} {t['runs']:>5} {t['solved']:>7} {t['optimal_proven']:>8} "
              f"{t['unsolvable_proven']:>8} {t['invalid']:>8} {t['timeouts']:>8} {t['seconds']:>9}")
    print("no-plan: proved with a re-checked certificate; a planner's own 'unsolvable' is counted in summary.md")
    print(f"report: {out / 'summary.md'}, plots: {out / 'coverage.png'}, {out / 'time.png'}")
    return 0
