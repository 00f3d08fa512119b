"""Plans and firing sequences, both ways, and plans validated against the user's own domain file.

* :func:`plan_to_firing` -- replay a plan (ground actions ``(name a b)``) on the task's net:
  each step fires the one transition of that action enabled in the current marking (the
  variants of an action exclude each other; disjuncts of one action lead to one marking), so a
  plan that is not applicable stops at the step that is not, naming it.
* :func:`firing_to_plan` -- read a firing sequence back as ground actions.
* :func:`validate` -- check a plan with unified-planning's sequential plan validator on the
  PDDL texts the user gave (its own reader and semantics, nothing of the grounder or the net).
* :func:`read_plan` / :func:`plan_text` -- the IPC plan-file format, one ``(name a b)`` a line,
  ``;`` comments.
"""

from __future__ import annotations

from collections.abc import Sequence

from pnrd_formal.bridge.task_to_net import TaskNet
from pnrd_formal.errors import InputError

#: a plan step: action name and arguments, lower-cased as PDDL is case-insensitive
Step = tuple[str, tuple[str, ...]]

#: longest plan file read (lines)
MAX_PLAN_STEPS = 10_000_000


def read_plan(text: str, where: str = "plan") -> list[Step]:
    """Parse plan-file text: one ``(name arg ...)`` a line, ``;`` comments, blank lines skipped."""
    out: list[Step] = []
    for n, raw in enumerate(text.splitlines(), 1):
        line = raw.split(";", 1)[0].strip()
        if not line:
            continue
        if ":" in line.split("(", 1)[0]:  # "0: (a b) [1]", the temporal planners' spelling
            line = line.split(":", 1)[1].strip()
        if "[" in line:
            line = line.split("[", 1)[0].strip()
        if not (line.startswith("(") and line.endswith(")")) or line.count("(") != 1 or line.count(")") != 1:
            raise InputError(f"line {n} is not one ground action (name arg ...): {line[:60]!r}", where=where)
        parts = line[1:-1].split()
        if not parts:
            raise InputError(f"line {n} is an empty action", where=where)
        out.append((parts[0].lower(), tuple(p.lower() for p in parts[1:])))
        if len(out) > MAX_PLAN_STEPS:
            raise InputError(f"more than {MAX_PLAN_STEPS:,} steps", where=where)
    return out


def plan_text(steps: Sequence[Step], comment: str = "") -> str:
    """Write steps in the plan-file format (``comment`` lines first, each prefixed ``;``)."""
    head = "".join(f"; {c}\n" for c in comment.splitlines() if c)
    return head + "".join(f"({' '.join((n, *a))})\n" for n, a in steps)


def plan_to_firing(tn: TaskNet, plan: Sequence[Step]) -> tuple[list[str], str]:
    """Return the firing sequence of ``plan`` on the task's net and ``''``, or the prefix and why it stops."""
    from pnrd_formal.bridge.grounding import fact_label
    from pnrd_formal.petri.firing import _enabled_j, fire_index

    net = tn.net
    by_label: dict[str, list[int]] = {}
    for j, t in enumerate(net.transitions):
        by_label.setdefault(net.transition_names[t], []).append(j)
    m = net.initial
    out: list[str] = []
    for k, (name, args) in enumerate(plan, 1):
        label = fact_label(name.lower(), tuple(a.lower() for a in args))
        cands = by_label.get(label)
        if not cands:
            return out, f"step {k} ({label}): no such ground action in the task (or it is never applicable)"
        j = next((j for j in cands if _enabled_j(net, m, j)), None)
        if j is None:
            return out, f"step {k} ({label}): not applicable in the state reached"
        m = fire_index(net, m, j)
        out.append(net.transitions[j])
    return out, ""


def firing_to_plan(tn: TaskNet, trace: Sequence[str]) -> list[Step]:
    """The ground actions of a firing sequence of the task's net."""
    steps = []
    for t in trace:
        a = tn.action(t)
        steps.append((a.name, a.args))
    return steps


def plan_cost(tn: TaskNet, trace: Sequence[str]) -> int:
    """The total cost of a firing sequence (the task's action costs; 1 each without a metric)."""
    return sum(tn.costs.get(t, 1) for t in trace)


def validate(domain_text: str, problem_text: str, plan: Sequence[Step]) -> tuple[bool | None, str]:
    """Validate ``plan`` on the user's texts: (True/False, reason), by unified-planning's validator.

    When unified-planning cannot read the texts (logistics00's ``(in ?obj ?obj)``), pyperplan's
    parser and grounder validate instead (:func:`validate_pyperplan`; STRIPS with typing). ``None``
    when neither can read them (the reason says why): that is no verdict on the plan, and callers
    must not report one.
    """
    return _validate_read(_read(domain_text, problem_text), domain_text, problem_text, plan)


def _read(domain_text: str, problem_text: str):
    """unified-planning's problem of the texts, or the exception that says why it cannot read them."""
    from pnrd_formal.bridge.up_adapter import parse_pddl
    from pnrd_formal.errors import EngineUnavailable

    try:
        return parse_pddl(domain_text, problem_text)
    except (InputError, EngineUnavailable) as exc:
        return exc


def _validate_read(upp, domain_text: str, problem_text: str, plan: Sequence[Step]) -> tuple[bool | None, str]:
    from pnrd_formal.bridge.up_adapter import validate_plan

    if isinstance(upp, Exception):
        ok, why = validate_pyperplan(domain_text, problem_text, plan)
        if ok is None:
            return None, f"unified-planning cannot validate: {upp}; nor pyperplan: {why}"
        return ok, f"validated by pyperplan's parser and grounder (unified-planning cannot read the task){why}"
    try:
        return validate_plan(upp, plan)
    except Exception as exc:  # noqa: BLE001 - an engine that cannot take the problem kind gives no verdict
        return None, f"unified-planning cannot validate: {type(exc).__name__}: {str(exc)[:200]}"


class BackgroundValidator:
    """:func:`validate` in a forked child that reads the texts *while the caller searches* for the plan.

    unified-planning's reader takes 10-15 s on a 200 kB domain (petri-net-alignment's); started
    before the check, it has read them by the time a plan arrives, on the machine's other core.
    :meth:`validate` waits until ``deadline`` (a :func:`time.perf_counter` instant) and no longer:
    past it the answer is ``None`` with the reason. The child is killed by :meth:`close` (a
    ``with`` block calls it).
    """

    def __init__(self, domain_text: str, problem_text: str) -> None:
        import multiprocessing

        ctx = multiprocessing.get_context("fork")
        self._plans_in, self._plans_out = ctx.Pipe(duplex=False)
        self._answers_in, self._answers_out = ctx.Pipe(duplex=False)
        self._proc = ctx.Process(target=_validator, args=(domain_text, problem_text, self._plans_in,
                                                          self._answers_out), daemon=True)
        self._proc.start()
        self._plans_in.close()
        self._answers_out.close()

    def validate(self, plan: Sequence[Step], deadline: float) -> tuple[bool | None, str]:
        import time

        t0 = time.perf_counter()
        try:
            self._plans_out.send(list(plan))
            if self._answers_in.poll(max(0.0, deadline - t0)):
                return self._answers_in.recv()
        except (EOFError, OSError) as exc:
            return None, f"the validator ended without an answer ({type(exc).__name__})"
        return None, (f"not validated against the domain within --timeout (unified-planning had not answered "
                      f"{time.perf_counter() - t0:.1f} s after the plan was found)")

    def close(self) -> None:
        if self._proc.is_alive():
            self._proc.kill()
        self._proc.join()
        self._plans_out.close()
        self._answers_in.close()

    def __enter__(self) -> "BackgroundValidator":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _validator(domain_text: str, problem_text: str, plans, answers) -> None:
    """The child of :class:`BackgroundValidator`: read the texts, then validate the plan sent (if any)."""
    upp = _read(domain_text, problem_text)
    try:
        plan = plans.recv()
    except EOFError:
        return
    try:
        answers.send(_validate_read(upp, domain_text, problem_text, plan))
    except Exception as exc:  # noqa: BLE001 - any failure is no verdict, reported as such
        answers.send((None, f"the validator failed: {type(exc).__name__}: {str(exc)[:200]}"))


def validate_pyperplan(domain_text: str, problem_text: str, plan: Sequence[Step]) -> tuple[bool | None, str]:
    """Replay ``plan`` on pyperplan's own grounding of the texts (every operator kept): (True/False/None, reason)."""
    import contextlib
    import io
    import os
    import tempfile

    try:
        from pyperplan import grounding
        from pyperplan.pddl.parser import Parser
    except ImportError as exc:
        return None, f"pyperplan is not installed ({exc})"
    with tempfile.TemporaryDirectory(prefix="pnrd-formal-val-") as tmp:
        d, p = os.path.join(tmp, "domain.pddl"), os.path.join(tmp, "problem.pddl")
        with open(d, "w", encoding="utf-8") as fh:
            fh.write(domain_text)
        with open(p, "w", encoding="utf-8") as fh:
            fh.write(problem_text)
        try:
            with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
                parser = Parser(d, p)
                task = grounding.ground(parser.parse_problem(parser.parse_domain()),
                                        remove_irrelevant_operators=False)
        except (Exception, SystemExit) as exc:  # noqa: BLE001 - pyperplan signals unsupported PDDL in many ways
            return None, f"{type(exc).__name__}: {str(exc)[:120]}"
    ops = {op.name: op for op in task.operators}
    state = task.initial_state
    for k, (name, args) in enumerate(plan, 1):
        op = ops.get(f"({' '.join((name, *args))})")
        if op is None or not op.applicable(state):
            return False, f": step {k} ({' '.join((name, *args))}) is not applicable"
        state = op.apply(state)
    if not task.goal_reached(state):
        return False, ": the plan does not reach the goal"
    return True, ""
