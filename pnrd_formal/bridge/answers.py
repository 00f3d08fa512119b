"""Answer across the bridge: the checker on a planning task's goal, the planners on a net's EF property.

* :func:`check_task` -- ground the task, build its net and goal property, run the checker; a
  TRUE comes with the witness read back as a plan and *validated against the user's own domain
  and problem texts* by unified-planning's validator (a witness that does not validate is no
  answer: the result turns UNKNOWN with the reason); a FALSE comes with the checker's
  certificate that the goal marking is unreachable, i.e. that no plan exists.
* :func:`plan_net` -- a net's EF property as PDDL (:mod:`pnrd_formal.bridge.net_to_task`), solved
  by a planner; the plan is read back as a firing sequence and *replayed on the kernel* with the
  target re-evaluated. A planner's "no plan" carries no certificate, so it is UNKNOWN, never FALSE.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from pnrd_formal.check.result import NO_EVIDENCE, PropertyResult, Verdict


@dataclass(frozen=True)
class TaskAnswer:
    """The checker's answer on a task's goal, and the plan it found."""

    result: PropertyResult
    #: facts, actions, places, transitions, arcs, complemented facts, one_safe
    sizes: dict[str, Any]
    plan: tuple[tuple[str, tuple[str, ...]], ...] = ()
    cost: int | None = None
    #: True / False from unified-planning's validator, None when it could not read the task
    plan_valid: bool | None = None
    validation: str = ""

    def to_json(self) -> dict[str, Any]:
        """The ``task`` record of ``check --domain --json``: sizes, the plan, its length and cost, its validation."""
        return {"sizes": self.sizes, "plan": [f"({' '.join((n, *a))})" for n, a in self.plan],
                "moves": len(self.plan) if self.result.verdict == Verdict.TRUE else None, "cost": self.cost,
                "validation": {"ok": self.plan_valid, "reason": self.validation}}


def build(domain: str, problem: str, *, max_ground: int | None = None, max_nodes: int | None = None,
          domain_text: str | None = None):
    """Read, ground and encode a task from its files: ``(domain text, problem text, TaskNet)``.

    ``domain_text`` stands in for the domain file (the CLI's built-in blocks domains).
    """
    import os

    from pnrd_formal.bridge.files import read_domain
    from pnrd_formal.bridge.grounding import ground
    from pnrd_formal.bridge.task_to_net import task_to_net
    from pnrd_formal.fileio import read_text
    from pnrd_formal.quote import quote

    dtext, dlabel = read_domain(domain, domain_text)
    ptext = read_text(problem, what="PDDL problem")
    task = ground(dtext, ptext, domain_label=dlabel, problem_label=f"PDDL problem {quote(os.fspath(problem))}",
                  max_ground=max_ground)
    return dtext, ptext, task_to_net(task, max_nodes=max_nodes)


def sizes(tn) -> dict[str, Any]:
    """The encoding's figures, and its 1-safety certificate re-checked."""
    from pnrd_formal.bridge.task_to_net import safety_certificate

    ok, why = safety_certificate(tn)
    return {"facts": len(tn.task.facts), "actions": len(tn.task.actions), "places": len(tn.net.places),
            "transitions": len(tn.net.transitions), "arcs": tn.net.arc_count,
            "complemented_facts": len(tn.complement_of), "mutex_groups": len(tn.task.mutex_groups),
            "action_costs": tn.task.metric, "one_safe": {"ok": ok, "reason": why}}


def check_task(domain: str, problem: str, *, method: str = "auto", timeout: float = 10.0,
               max_states: int | None = None, max_bytes: int | None = None, max_ground: int | None = None,
               max_nodes: int | None = None, domain_text: str | None = None) -> TaskAnswer:
    """Answer "is there a plan?" with the checker (module doc).

    ``timeout`` bounds the whole call: reading, grounding and encoding the task, the check, and the plan's
    validation, which reads the texts in a child process while the check runs and is killed at the deadline
    (:class:`~pnrd_formal.bridge.plans.BackgroundValidator`). A plan not validated in time keeps its TRUE -- the
    witness was replayed on the net -- and says so (``plan_valid`` None, ``validation`` the reason); the
    compiled kernels' loading is not counted (as in ``check``).
    """
    from pnrd_formal.bridge.plans import BackgroundValidator, firing_to_plan, plan_cost
    from pnrd_formal.check import methods
    from pnrd_formal.check.portfolio import check_properties
    from pnrd_formal.limits import check_timeout

    timeout = check_timeout(timeout)
    t0 = time.perf_counter()
    dtext, ptext, tn = build(domain, problem, max_ground=max_ground, max_nodes=max_nodes, domain_text=domain_text)
    t0 += methods.warm()  # loading (or compiling) the kernels is outside the clock
    deadline = t0 + timeout
    with BackgroundValidator(dtext, ptext) as validator:  # reads the texts while the checker searches
        (res,) = check_properties(tn.net, [tn.prop], method=method,
                                  timeout=max(1e-3, deadline - time.perf_counter()), max_states=max_states,
                                  max_bytes=max_bytes, started=time.perf_counter())
        info = sizes(tn)
        if res.verdict != Verdict.TRUE:
            return TaskAnswer(res, info)
        steps = tuple(firing_to_plan(tn, res.evidence.trace))
        ok, why = validator.validate(steps, deadline)
    if ok is False:  # the witness replays on the net but is no plan: never report that as TRUE
        res = PropertyResult(res.id, Verdict.UNKNOWN, res.method, res.seconds, NO_EVIDENCE,
                             f"the witness does not validate as a plan against the domain: {why}")
        return TaskAnswer(res, info, steps, None, False, why)
    text = (why or "validated by unified-planning's sequential plan validator") if ok else why
    return TaskAnswer(res, info, steps, plan_cost(tn, res.evidence.trace), ok, text)


def plan_net_properties(net, properties: Sequence, planner: str, *, timeout: float = 10.0, bound: int | None = None,
                        progress=None) -> tuple[PropertyResult, ...]:
    """Answer each EF/AG property of ``net`` with ``planner`` on its PDDL encoding (module doc).

    ``timeout`` bounds the whole call: proving a bound first, then each property the time left over the properties
    left."""
    from pnrd_formal.bridge.net_to_task import choose_bound
    from pnrd_formal.bridge.planners import ENGINES, engine_available
    from pnrd_formal.errors import InputError
    from pnrd_formal.limits import check_timeout

    timeout = check_timeout(timeout)
    end = time.perf_counter() + timeout
    if planner not in ENGINES:
        raise InputError(f"unknown planner {planner!r} (choose from {', '.join(ENGINES)})", where="--planner")
    ok, why = engine_available(planner)
    properties = tuple(properties)
    k, source, bound_why = choose_bound(net, bound, min(timeout / 2, 10.0))
    out = []
    for i, prop in enumerate(properties):
        t0 = time.perf_counter()
        share = max(0.0, end - t0) / (len(properties) - i)
        if prop.formula is None:
            r = _unknown(prop, planner, t0, f"unsupported: {prop.unsupported}")
        elif not ok:
            r = _unknown(prop, planner, t0, why)
        elif k is None:
            r = _unknown(prop, planner, t0, bound_why)
        elif share < 0.05:
            r = _unknown(prop, planner, t0, "not run (time limit: --timeout is spent)")
        else:
            r = _plan_one(net, prop, planner, k, source, share, t0)
        out.append(r)
        if progress is not None:
            progress(r)
    return tuple(out)


def _unknown(prop, planner: str, t0: float, reason: str) -> PropertyResult:
    return PropertyResult(prop.id, Verdict.UNKNOWN, planner, time.perf_counter() - t0, NO_EVIDENCE, reason)


def _plan_one(net, prop, planner: str, k: int, source: str, timeout: float, t0: float) -> PropertyResult:
    """One property: encode, solve, read the plan back, replay it on the kernel."""
    from pnrd_formal.bridge.net_to_task import net_to_task
    from pnrd_formal.bridge.planners import solve_pddl
    from pnrd_formal.check.certificate import check_trace
    from pnrd_formal.check.formula import bind
    from pnrd_formal.check.result import Evidence
    from pnrd_formal.errors import InputError

    try:
        nt = net_to_task(net, prop.formula.target, bound=k, bound_source=source, name=net.name)
    except InputError as exc:
        return _unknown(prop, planner, t0, f"not encoded as PDDL: {exc}")
    got, _ = solve_pddl(planner, nt.domain, nt.problem, timeout=timeout)
    if got is None:
        return _unknown(prop, planner, t0, f"planner {planner} gave no answer within {timeout:g} s")
    status, actions, log = got
    if status not in ("SOLVED_SATISFICING", "SOLVED_OPTIMALLY"):
        # no plan is no certificate: a planner's "unsolvable" is its word, not re-checked evidence
        claim = {"UNSOLVABLE_PROVEN": "reports the task unsolvable (no certificate to re-check)"}.get(
            status, f"ended with {status}")
        said = " ".join(log.split())[:200]
        return _unknown(prop, planner, t0, f"planner {planner} {claim}: {said}".rstrip(": "))
    try:
        trace = nt.witness([(n, tuple(a)) for n, a in actions])
    except InputError as exc:
        return _unknown(prop, planner, t0, f"the plan does not read as a firing sequence: {exc}")
    ok, why = check_trace(net, net.initial, trace, bind(prop.formula.target, net))
    if not ok:
        return _unknown(prop, planner, t0, f"the plan does not replay as a witness: {why}")
    truth = prop.formula.verdict_if_reachable(True)
    ev = Evidence("trace", f"plan of {planner} ({len(actions)} actions, bound {k} {source}) read back as a "
                           f"firing sequence of {len(trace)} step(s), replayed on the kernel", tuple(trace))
    return PropertyResult(prop.id, Verdict.TRUE if truth else Verdict.FALSE, planner, time.perf_counter() - t0, ev,
                          "")
