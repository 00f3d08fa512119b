"""The complete reachability graph of a net, for the questions that need more than reachability: CTL, liveness.

Built from a *complete* explicit exploration (:class:`~pnrd_formal.check.explicit.Explorer`):
the search stores markings and parent rows, not edges; the edges are recomputed once from the
stored markings (:meth:`~pnrd_formal.check.explicit.Explorer.successor_graph`) into CSR
arrays of row numbers, and the predecessor lists are derived from them on first use.

Memory: one budget, the explorer's ``max_bytes``. :meth:`Graph.need` counts the store, every
array of the graph (:meth:`Graph.held_bytes`) and a reservation per state for the work over
it; a graph that does not fit is not built (the callers answer UNKNOWN with the reason), and
once one is built the search stores further markings only within what the graph leaves
(``Explorer.reserve_per_row``). What a fixpoint allocates while it runs is :data:`FIX_BYTES`;
the caller checks it against :meth:`Graph.spare_bytes` before the call.

Time: the fixpoints (compiled, :mod:`pnrd_formal.check._graph_jit`) run in pieces of at most
:data:`WORK_PER_CALL` states or edges, the deadline looked at between two: past it they raise
:class:`TimeUp` and return nothing (never a partial set).

The fixpoints work on maximal paths: a state without successors ends its path. Each returns
its set and the ranks that :mod:`pnrd_formal.check.graph_certificate` re-checks.
"""

from __future__ import annotations

import time
import weakref

import numpy as np

from pnrd_formal.check.explicit import Explorer
from pnrd_formal.errors import InputError


#: bytes a state the work over the graph takes beside its arrays, reserved when the graph's size is decided: the
#: component search's six int64 arrays (48) and a formula's sets and fixpoints (16). A CTL formula checks what it
#: needs itself (:data:`FIX_BYTES`, its sets) against what is spare; without the reservation a CTL run on the
#: contest's Kanban-2000 went 20 % over its memory limit before it was stopped
WORK_BYTES_PER_STATE = 64

#: bytes a state each fixpoint allocates while it runs, its result included (the work arrays are int32): E X its set
#: and, on a partial graph, that set widened by the frontier; E U the rank, the queue, the set and its goal (two
#: arrays on a partial graph); E G the candidates, the counts, the rank, the queue and its inputs (three arrays); a
#: shortest path the parents, the queue, its goal and allowed set (two arrays)
FIX_BYTES = {"EX": 2, "EU": 11, "EG": 16, "path": 11}

#: states or edges one kernel call visits at most (a few hundredths of a second): the deadline is looked at between
WORK_PER_CALL = 1 << 22

#: the latest graph over each explorer, released (its arrays freed) when a newer one is built
_LATEST: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


class TimeUp(Exception):
    """The deadline passed inside a graph algorithm: its result does not exist (never a partial set)."""


def _due(deadline: float) -> None:
    if time.perf_counter() >= deadline:
        raise TimeUp()


def _jit():
    try:
        from pnrd_formal.check import _graph_jit
    except ImportError as exc:  # pragma: no cover - numba is a core dependency
        raise InputError(f"the graph algorithms need numba ({exc}); install it with 'pip install numba'") from None
    return _graph_jit


class Graph:
    """A reachability graph: states are the explorer's rows (row 0 the initial marking).

    ``complete`` when every reachable marking is stored and expanded. Otherwise the rows from
    ``expanded`` on are the *frontier*: stored (reachable) but with successors not known, so
    without edges here; what depends on their future is unknown (:mod:`pnrd_formal.check.ctl`
    reasons about both possibilities).
    """

    def __init__(self, explorer: Explorer, succ_ptr: np.ndarray, succ: np.ndarray) -> None:
        self.explorer = explorer
        self.n = explorer.count
        self.expanded = explorer.expanded
        self.complete = bool(explorer.complete)
        self.succ_ptr, self.succ = succ_ptr, succ
        self.dead = np.zeros(self.n, dtype=bool)
        self.dead[:self.expanded] = explorer.dead_flags(0, self.expanded)
        self.frontier = np.zeros(self.n, dtype=bool)
        self.frontier[self.expanded:] = True
        self._pred: tuple[np.ndarray, np.ndarray] | None = None
        self._rev: dict | None = None  # the reverse index being built (resumed by the next call)
        self.released = False
        # the search goes on only within what this graph (grown with it) and the work over it leave
        per_edge = explorer.edges / max(1, explorer.expanded)
        explorer.reserve_per_row = self.held_bytes(1, per_edge) + WORK_BYTES_PER_STATE
        _LATEST[explorer] = weakref.ref(self)

    def release(self) -> None:
        """Free the arrays of a graph that a newer one replaces: it answers nothing after, and its sizes (-1) match no
        store, so no caller takes it for the current graph."""
        self.succ_ptr = self.succ = self._pred = self._rev = None
        self.dead = self.frontier = None
        self.n = self.expanded = -1
        self.complete = False
        self.released = True

    @staticmethod
    def held_bytes(n: float, e: float) -> int:
        """Bytes the graph's arrays over ``n`` states and ``e`` edges hold: the out-degrees the explorer keeps for the
        next rows and the offsets summed from them (8 bytes a state each), the edges (4 each), the predecessor
        offsets (8 a state) and edges (4 each), the dead and frontier flags (1 a state each)."""
        return int(16 * (n + 1) + 4 * e + 8 * (n + 2) + 4 * e + 2 * n)

    @staticmethod
    def need(explorer: Explorer, edges: float | None = None, work: float = WORK_BYTES_PER_STATE) -> int:
        """Bytes the store, the graph's arrays and ``work`` bytes a state take together (``edges``: an estimate instead
        of the explorer's count)."""
        e = explorer.edges if edges is None else edges
        return int(explorer.memory_bytes + Graph.held_bytes(explorer.count, e) + work * explorer.count)

    @staticmethod
    def spare_bytes(explorer: Explorer, work: float = WORK_BYTES_PER_STATE) -> int:
        """What the memory limit leaves beside :meth:`need` (for a formula's sets, caches such as its columns)."""
        return max(0, explorer.max_bytes - Graph.need(explorer, work=work))

    @classmethod
    def build(cls, explorer: Explorer, deadline: float, *, partial: bool = False, explore: bool = True,
              index: bool = True) -> tuple[Graph | None, str]:
        """Explore (until ``deadline``) and index the edges; ``(None, why)`` if the graph is out of reach.

        With ``partial``, the exploration stops where its edges would no longer fit the memory
        limit beside it, and the graph of what is explored is returned, complete or not.
        ``explore=False`` indexes what is explored already; ``index=False`` only explores.
        """
        if not explore:
            pass
        elif partial:
            while explorer.step(deadline):
                per = explorer.edges / max(1, explorer.expanded)  # edges so far a marking, for the rest
                if cls.need(explorer, per * explorer.count) > 0.9 * explorer.max_bytes:
                    break
        else:
            explorer.exhaust(deadline)
        if not index:
            return None, ""
        old = _LATEST.get(explorer)
        old = old() if old is not None else None
        if old is not None and (old.n, old.expanded) != (explorer.count, explorer.expanded):
            old.release()  # the store went on: the old graph is out of date, its arrays go before the new ones come
        if not explorer.complete and not partial:
            why = explorer.stopped or ("time limit" if time.perf_counter() >= deadline else "not complete")
            return None, f"the reachability graph is not complete ({explorer.count:,} markings stored): {why}"
        if cls.need(explorer) > explorer.max_bytes:
            return None, (f"the graph's edges ({explorer.edges:,}) do not fit the memory limit beside the store "
                          f"({cls.need(explorer):,} of {explorer.max_bytes:,} bytes)")
        got = explorer.successor_graph(deadline, partial=partial)
        if got is None:  # the time ran out while the edges were rebuilt; the next call goes on from there
            done = (explorer._succ or {}).get("row", 0)
            return None, (f"time limit while rebuilding the graph's edges ({done:,} of {explorer.expanded:,} markings "
                          "done)")
        return cls(explorer, *got), ""

    @property
    def edges(self) -> int:
        return 0 if self.succ is None else int(self.succ.shape[0])

    @property
    def pred(self) -> tuple[np.ndarray, np.ndarray]:
        """The predecessor lists ``(pred_ptr, pred)``."""
        return self.reverse()

    def reverse(self, deadline: float = float("inf")) -> tuple[np.ndarray, np.ndarray]:
        """The predecessor lists, built in pieces until ``deadline`` (:class:`TimeUp` past it; the next call resumes).

        Counted into ``ptr[t + 2]``, summed in place, then each edge placed at ``ptr[t + 1]``,
        which moves on: the offsets end in ``ptr[:n + 1]`` without a second array.
        """
        if self._pred is not None:
            return self._pred
        jit, n, e = _jit(), self.n, self.edges
        st = self._rev
        if st is None:
            st = self._rev = {"ptr": np.zeros(n + 2, dtype=np.int64), "pred": np.empty(e, dtype=np.int32),
                              "phase": 0, "at": 0}
        ptr, pred = st["ptr"], st["pred"]
        if st["phase"] == 0:
            for lo in range(st["at"], e, WORK_PER_CALL):
                _due(deadline)
                jit.count_targets(self.succ, lo, min(e, lo + WORK_PER_CALL), ptr)
                st["at"] = min(e, lo + WORK_PER_CALL)
            np.cumsum(ptr, out=ptr)
            st["phase"], st["at"] = 1, 0
        for lo, hi in self._spans(deadline, st["at"]):
            jit.place_sources(self.succ_ptr, self.succ, lo, hi, ptr, pred)
            st["at"] = hi
        self._pred = (ptr[:n + 1], pred)
        self._rev = None
        return self._pred

    def _spans(self, deadline: float, lo: int = 0):
        """Row ranges ``lo..hi`` of at most :data:`WORK_PER_CALL` rows and about as many edges, the deadline looked at
        before each."""
        ptr, n = self.succ_ptr, self.n
        while lo < n:
            _due(deadline)
            hi = int(np.searchsorted(ptr, ptr[lo] + WORK_PER_CALL, side="right")) - 1
            hi = min(n, lo + WORK_PER_CALL, max(lo + 1, hi))
            yield lo, hi
            lo = hi

    def _rows(self, deadline: float):
        """Row ranges of at most :data:`WORK_PER_CALL` rows (for work without edges), the deadline looked at before
        each."""
        for lo in range(0, self.n, WORK_PER_CALL):
            _due(deadline)
            yield lo, min(self.n, lo + WORK_PER_CALL)

    def successors(self, s: int) -> np.ndarray:
        return self.succ[self.succ_ptr[s]:self.succ_ptr[s + 1]]

    def fix_bytes(self, kind: str) -> int:
        """Bytes the fixpoint ``kind`` (``EX``, ``EU``, ``EG``, ``path``) allocates while it runs on this graph."""
        return FIX_BYTES[kind] * self.n

    # -- fixpoints (sets as bool arrays over the states) -------------------------------------

    def ex(self, phi: np.ndarray, deadline: float = float("inf")) -> np.ndarray:
        """E X φ: some successor satisfies φ (false in a deadlock)."""
        jit = _jit()
        out = np.empty(self.n, dtype=bool)
        for lo, hi in self._spans(deadline):
            jit.exists_next(phi, self.succ_ptr, self.succ, lo, hi, out)
        return out

    def eu(self, phi: np.ndarray, psi: np.ndarray, deadline: float = float("inf")) -> tuple[np.ndarray, np.ndarray]:
        """E[φ U ψ] and each member's distance to ψ (-1 outside)."""
        jit = _jit()
        pp, p = self.reverse(deadline)
        rank = np.full(self.n, -1, dtype=np.int32)
        queue = np.empty(self.n, dtype=np.int32)
        tail = 0
        for lo, hi in self._rows(deadline):
            tail = jit.seed(psi, lo, hi, rank, queue, tail)
        head = 0
        while head < tail:
            _due(deadline)
            head, tail = jit.until_steps(phi, pp, p, rank, queue, head, tail, WORK_PER_CALL)
        return rank >= 0, rank

    def eg(self, phi: np.ndarray, ends: np.ndarray | None = None, deadline: float = float("inf")
           ) -> tuple[np.ndarray, np.ndarray]:
        """E G φ (a maximal path may end in a deadlock, or in an ``ends`` state) and the order in which the other
        states were ruled out."""
        jit = _jit()
        pp, p = self.reverse(deadline)
        dead = self.dead if ends is None else ends
        inside = phi.copy()
        cnt = np.zeros(self.n, dtype=np.int32)
        for lo, hi in self._spans(deadline):
            jit.count_inside(inside, phi, self.succ_ptr, self.succ, lo, hi, cnt)
        rank = np.zeros(self.n, dtype=np.int32)
        queue = np.empty(self.n, dtype=np.int32)
        tail = 0
        for lo, hi in self._rows(deadline):
            tail = jit.seed_out(inside, cnt, dead, lo, hi, queue, tail)
        head = 0
        while head < tail:
            _due(deadline)
            head, tail = jit.globally_steps(inside, cnt, dead, pp, p, rank, queue, head, tail, WORK_PER_CALL)
        return inside, rank

    def path(self, start: int, goal: np.ndarray, allowed: np.ndarray | None = None,
             deadline: float = float("inf")) -> list[int]:
        """A shortest path of rows from ``start`` to a ``goal`` state through ``allowed`` states ([] if none).

        ``start`` and the inner states must be ``allowed``; the goal need not be.
        """
        if allowed is None:
            allowed = np.ones(self.n, dtype=bool)
        jit = _jit()
        par = np.full(self.n, -1, dtype=np.int32)
        queue = np.empty(self.n, dtype=np.int32)
        par[start], queue[0] = start, start
        head, tail, found = 0, 1, (start if goal[start] else -1)
        while found < 0 and head < tail:
            _due(deadline)
            head, tail, found = jit.path_steps(goal, allowed, self.succ_ptr, self.succ, par, queue, head, tail,
                                               WORK_PER_CALL)
        if found < 0:
            return []
        rows = [int(found)]
        while rows[-1] != start:
            rows.append(int(par[rows[-1]]))
        return rows[::-1]

    def components(self) -> tuple[np.ndarray, int]:
        """Strongly connected components: (component per state, how many)."""
        return _jit().components(self.succ_ptr, self.succ, self.n)

    def bottom(self, comp: np.ndarray, ncomp: int) -> np.ndarray:
        """Per component, whether no edge leaves it (a bottom, or terminal, component)."""
        return _jit().bottom(comp, ncomp, self.succ_ptr, self.succ, self.n)


def warm() -> None:
    """Compile (or load from numba's cache) the graph kernels on a two-state graph, with the types they run on, before
    any time limit."""
    jit = _jit()
    ptr = np.array([0, 1, 1], dtype=np.int64)
    succ = np.array([1], dtype=np.int32)
    phi = np.array([True, False])
    dead = np.array([False, True])
    pp = np.zeros(4, dtype=np.int64)
    p = np.empty(1, dtype=np.int32)
    jit.count_targets(succ, 0, 1, pp)
    np.cumsum(pp, out=pp)
    jit.place_sources(ptr, succ, 0, 2, pp, p)
    pp = pp[:3]
    out = np.empty(2, dtype=bool)
    jit.exists_next(phi, ptr, succ, 0, 2, out)
    rank = np.full(2, -1, dtype=np.int32)
    queue = np.empty(2, dtype=np.int32)
    tail = jit.seed(phi, 0, 2, rank, queue, 0)
    jit.until_steps(phi, pp, p, rank, queue, 0, tail, WORK_PER_CALL)
    inside, cnt = phi.copy(), np.zeros(2, dtype=np.int32)
    jit.count_inside(inside, phi, ptr, succ, 0, 2, cnt)
    tail = jit.seed_out(inside, cnt, dead, 0, 2, queue, 0)
    jit.globally_steps(inside, cnt, dead, pp, p, rank, queue, 0, tail, WORK_PER_CALL)
    par = np.full(2, -1, dtype=np.int32)
    jit.path_steps(phi, phi, ptr, succ, par, queue, 0, 1, WORK_PER_CALL)
    comp, ncomp = jit.components(ptr, succ, 2)
    jit.bottom(comp, ncomp, ptr, succ, 2)
    from pnrd_formal.check import _certificate_jit

    _certificate_jit.warm()
