"""CTL formulas simplified by their invariant atoms: a state subformula that holds in every reachable marking, or in
none, is a constant there.

A CTL formula is evaluated on the reachable markings only (every state of every path from m0
is reachable), so a state subformula s (a maximal one, or, where that is not invariant, one of its
``and``/``or``/``not`` operands, down to the atoms) proved *invariant* -- ``E F s`` unreachable (s is false
in every reachable marking) or ``E F ¬s`` unreachable (s is true in every one) -- may be replaced
by the constant. Each proof is the state equation's (:mod:`pnrd_formal.check.state_equation`:
a Farkas certificate re-checked in exact integers), asked only in the direction the initial
marking leaves open (s true at m0 cannot be false everywhere). The constants are then folded
through the operators with the contest's maximal-path semantics:

* ``E F c``, ``A F c``, ``E G c``, ``A G c`` are ``c`` (every state starts a maximal path);
* ``E X false`` is false and ``A X true`` true, but ``E X true`` is "not a deadlock" and
  ``A X false`` "a deadlock" (a deadlock has no successor): state formulas, not constants;
* ``E[φ U true]`` / ``A[φ U true]`` are true, ``… U false`` false, ``E[false U ψ]`` / ``A[false U ψ]``
  are ψ, ``E[true U ψ]`` is ``E F ψ`` and ``A[true U ψ]`` is ``A F ψ``;
* ``and`` / ``or`` / ``not`` as usual.

ITS-tools simplifies the contest's formulas this way before model checking (Thierry-Mieg,
"Structural reductions revisited", 2020). A formula folded to a constant is answered by the
proofs alone; otherwise the simpler formula goes on to the graph or to the reachability
portfolio, and its answer carries the proofs it rests on.
"""

from __future__ import annotations

import time
from typing import Any

from pnrd_formal.check.ctl_formula import Atom, Ctl, CtlBool, CtlNot, Temporal, state_formula
from pnrd_formal.check.formula import BoolOp, Const, Deadlock, Not, StateFormula, bind, text as state_text

_TRUE, _FALSE = Atom(Const(True)), Atom(Const(False))
#: state-equation questions asked per formula at most (each subformula, then the operands of one not proved)
_MAX_QUESTIONS = 64


def _const(f: Ctl) -> bool | None:
    return f.formula.value if isinstance(f, Atom) and isinstance(f.formula, Const) else None


def units(f: Ctl) -> list[StateFormula]:
    """The maximal state subformulas of ``f`` (no path quantifier inside), each once, outermost first."""
    out: list[StateFormula] = []

    def visit(g: Ctl) -> None:
        s = state_formula(g)
        if s is not None:
            if not isinstance(s, Const) and s not in out:
                out.append(s)
            return
        for a in (g.args if isinstance(g, (CtlBool, Temporal)) else (g.arg,)):
            visit(a)

    visit(f)
    return out


def parts(s: StateFormula) -> tuple[StateFormula, ...]:
    """The operands of a Boolean state formula (``and``/``or``/``not``), the smaller questions when ``s`` itself is
    not invariant; none for an atom."""
    if isinstance(s, BoolOp):
        return s.args
    if isinstance(s, Not):
        return (s.arg,)
    return ()


def fold_state(s: StateFormula, known: dict[StateFormula, bool]) -> StateFormula:
    """``s`` with its subformulas of ``known`` replaced by constants, folded through ``and``/``or``/``not``."""
    if s in known:
        return Const(known[s])
    if isinstance(s, Not):
        a = fold_state(s.arg, known)
        return Const(not a.value) if isinstance(a, Const) else Not(a)
    if isinstance(s, BoolOp):
        absorbing = s.op == "or"
        kept = []
        for a in (fold_state(x, known) for x in s.args):
            if isinstance(a, Const):
                if a.value == absorbing:
                    return Const(absorbing)
            else:
                kept.append(a)
        if not kept:
            return Const(not absorbing)
        return kept[0] if len(kept) == 1 else BoolOp(s.op, tuple(kept))
    return s


def fold(f: Ctl, known: dict[StateFormula, bool]) -> Ctl:
    """``f`` with each state subformula of ``known`` replaced by its constant, the constants folded (module doc)."""
    s = state_formula(f)
    if s is not None:
        folded = fold_state(s, known)
        return f if folded == s else Atom(folded)
    if isinstance(f, CtlNot):
        a = fold(f.arg, known)
        c = _const(a)
        return Atom(Const(not c)) if c is not None else CtlNot(a)
    if isinstance(f, CtlBool):
        absorbing = f.op == "or"
        kept = []
        for a in (fold(x, known) for x in f.args):
            c = _const(a)
            if c is None:
                kept.append(a)
            elif c == absorbing:
                return Atom(Const(absorbing))
        if not kept:
            return Atom(Const(not absorbing))
        return kept[0] if len(kept) == 1 else CtlBool(f.op, tuple(kept))
    args = tuple(fold(a, known) for a in f.args)
    consts = [_const(a) for a in args]
    if f.op in ("F", "G"):
        return args[0] if consts[0] is not None else Temporal(f.path, f.op, args)
    if f.op == "X":
        if consts[0] is None:
            return Temporal(f.path, f.op, args)
        if f.path == "E":
            return Atom(Not(Deadlock())) if consts[0] else _FALSE
        return _TRUE if consts[0] else Atom(Deadlock())
    before, reach = consts  # until
    if reach is not None:
        return Atom(Const(reach))
    if before is False:
        return args[1]
    if before is True:
        return Temporal(f.path, "F", (args[1],))
    return Temporal(f.path, f.op, args)


def simplify(session, f: Ctl, *, deadline: float) -> tuple[Ctl, list[dict[str, Any]]]:
    """Prove what state subformulas of ``f`` are invariant by ``deadline`` and fold them (module doc).

    Returns the simpler formula and one record per invariant used (the subformula, its
    constant, the state equation's certificate). Subformulas left open stay as they are.
    """
    net = session.net
    known: dict[StateFormula, bool] = {}
    proofs: list[dict[str, Any]] = []
    queue = units(f)  # the largest first; the operands of one not proved come after
    asked = 0
    while queue and asked < _MAX_QUESTIONS and time.perf_counter() < deadline:
        s = queue.pop(0)
        if s in known or isinstance(s, Const):
            continue
        asked += 1
        at_start = bind(s, net).holds(tuple(net.initial))
        ask = Not(s) if at_start else s  # the direction m0 leaves open
        ans = session.run("state-equation", bind(ask, net), deadline)
        if ans.answer.value == "unreachable":
            known[s] = at_start
            proofs.append({"subformula": state_text(s), "invariant": at_start, "method": ans.method,
                           "evidence": ans.evidence.to_json()})
        else:
            queue.extend(parts(s))
    return fold(f, known), proofs  # constants the formula had already fold too (E G true is true)
