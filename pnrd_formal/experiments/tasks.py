"""General instances for the planner experiment: PDDL tasks and nets' properties; the checker as entrants.

Beside the blocks instances (:mod:`pnrd_formal.experiments.instances`), ``experiment planners``
takes

* **PDDL tasks** (``--tasks DIR``): a folder holding ``domain.pddl`` (or ``domain-<p>.pddl``
  beside ``<p>.pddl``) and problems, or a folder of such folders (the competition layout);
* **net questions** (``--nets DIR``): ``<model>/model.pnml`` with MCC property files (the contest's
  layout); each EF/AG property is one instance, asking whether its target is reachable, and
  ``ReachabilityDeadlock`` adds the question EF deadlock.

Entrants are the planners of the registry and the checker's methods, ``check:auto``,
``check:explicit``, ``check:best-first``, ``check:walk``, ``check:state-equation``, ``check:bmc``,
``check:induction`` (every method of the checker's registry).
Both sides answer every instance kind across the bridge: the checker on a task's net, a planner on
a net's PDDL (or on the 4op encoding of a blocks instance). Every row's ``valid`` is a re-check by
a second path: a plan validated by unified-planning against the user's own domain (or by
pyperplan's grounding when unified-planning cannot read it; when neither can, replayed on the task's net), a witness replayed on the
kernel, a FALSE's certificate re-checked by the checker; a planner's "unsolvable" has nothing to
re-check, so its ``valid`` stays empty.
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pnrd_formal.errors import InputError

from pnrd_formal.check.methods import CHOICES as _CHECK_METHODS

#: the checker's methods as experiment entrants (its registry's choices: the portfolio, then every method)
CHECK_ENTRANTS = tuple(f"check:{m}" for m in _CHECK_METHODS)

#: checker methods whose witnesses are shortest (breadth first; BMC deepens one step at a time)
SHORTEST = {"explicit", "bmc"}

#: seconds past the budget before a checker entrant's child is killed (Z3 may overrun its own limit)
GRACE = 2.0


@dataclass(frozen=True)
class TaskInstance:
    """A PDDL task: its domain and problem files."""

    name: str
    domain: str
    problem: str

    @property
    def n(self) -> str:
        return ""


@dataclass(frozen=True)
class NetInstance:
    """One reachability question of a net: is the target of property ``prop`` (an id in ``properties``) reachable?"""

    name: str
    net: str
    properties: str
    prop: str
    #: a bound to assume when the checker proves none (the contest's OneSafe verdict, say)
    bound: int | None = None

    @property
    def n(self) -> str:
        return ""


def _natural(path: Path) -> list:
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", path.name)]


def load_tasks(folder: str, *, max_instances: int) -> list[TaskInstance]:
    """Every problem of a task folder, or of its sub-folders (one domain each), in natural order."""
    root = Path(folder)
    if not root.is_dir():
        raise InputError("not a folder", where=f"--tasks {folder}")
    dirs = [root] if any(root.glob("domain*.pddl")) else sorted((d for d in root.iterdir() if d.is_dir()),
                                                               key=_natural)
    out = []
    for d in dirs:
        for p in sorted(d.glob("*.pddl"), key=_natural):
            if p.name.lower().startswith("domain"):
                continue
            dom = d / f"domain-{p.name}" if (d / f"domain-{p.name}").is_file() else d / "domain.pddl"
            if not dom.is_file():
                continue
            out.append(TaskInstance(f"{d.name}/{p.stem}", str(dom), str(p)))
            if len(out) > max_instances:
                raise InputError(f"holds over {max_instances:,} problems (--max-instances)", where=f"--tasks {folder}")
    if not out:
        raise InputError("holds no domain with problems", where=f"--tasks {folder}")
    return out


DEADLOCK = "ReachabilityDeadlock"


def load_nets(folder: str, examinations: list[str], *, max_instances: int, per_model: int | None = None,
              bound: int | None = None) -> list[NetInstance]:
    """One instance per supported property of the given examinations, per ``<model>/model.pnml``.

    ``ReachabilityDeadlock`` is the question EF deadlock (written beside the model as
    ``ReachabilityDeadlock.xml`` when the folder does not hold one). ``per_model`` keeps the first
    properties of each file.
    """
    from pnrd_formal.check.batch import find_models
    from pnrd_formal.check.properties import read_properties

    out = []
    for model, net, _ in find_models(folder, pattern="*.xml"):
        for ex in examinations:
            path = Path(net).parent / f"{ex}.xml"
            if ex == DEADLOCK and not path.is_file():
                path.write_text(deadlock_properties(model))
            if not path.is_file():
                continue
            props = [p for p in read_properties(path) if p.formula is not None][:per_model]
            for p in props:
                out.append(NetInstance(f"{model}/{p.id.removeprefix(model + '-')}", net, str(path), p.id, bound))
                if len(out) > max_instances:
                    raise InputError(f"over {max_instances:,} properties (--max-instances)", where=f"--nets {folder}")
    if not out:
        raise InputError(f"holds no model with a property of {', '.join(examinations)}", where=f"--nets {folder}")
    return out


def deadlock_properties(model: str) -> str:
    """The contest's ReachabilityDeadlock question, EF deadlock, as a property file."""
    from pnrd_formal.check.formula import Deadlock, Formula, Quantifier
    from pnrd_formal.check.properties import Property, write_properties

    return write_properties([Property(f"{model}-{DEADLOCK}", Formula(Quantifier.EF, Deadlock()),
                                      "some reachable marking enables no transition")])


def row(instance: str, blocks: Any, planner: str, timeout: float, status: str, moves: Any, seconds: float,
        valid: Any, message: str) -> dict[str, Any]:
    """A CSV row of the experiment (its FIELDS)."""
    import os
    import socket

    return {"instance": instance, "blocks": blocks, "planner": planner, "timeout": timeout, "status": status,
            "moves": "" if moves is None else moves, "seconds": f"{seconds:.6f}", "valid": valid,
            "message": " ".join(str(message).split())[:300], "worker": socket.gethostname() + f":{os.getpid()}"}


# -- the checker as an entrant ---------------------------------------------------------------------


def _warm_checker() -> None:
    """Load the explicit engine's compiled kernels in this process, before any clock starts (children inherit them)."""
    from pnrd_formal.check.explicit import _warm

    _warm()


def _check_child(conn, net, prop, method: str, timeout: float) -> None:
    from pnrd_formal.check.portfolio import Session, check_property

    try:
        conn.send(check_property(Session(net), prop, method=method, timeout=timeout))
    except BaseException as exc:  # noqa: BLE001 - reported as the row's error
        conn.send(f"{type(exc).__name__}: {exc}")
    finally:
        conn.close()


def _run_check(net, prop, method: str, timeout: float):
    """The checker's answer in a forked child, killed after the budget plus GRACE: (result or None, message)."""
    from pnrd_formal.child import run_in_child

    got, _ = run_in_child(_check_child, (net, prop, method, timeout), wait=timeout + GRACE)
    if got is None:
        return None, f"killed after {timeout:g}s (+{GRACE:g}s grace)"
    if isinstance(got, str):
        return None, got
    return got, ""


def check_on_task(inst: TaskInstance, entrant: str, timeout: float) -> dict[str, Any]:
    """A checker method on a task's net: TRUE is a plan (validated), FALSE a certificate that none exists."""
    from pnrd_formal.bridge.answers import build
    from pnrd_formal.bridge.plans import firing_to_plan, validate
    from pnrd_formal.check.result import Verdict

    method = entrant.split(":", 1)[1]
    _warm_checker()
    t0 = time.perf_counter()
    dtext, ptext, tn = build(inst.domain, inst.problem)
    res, why = _run_check(tn.net, tn.prop, method, max(timeout - (time.perf_counter() - t0), 0.01))
    seconds = time.perf_counter() - t0
    if res is None:
        status = "timeout" if why.startswith("killed") else "error"
        return row(inst.name, "", entrant, timeout, status, None, seconds, "", why)
    if res.verdict == Verdict.FALSE:
        return row(inst.name, "", entrant, timeout, "unsolvable-proven", None, seconds, True,
                   f"{res.method}: {res.evidence.summary}")
    if res.verdict == Verdict.UNKNOWN:
        status = "timeout" if "time limit" in res.reason else "unknown"
        return row(inst.name, "", entrant, timeout, status, None, seconds, "", res.reason)
    steps = firing_to_plan(tn, res.evidence.trace)
    ok, note = validate(dtext, ptext, steps)
    if ok is None:  # unified-planning cannot read the domain: the witness was replayed on the net, say so
        ok, note = True, f"replayed on the task's net; {note}"
    shortest = res.method in SHORTEST and not tn.task.metric
    return row(inst.name, "", entrant, timeout, "optimal-proven" if shortest else "solved", len(steps), seconds, ok,
               f"{res.method}: {len(steps)} actions" + ("" if ok else f"; {note}"))


def _net_question(inst: NetInstance):
    from pnrd_formal.check.properties import read_properties
    from pnrd_formal.pnml import read_pnml

    net = read_pnml(inst.net)
    prop = next((p for p in read_properties(inst.properties) if p.id == inst.prop), None)
    if prop is None or prop.formula is None:
        raise InputError(f"no supported property {inst.prop!r}", where=inst.properties)
    return net, prop


def check_on_net(inst: NetInstance, entrant: str, timeout: float) -> dict[str, Any]:
    """A checker method on one net question (is the target reachable?)."""
    from pnrd_formal.check.formula import Formula, Quantifier
    from pnrd_formal.check.properties import Property
    from pnrd_formal.check.result import Verdict

    method = entrant.split(":", 1)[1]
    _warm_checker()
    t0 = time.perf_counter()
    net, prop = _net_question(inst)
    reach = Property(prop.id, Formula(Quantifier.EF, prop.formula.target))
    res, why = _run_check(net, reach, method, timeout)
    seconds = time.perf_counter() - t0
    if res is None:
        return row(inst.name, "", entrant, timeout, "timeout" if why.startswith("killed") else "error", None,
                   seconds, "", why)
    if res.verdict == Verdict.FALSE:
        return row(inst.name, "", entrant, timeout, "unsolvable-proven", None, seconds, True,
                   f"{res.method}: {res.evidence.summary}")
    if res.verdict == Verdict.UNKNOWN:
        return row(inst.name, "", entrant, timeout, "timeout" if "time limit" in res.reason else "unknown", None,
                   seconds, "", res.reason)
    n = len(res.evidence.trace)
    return row(inst.name, "", entrant, timeout, "optimal-proven" if res.method in SHORTEST else "solved", n, seconds,
               True, f"{res.method}: witness of {n} firings, replayed on the kernel")


# -- planners across the bridge --------------------------------------------------------------------


def _planner_status(planner: str, status: str) -> str:
    from pnrd_formal.bridge.planners import ENGINES, STATUS

    value = STATUS.get(status, "error")
    if value == "solved" and ENGINES[planner][2]:
        return "optimal-proven"
    if value == "unsolvable-proven" and not ENGINES[planner][2]:
        return "unknown"  # a satisficing engine's "unsolvable" is complete search only for some configurations
    return value


def planner_on_task(inst: TaskInstance, planner: str, timeout: float) -> dict[str, Any]:
    """A unified-planning engine on the task's own PDDL; its plan validated against the user's domain."""
    from pnrd_formal.bridge.planners import ENGINES, engine_available, solve_pddl
    from pnrd_formal.bridge.plans import validate
    from pnrd_formal.fileio import read_text

    if planner not in ENGINES:
        return row(inst.name, "", planner, timeout, "unavailable", None, 0.0, "",
                   "a blocks-world planner: not applicable to a general PDDL task")
    ok, why = engine_available(planner)
    if not ok:
        return row(inst.name, "", planner, timeout, "unavailable", None, 0.0, "", why)
    dtext, ptext = read_text(inst.domain, what="PDDL domain"), read_text(inst.problem, what="PDDL problem")
    got, seconds = solve_pddl(planner, dtext, ptext, timeout=timeout)
    if got is None:
        return row(inst.name, "", planner, timeout, "timeout" if seconds >= timeout else "error", None, seconds, "",
                   f"killed after {timeout:g}s" if seconds >= timeout else "engine process died")
    status_name, actions, log = got
    if status_name == "EXCEPTION":
        return row(inst.name, "", planner, timeout, "error", None, seconds, "", log)
    status = _planner_status(planner, status_name)
    if status not in ("solved", "optimal-proven"):
        word = " (the engine's word: no certificate to re-check)" if status == "unsolvable-proven" else ""
        return row(inst.name, "", planner, timeout, status, None, seconds, "", f"{status_name}{word}")
    cost_note = ""
    if status == "optimal-proven" and re.search(r":metric", ptext, re.I):
        # optimal in total-cost, which is not the length the table compares
        status, cost_note = "solved", "; optimal in cost (the task minimises total-cost), not in length"
    steps = [(n.lower(), tuple(a.lower() for a in args)) for n, args in actions]
    valid, note = validate(dtext, ptext, steps)
    if valid is None:
        valid, note = _replay_on_net(inst, steps)
    return row(inst.name, "", planner, timeout, status, len(steps), seconds, valid,
               f"{len(steps)} actions" + (f"; {note}" if note else "") + cost_note)


def _replay_on_net(inst: TaskInstance, steps) -> tuple[bool, str]:
    """The second path when unified-planning cannot read a domain: the plan fired on the task's net, goal evaluated."""
    from pnrd_formal.bridge.answers import build
    from pnrd_formal.bridge.plans import plan_to_firing
    from pnrd_formal.check.certificate import check_trace
    from pnrd_formal.check.formula import bind

    _, _, tn = build(inst.domain, inst.problem)
    trace, why = plan_to_firing(tn, steps)
    if why:
        return False, why
    ok, why = check_trace(tn.net, tn.net.initial, trace, bind(tn.prop.formula.target, tn.net))
    return ok, "replayed on the task's net (unified-planning cannot read the domain)" + (f": {why}" if why else "")


def planner_on_net(inst: NetInstance, planner: str, timeout: float) -> dict[str, Any]:
    """A planner on a net question's PDDL encoding; the plan read back and replayed on the kernel."""
    from pnrd_formal.bridge.answers import plan_net_properties
    from pnrd_formal.bridge.planners import ENGINES
    from pnrd_formal.check.formula import Formula, Quantifier
    from pnrd_formal.check.properties import Property
    from pnrd_formal.check.result import Verdict

    if planner not in ENGINES:
        return row(inst.name, "", planner, timeout, "unavailable", None, 0.0, "",
                   "a blocks-world planner: not applicable to a net")
    t0 = time.perf_counter()
    net, prop = _net_question(inst)
    reach = Property(prop.id, Formula(Quantifier.EF, prop.formula.target))
    (res,) = plan_net_properties(net, [reach], planner, timeout=timeout, bound=inst.bound)
    seconds = time.perf_counter() - t0
    if res.verdict == Verdict.TRUE:
        n = len(res.evidence.trace)
        status = "optimal-proven" if ENGINES[planner][2] else "solved"
        return row(inst.name, "", planner, timeout, status, n, seconds, True, res.evidence.summary)
    status = "timeout" if "no answer within" in res.reason else "unknown"
    if "reports the task unsolvable" in res.reason:
        status = "unsolvable-proven" if ENGINES[planner][2] else "unknown"
    return row(inst.name, "", planner, timeout, status, None, seconds, "", res.reason)


def check_on_blocks(name: str, problem, entrant: str, timeout: float) -> dict[str, Any]:
    """A checker method on a blocks instance, through its 4op PDDL task's net; the witness read back as moves."""
    from pnrd_formal.bridge.grounding import ground
    from pnrd_formal.bridge.plans import firing_to_plan
    from pnrd_formal.bridge.task_to_net import task_to_net
    from pnrd_formal.check.result import Verdict
    from pnrd_formal.pddl.domains import domain_text
    from pnrd_formal.pddl.problem import write_problem
    from pnrd_formal.planning.positions import replay_supports
    from pnrd_formal.pddl.plan_io import moves_from_4op

    method = entrant.split(":", 1)[1]
    _warm_checker()
    t0 = time.perf_counter()
    tn = task_to_net(ground(domain_text("4op"), write_problem(problem, "4op")))
    res, why = _run_check(tn.net, tn.prop, method, timeout)
    seconds = time.perf_counter() - t0
    n = problem.init.n
    if res is None:
        return row(name, n, entrant, timeout, "timeout" if why.startswith("killed") else "error", None, seconds, "",
                   why)
    if res.verdict != Verdict.TRUE:
        status = "unsolvable-proven" if res.verdict == Verdict.FALSE else (
            "timeout" if "time limit" in res.reason else "unknown")
        return row(name, n, entrant, timeout, status, None, seconds, status == "unsolvable-proven",
                   res.reason or res.evidence.summary)
    spell = {b.lower(): b for b in problem.blocks}
    actions = [(a, tuple(spell.get(x, x) for x in args)) for a, args in firing_to_plan(tn, res.evidence.trace)]
    plan, _ = moves_from_4op(actions, problem.init)
    # the blocks world's own replay, as experiment planners checks every planner's plan
    ok = replay_supports(dict(zip(problem.init.blocks, problem.init.support)), dict(problem.goal.facts), plan) == ""
    return row(name, n, entrant, timeout, "optimal-proven" if res.method in SHORTEST else "solved", len(plan),
               seconds, ok, f"{res.method}: {len(actions)} 4op actions")


def run_entrant(inst: Any, entrant: str, timeout: float) -> dict[str, Any]:
    """One entrant on one general instance (or a checker entrant on a blocks instance); errors are rows."""
    try:
        if isinstance(inst, TaskInstance):
            return check_on_task(inst, entrant, timeout) if entrant in CHECK_ENTRANTS else \
                planner_on_task(inst, entrant, timeout)
        if isinstance(inst, NetInstance):
            return check_on_net(inst, entrant, timeout) if entrant in CHECK_ENTRANTS else \
                planner_on_net(inst, entrant, timeout)
        return check_on_blocks(inst.name, inst.problem, entrant, timeout)
    except Exception as exc:  # noqa: BLE001 - a refused or crashing run is an 'error' row, not a lost experiment
        return row(inst.name, inst.n, entrant, timeout, "error", None, 0.0, "", f"{type(exc).__name__}: {exc}")
