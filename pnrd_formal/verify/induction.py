"""Blocks-world safety for ALL reachable states by an inductive invariant checked with Z3 (any n).

The state space of n blocks has Lah(n) states (394,353 at n = 8; about 10^79 at n = 50), so
enumeration stops being an option early. Induction does not care: with the symbolic encoding of
:class:`pnrd_formal.verify.encodings.BlocksWorldEncoding` and an invariant Inv, unsatisfiable Z3
queries prove a property P on every reachable state:

1. Init ⇒ Inv                         (``Init ∧ ¬Inv`` unsat)
2. Inv ∧ pre(k,d) ⇒ Inv[post(k,d)]    for every move (k, d): Inv is inductive
3. Inv ⇒ P                            (``Inv ∧ ¬P`` unsat)

Inv = each block in exactly one PNRD place ∧ at most one block on each block ∧ a ghost height
h (0 exactly on the table, one more than the block below). The height is the acyclicity
certificate: it makes "no cycles" inductive and quantifier-free. The ghost is part of the state
and the transition updates it (only the moved block, which is clear, changes height).

Step 2 is one query per move (n² of them), first with a small subset of Inv as hypotheses
(sound: fewer hypotheses never make a false claim unsat), else on one incremental solver holding
all of Inv. A conjunct of
Inv[post] that is *syntactically the same term* as a conjunct of Inv (Z3 terms are hash-consed,
so this is an identity test) is implied by it and not re-asserted: only the conjuncts a move
touches are checked. This is sound and it is what makes n = 50 take seconds: asking Z3 the one
big query with a symbolic move choice took over a minute already at n = 20.

Properties: ``one-place``, ``one-on-each``, ``no-2-cycle`` (the paper's AB, BA), ``no-cycle``
(the ranking) and ``supported`` (every block off the table rests on a block of strictly smaller
natural rank, so its chain of supports ends on the table). The ghost-free unrolled form of
'supported' needs a pigeonhole bound on the heights that SAT solvers find hard; it is checked by
BMC and by :func:`enumerate_states` (the explicit cross-check for small n). A broken transition
relation (a covered block may move) is refuted with a counterexample to induction and with a
concrete trace from the initial state found by BMC.
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from math import comb, factorial
from typing import Any

from pnrd_formal.blocks.notation import default_blocks
from pnrd_formal.verify.encodings import (BlocksWorldEncoding, MoveChoice, blocks_initial, blocks_transition,
                                          decode_move, load_z3, move_label, move_pre, moves, post_state, z3_answer)
from pnrd_formal.verify.result import CheckResult, ProofStatus

PROPERTIES: dict[str, Callable[[BlocksWorldEncoding], list[Any]]] = {
    "one-place": BlocksWorldEncoding.one_place,
    "one-on-each": BlocksWorldEncoding.one_on_each,
    "no-2-cycle": BlocksWorldEncoding.acyclic_pairs,
    "no-cycle": BlocksWorldEncoding.ranked,
    "supported": BlocksWorldEncoding.descends,
}


def _answer_verdict(answers: list[str]) -> ProofStatus:
    if "sat" in answers:
        return ProofStatus.REFUTED
    if all(a == "unsat" for a in answers):
        return ProofStatus.PROVED
    return ProofStatus.UNKNOWN


class Known:
    """Conjuncts already asserted, recognised by Z3 term identity.

    Z3 hash-conses terms, so equal terms share an id -- but ids of freed terms are reused, so the
    terms are *kept alive* here; an id set alone would make the identity test unsound.
    """

    def __init__(self, conjuncts: list[Any]) -> None:
        z3 = load_z3()
        self.terms = list(conjuncts) + [z3.simplify(c) for c in conjuncts]
        self.ids = {t.get_id() for t in self.terms}

    def __contains__(self, term: Any) -> bool:
        return term.get_id() in self.ids


def _new_goals(goals: list[Any], known: Known | None) -> list[Any]:
    """The goal conjuncts that are not literally among the known conjuncts (after constant folding).

    ``z3.simplify`` folds the constants a move writes (on'[k][j] is True or False), so most
    touched conjuncts become ``True`` or a known conjunct; what is left must really be proved.
    """
    z3 = load_z3()
    out = []
    for g in goals:
        if known is not None and g in known:
            continue
        g = z3.simplify(g)
        if z3.is_true(g) or (known is not None and g in known):
            continue
        out.append(g)
    return out


@dataclass(frozen=True)
class StepProof:
    """Outcome of the inductive step: per-move answers summarised, the first counterexample."""

    answer: str                 # 'unsat' (inductive), 'sat' (counterexample to induction), 'unknown'
    moves: int
    checked_conjuncts: int
    seconds: float
    counterexample: dict[str, Any] | None
    local_proofs: int = 0       # moves proved from the small hypothesis subset alone


def inductive_step(n: int, *, covered_may_move: bool = False, timeout: float = 600.0) -> StepProof:
    """Check Inv ∧ pre(k,d) ⇒ Inv[post(k,d)] for every move (see module doc)."""
    z3 = load_z3()
    names = default_blocks(n)
    t0 = time.perf_counter()
    s = BlocksWorldEncoding.fresh(n)
    solver = None   # the full-invariant solver, built only if a move needs it (building it is O(n³))
    checked = 0
    answer = "unsat"
    cex = None
    fast = 0
    for k, d in moves(n):
        post = post_state(s, k, d)
        goals = _new_goals(post.touched_invariant(k, d), None)
        checked += len(goals)
        if not goals:
            continue
        pre = move_pre(s, k, d, covered_may_move=covered_may_move)
        # fast path: a small subset of Inv as the hypotheses (the rows of k and d). Fewer hypotheses
        # make 'unsat' harder to get, never wrong, so an unsat here is a proof; anything else falls
        # back to the full invariant on the incremental solver.
        local = z3.Solver()
        local.add(s.ranked([k] if d == n else [k, d]))
        local.add(pre)
        local.add(z3.Or([z3.Not(g) for g in goals]))
        if z3_answer(local.check()) == "unsat":
            fast += 1
            continue
        if solver is None:
            solver = z3.Solver()
            solver.set("timeout", max(1, int(timeout * 1000)))
            solver.add(s.invariant())
        solver.push()
        solver.add(pre)
        solver.add(z3.Or([z3.Not(g) for g in goals]))
        ans = z3_answer(solver.check())
        if ans == "sat":
            m = solver.model()
            cex = {"state": s.decode(m, names), "move": move_label(names, k, d), "next": post.decode(m, names),
                   "broken": [str(g) for g in goals if z3.is_false(m.eval(g, model_completion=True))][:3]}
        solver.pop()
        if ans != "unsat":
            answer = ans
            break
        if time.perf_counter() - t0 > timeout:
            answer = "unknown"
            break
    return StepProof(answer, len(moves(n)), checked, time.perf_counter() - t0, cex, fast)


def _variant(covered_may_move: bool) -> str:
    """The check name's prefix for the broken variant, so its id never equals the real check's at the same n."""
    return "covered-may-move/" if covered_may_move else ""


def induction_checks(suite: str, n: int, *, covered_may_move: bool = False, timeout: float = 600.0,
                     expected: ProofStatus = ProofStatus.PROVED) -> list[CheckResult]:
    """Prove Inv inductive for n blocks, then each property from Inv (see module doc)."""
    z3 = load_z3()
    model = f"blocks-world n={n}" + (" (covered may move)" if covered_may_move else "")
    t0 = time.perf_counter()
    s = BlocksWorldEncoding.fresh(n)
    base_solver = z3.Solver()
    base_solver.add(*blocks_initial(s), z3.Not(z3.And(s.invariant())))
    base = z3_answer(base_solver.check())
    base_secs = time.perf_counter() - t0
    step = inductive_step(n, covered_may_move=covered_may_move, timeout=timeout)
    verdict = _answer_verdict([base, step.answer])
    reason = (f"Init ⇒ Inv {base}; Inv ∧ move ⇒ Inv' {step.answer} over all {step.moves} moves "
              f"({step.checked_conjuncts} touched conjuncts checked, {step.local_proofs} moves from a local "
              "subset of Inv): "
              + ("Inv holds on every reachable state" if verdict == ProofStatus.PROVED
                 else "Inv is not inductive" if verdict == ProofStatus.REFUTED else "solver gave up"))
    cert: dict[str, Any] = {"n": n, "moves": step.moves, "checked_conjuncts": step.checked_conjuncts,
                            "base_seconds": round(base_secs, 4), "step_seconds": round(step.seconds, 4)}
    trace: tuple[str, ...] = ()
    if step.counterexample:
        cert["counterexample_to_induction"] = step.counterexample
        trace = (step.counterexample["move"],)
    results = [CheckResult(suite, f"{_variant(covered_may_move)}inductive-invariant n={n}", model, "z3 induction",
                           verdict,
                           base_secs + step.seconds, expected=expected, reason=reason, trace=trace,
                           certificate=cert)]
    if verdict != ProofStatus.PROVED:
        return results
    inv = s.invariant()
    known = Known(inv)
    solver = z3.Solver()
    solver.set("timeout", max(1, int(timeout * 1000)))
    solver.add(inv)
    for pname, prop in PROPERTIES.items():
        q0 = time.perf_counter()
        goals = _new_goals(prop(s), known)
        ans = "unsat"
        if goals and pname == "supported":
            ans = _supported_locally(s, timeout)   # one small query per block; the big one timed out at n = 50
            if ans == "unsat":
                goals = []
        if goals:
            solver.push()
            solver.add(z3.Or([z3.Not(g) for g in goals]))
            ans = z3_answer(solver.check())
            solver.pop()
        v = _answer_verdict([ans])
        how = "a conjunct of Inv" if not goals else f"Inv ∧ ¬{pname} {ans}"
        results.append(CheckResult(
            suite, f"{pname} n={n}", model, "z3 induction", v, time.perf_counter() - q0, expected=expected,
            reason=f"{how}" + (" -- holds on every reachable state" if v == ProofStatus.PROVED else ""),
            certificate={"n": n, "answer": ans, "checked_conjuncts": len(goals)}))
    return results


def _supported_locally(s: BlocksWorldEncoding, timeout: float) -> str:
    """Prove 'supported' block by block from a subset of Inv: block i's one-place and ranking rows, h ≥ 0.

    A subset of Inv as hypotheses is sound (fewer hypotheses never make a false claim unsat);
    'unknown' here only sends the caller to the full query.
    """
    z3 = load_z3()
    nonneg = [h >= 0 for h in s.h]
    for i, goal in enumerate(s.descends()):
        q = z3.Solver()
        q.set("timeout", max(1, int(timeout * 1000)))
        q.add(s.one_place([i]) + s.ranked([i]) + nonneg)
        q.add(z3.Not(goal))
        if z3_answer(q.check()) != "unsat":
            return "unknown"
    return "unsat"


def bmc_safety(suite: str, n: int, *, depth: int = 4, covered_may_move: bool = False,
               expected: ProofStatus = ProofStatus.PROVED, timeout: float = 120.0) -> CheckResult:
    """Search a trace of ≤ ``depth`` moves from all-on-table to a state breaking the ghost-free properties.

    The properties searched do not mention the ghost heights (one place, one on each, no
    2-cycle, supported unrolled), so a hit is a real physical impossibility, not an artefact.
    A hit refutes; no hit within ``depth`` is only bounded evidence (``unknown``).
    """
    z3 = load_z3()
    t0 = time.perf_counter()
    names = default_blocks(n)
    states = [BlocksWorldEncoding.fresh(n, "_0")]
    choices: list[MoveChoice] = []
    s = z3.Solver()
    s.set("timeout", max(1, int(timeout * 1000)))
    s.add(*blocks_initial(states[0]))

    def bad(e: BlocksWorldEncoding) -> Any:
        return z3.Not(z3.And(e.one_place() + e.one_on_each() + e.acyclic_pairs() + e.supported()))

    model_name = f"blocks-world n={n}" + (" (covered may move)" if covered_may_move else "")
    for k in range(depth + 1):
        g = z3.Bool(f"bad_{k}")
        s.add(z3.Implies(g, bad(states[k])))
        ans = z3_answer(s.check(g))
        if ans == "sat":
            m = s.model()
            trace = tuple(decode_move(m, c, names) for c in choices)
            return CheckResult(suite, f"{_variant(covered_may_move)}bmc-safety n={n}", model_name, "z3-bmc",
                               ProofStatus.REFUTED,
                               time.perf_counter() - t0, expected=expected,
                               reason=f"after {k} move(s) the state is {states[k].decode(m, names)}: "
                               "not a blocks-world configuration", trace=trace)
        if ans == "unknown" or k == depth:
            break
        nxt = BlocksWorldEncoding.fresh(n, f"_{k + 1}")
        c = MoveChoice.fresh(n, f"_{k}")
        s.add(blocks_transition(states[k], c, nxt, covered_may_move=covered_may_move))
        states.append(nxt)
        choices.append(c)
    return CheckResult(suite, f"{_variant(covered_may_move)}bmc-safety n={n}", model_name, "z3-bmc",
                       ProofStatus.UNKNOWN,
                       time.perf_counter() - t0,
                       expected=expected, reason=f"no violation within {depth} moves (bounded evidence only)")


# -- explicit enumeration, the cross-check ---------------------------------------------------


def lah_count(n: int) -> int:
    """Number of blocks-world configurations of n labelled blocks (Lah numbers summed, OEIS A000262).

    A configuration is a set of ordered stacks: sum over k stacks of L(n, k) = C(n-1, k-1)·n!/k!.
    """
    return sum(comb(n - 1, k - 1) * factorial(n) // factorial(k) for k in range(1, n + 1))


def successors(sup: tuple[int, ...]) -> Iterator[tuple[int, ...]]:
    """Successors of a compact state (``sup[i]`` = index of the block below i, -1 = table)."""
    covered = set(sup)
    clear = [i for i in range(len(sup)) if i not in covered]
    for b in clear:
        if sup[b] != -1:
            yield sup[:b] + (-1,) + sup[b + 1:]
        for d in clear:
            if d != b:
                yield sup[:b] + (d,) + sup[b + 1:]


def state_problems(sup: tuple[int, ...]) -> list[str]:
    """The properties a compact state breaks ('' list when it is a blocks-world configuration)."""
    n = len(sup)
    out = []
    below = [s for s in sup if s != -1]
    if len(below) != len(set(below)):
        out.append("one-on-each")
    for i in range(n):
        seen, s = 0, sup[i]
        while s != -1 and seen <= n:
            s = sup[s]
            seen += 1
        if seen > n:
            out.append("supported")
            break
    if any(sup[i] != -1 and sup[sup[i]] == i for i in range(n)):
        out.append("no-2-cycle")
    return out


@dataclass(frozen=True)
class Enumeration:
    """Result of the explicit cross-check: states seen, whether all of them, the first bad state."""

    n: int
    states: int
    complete: bool
    seconds: float
    bad: tuple[int, ...] | None
    deadlocks: int
    max_support_height: int


def enumerate_states(n: int, *, time_limit: float = 120.0) -> Enumeration:
    """Breadth-first enumeration of every state reachable from all-on-table, checking each one.

    ``one-place`` holds by construction of the compact encoding (one support per block); the
    others are checked on every state.
    """
    t0 = time.perf_counter()
    start = tuple([-1] * n)
    seen = {start}
    queue = deque([start])
    bad = None
    dead = 0
    deadline = time.monotonic() + time_limit
    complete = True
    count = 0
    while queue:
        s = queue.popleft()
        count += 1
        if count % 4096 == 0 and time.monotonic() > deadline:
            complete = False
            break
        if bad is None and state_problems(s):
            bad = s
        any_succ = False
        for t in successors(s):
            any_succ = True
            if t not in seen:
                seen.add(t)
                queue.append(t)
        dead += not any_succ
    return Enumeration(n, len(seen), complete, time.perf_counter() - t0, bad, dead, 0)


def enumeration_check(suite: str, n: int, *, time_limit: float = 120.0) -> CheckResult:
    """All safety properties on all states reachable for n blocks, and the count against Lah(n)."""
    e = enumerate_states(n, time_limit=time_limit)
    expected_count = lah_count(n)
    if e.bad is not None:
        verdict, reason = ProofStatus.REFUTED, f"state {e.bad} breaks {', '.join(state_problems(e.bad))}"
    elif not e.complete:
        verdict, reason = ProofStatus.UNKNOWN, f"time limit {time_limit}s hit after {e.states} states"
    elif e.states != expected_count:
        verdict = ProofStatus.REFUTED
        reason = f"{e.states} reachable states, but Lah(n) = {expected_count} configurations"
    else:
        verdict, reason = ProofStatus.PROVED, (f"all {e.states} reachable states (= Lah({n}), every configuration) "
                                           "satisfy one-on-each, no-2-cycle, supported; none is a deadlock"
                                           if not e.deadlocks else f"{e.deadlocks} deadlock(s)")
        if e.deadlocks and n > 1:
            verdict = ProofStatus.REFUTED
    return CheckResult(suite, f"enumeration n={n}", f"blocks-world n={n}", "enumeration", verdict, e.seconds,
                       reason=reason, certificate={"states": e.states, "lah": expected_count})
