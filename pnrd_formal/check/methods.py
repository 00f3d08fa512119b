"""The one registry of check methods, and the ``prove`` interface every method implements.

A method is a module with one function::

    prove(net, target, *, deadline, limits, memo=None) -> ReachAnswer

``target`` is a :class:`~pnrd_formal.check.formula.Bound` state formula; the answer is
*reachable* (a firing sequence replayed on the kernel), *unreachable* (a certificate re-checked
apart) or *unknown* with the reason. ``deadline`` is a :func:`time.perf_counter` instant that
bounds everything the method does, encodings included; ``limits`` bounds its memory; ``memo`` is
a dict the caller keeps for one net, where a method may leave what the next property of the same
net can reuse (the explicit search's store, the LP's matrix).

The portfolio (``auto``), the CLI's ``--method`` choices and the MCC technique names all read
:data:`METHODS`; adding a method is its module and one row here. Modules are imported when a
method first runs, so a missing optional engine makes that method UNKNOWN, not the checker
fail. Methods marked ``child`` run in a forked child killed at the deadline
(:mod:`pnrd_formal.child`): Z3 can spend unbounded time inside one call that its own timeout
does not interrupt.
"""

from __future__ import annotations

import importlib
import time
from dataclasses import dataclass, field
from typing import Any

from pnrd_formal.check.formula import Bound
from pnrd_formal.check.result import Reach, ReachAnswer
from pnrd_formal.errors import EngineUnavailable, InputError
from pnrd_formal.limits import CheckLimits
from pnrd_formal.petri.net import PetriNet


@dataclass(frozen=True)
class Method:
    """One row of the registry."""

    name: str
    module: str
    shows: str  # "reachable", "unreachable" or "both"
    #: share of the time left that ``auto`` gives it (the last method takes the rest); None: not in ``auto``
    share: float | None
    #: the MCC technique names of each ``method`` an answer may carry (``state-equation+traps``, ``pdr``...)
    techniques: dict[str, str] = field(default_factory=dict)
    child: bool = False
    #: the share on a large net (places + transitions over ``limits.LARGE_NET``), where searches rarely finish
    share_large: float | None = None

    def share_for(self, net: PetriNet) -> float | None:
        """The share of the time left this method gets on ``net`` in ``auto``."""
        from pnrd_formal.limits import LARGE_NET

        if self.share_large is not None and len(net.places) + len(net.transitions) > LARGE_NET:
            return self.share_large
        return self.share


#: every method, in the order ``auto`` runs them: cheapest proof first, then the search that decides what fits,
#: then the deep witnesses (guided, then random), then the solver-based witnesses and proofs
METHODS: dict[str, Method] = {m.name: m for m in (
    Method("state-equation", "pnrd_formal.check.state_equation", "unreachable", 0.15,
           {"state-equation": "STATE_EQUATION", "state-equation+traps": "STATE_EQUATION TRAPS"}, share_large=0.5),
    Method("explicit", "pnrd_formal.check.explicit", "both", 0.6, {"explicit": "EXPLICIT"}),
    Method("parikh", "pnrd_formal.check.parikh", "reachable", 0.15, {"parikh": "STATE_EQUATION PARIKH_WALK"}),
    Method("best-first", "pnrd_formal.check.best_first", "reachable", 0.6, {"best-first": "EXPLICIT HEURISTIC"}),
    Method("walk", "pnrd_formal.check.walk", "reachable", 0.3, {"walk": "RANDOM_WALK"}),
    Method("bmc", "pnrd_formal.check.bmc", "reachable", 0.5, {"bmc": "BMC SAT_SMT"}, child=True),
    Method("induction", "pnrd_formal.check.induction", "unreachable", 1.0,
           {"induction": "K_INDUCTION SAT_SMT", "pdr": "PDR SAT_SMT"}, child=True),
)}

#: the ``--method`` choices: the portfolio, then every registered method
CHOICES = ("auto", *METHODS)


def techniques(method: str) -> str:
    """The MCC technique names of a registered method's answer (``state-equation+traps``, ``pdr``...); the answers
    that come from outside the registry are named in :mod:`pnrd_formal.check.contest`."""
    for m in METHODS.values():
        if method in m.techniques:
            return m.techniques[method]
    return method.upper().replace("-", "_")


def get(name: str) -> Method:
    """The registry row of ``name``; an unknown name is an :class:`InputError` listing the choices."""
    if name not in METHODS:
        raise InputError(f"unknown method {name!r} (choose from {', '.join(CHOICES)})", where="--method")
    return METHODS[name]


def warm() -> float:
    """Load (or, on the first run after installation, compile) every method's compiled kernels; the seconds taken.

    The CLI calls it before its clock starts: loading takes about a second, compiling several,
    once per installation; neither is part of any property's time limit (docs/check.md).
    """
    t0 = time.perf_counter()
    from pnrd_formal import jit
    from pnrd_formal.check import _best_first_jit, _certificate_jit, _explicit_jit, _graph_jit, _walk_jit

    jit.announce("checker's kernels", jit.kernels_of(_explicit_jit, _best_first_jit, _walk_jit, _graph_jit,
                                                           _certificate_jit))
    for m in METHODS.values():
        hook = getattr(importlib.import_module(m.module), "warm", None)  # the methods with compiled kernels
        if hook is not None:
            hook()
    from pnrd_formal.check import graph  # the graph's kernels: CTL and the global properties

    graph.warm()
    return time.perf_counter() - t0


def _call(module: str, net: PetriNet, target: Bound, deadline: float, limits: CheckLimits,
          memo: dict[str, Any] | None) -> ReachAnswer:
    return importlib.import_module(module).prove(net, target, deadline=deadline, limits=limits, memo=memo)


def prove(name: str, net: PetriNet, target: Bound, *, deadline: float, limits: CheckLimits | None = None,
          memo: dict[str, Any] | None = None) -> ReachAnswer:
    """Run the method ``name`` on ``target`` (see module doc); every failure to decide is an UNKNOWN with the reason."""
    m = get(name)
    limits = limits or CheckLimits()
    t0 = time.perf_counter()
    if deadline <= t0:
        return ReachAnswer(Reach.UNKNOWN, name, 0.0, reason="not run (time limit)")
    try:
        if m.child:
            from pnrd_formal import child

            try:
                return child.run(_call, m.module, net, target, deadline, limits, None, deadline=deadline,
                                 max_bytes=limits.max_bytes)
            except child.ChildFailed as exc:
                return ReachAnswer(Reach.UNKNOWN, name, time.perf_counter() - t0, reason=str(exc))
        return _call(m.module, net, target, deadline, limits, memo)
    except EngineUnavailable as exc:
        return ReachAnswer(Reach.UNKNOWN, name, time.perf_counter() - t0, reason=str(exc))
    except Exception as exc:  # noqa: BLE001 - Z3 signals a timeout or resource limit by raising
        if type(exc).__name__ != "Z3Exception":
            raise
        return ReachAnswer(Reach.UNKNOWN, name, time.perf_counter() - t0, reason=f"Z3 stopped: {exc}")
