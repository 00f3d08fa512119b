"""Greedy best-first search guided by a relaxed plan: deep witnesses on nets too large to enumerate.

The explicit search finds *shortest* witnesses but stores every marking up to their depth; a
random walk stores one path but does not look where it goes. This search goes where the target
is: each marking is scored by FF's heuristic (Hoffmann & Nebel 2001) computed on the net read as
a delete-free task -- a place once marked stays marked, arc weights and inhibitors ignored --
against the target linearised into rows ``C·m ≤ d`` (:func:`~pnrd_formal.check.linear.dnf`): a
violated row is supported by the earliest transition that moves one of its places the right way,
each chosen transition's inputs by their first achievers, and the score is the number of
transitions chosen plus each violated row's deficit beyond its first token (a relaxed plan
moves any number of tokens at once; on the contest's Kanban with 2,000 tokens a place this
term is what leads the search) -- the best disjunct's. It is the planners' classic search, here on any P/T
net and any linear target, so ``check`` answers planning tasks' goals (``check --domain``) and
the contest's deep EF witnesses.

The open list is ordered by score, first come first served among equals; a marking is stored
once (packed: bits for 0/1 markings, else the narrowest integer width); its parent and the
transition into it rebuild the path. A marking whose score is undefined (no relaxed plan) is a
dead end: the relaxation over-approximates what the net can do, so none of its successors
reaches the target, and it is not expanded.

A found firing sequence is *replayed on the kernel* (exact rule, exact formula) before it is
reported. The search proves reachability only: an exhausted open list is UNKNOWN (the
unreachability proofs are the explicit search's and the state equation's, which come with
evidence a second path re-checks). Memory is bounded before it is used (``max_bytes``: the
stored markings and their book-keeping, counted per marking).
"""

from __future__ import annotations

import heapq
import random
import time
from collections.abc import Callable

import numpy as np

from pnrd_formal.check.formula import Bound
from pnrd_formal.check.linear import NotLinear, dnf
from pnrd_formal.check.result import Evidence, Reach, ReachAnswer
from pnrd_formal.errors import InputError
from pnrd_formal.limits import CheckLimits
from pnrd_formal.petri.net import PetriNet

_INT64_MAX = (1 << 63) - 1
#: bytes a stored marking costs beyond its packed key (the key's bytes object, the seen-table entry, the parent, depth
#: and transition lists, its entries in the three open lists); tracemalloc's peak over the markings stored on depot
#: pfile5's and pfile6's nets (10,402 and 12,468 markings, the net's arrays taken off) gave 420-490
NODE_OVERHEAD_BYTES = 576
#: markings expanded (and children scored) between two looks at the clock
_CHECK_EVERY = 64
#: pops the helpful list gets in a row after the best score improves (Fast Downward's boost, 1,000)
_BOOST = 1000
_NAME = "best-first"


def _jit():
    try:
        from pnrd_formal.check import _best_first_jit
    except ImportError as exc:  # pragma: no cover - numba is a core dependency
        raise InputError(f"the best-first search needs numba ({exc}); install it with 'pip install numba'") from None
    return _best_first_jit


def pack(m: np.ndarray) -> bytes:
    """The stored form of a marking: a width tag, then bits (0/1 markings) or the narrowest unsigned width."""
    top = int(m.max()) if m.size else 0
    if top <= 1:
        return b"\x00" + np.packbits(m.astype(np.uint8)).tobytes()
    for tag, dtype in ((1, np.uint8), (2, np.uint16), (3, np.uint32)):
        if top <= np.iinfo(dtype).max:
            return bytes((tag,)) + m.astype(dtype).tobytes()
    return b"\x04" + m.astype(np.int64).tobytes()


def unpack(key: bytes, places: int) -> np.ndarray:
    """The marking of :func:`pack`'s ``key`` as int64."""
    tag, body = key[0], key[1:]
    if tag == 0:
        return np.unpackbits(np.frombuffer(body, dtype=np.uint8), count=places).astype(np.int64)
    dtype = {1: np.uint8, 2: np.uint16, 3: np.uint32, 4: np.int64}[tag]
    return np.frombuffer(body, dtype=dtype).astype(np.int64)


class _NetArrays:
    """The net in the arrays the kernels read (built once per net: a chase of many targets searches it often)."""

    def __init__(self, net: PetriNet) -> None:
        from pnrd_formal.petri._firing_jit import enabled_list  # numba loads with the kernels, not at import

        self._enabled_list = enabled_list
        pre_ptr, pre_idx, pre_w, post_ptr, post_idx, _, inh_ptr, inh_idx, inh_w = (
            np.array(a, dtype=np.int64) for a in net.csr())
        np_, nt = len(net.places), len(net.transitions)
        self.pre = (pre_ptr, pre_idx, pre_w)
        self.inh = (inh_ptr, inh_idx, inh_w)
        # the transitions tried per marked place (their first input), and those without inputs
        firsts: list[list[int]] = [[] for _ in range(np_)]
        free = []
        for t in range(nt):
            (firsts[pre_idx[pre_ptr[t]]] if pre_ptr[t + 1] > pre_ptr[t] else free).append(t)
        self.pivots = (*_csr(firsts), np.array(free, dtype=np.int64))
        self.post = (post_ptr, post_idx)
        consumers: list[list[int]] = [[] for _ in range(np_)]
        for t in range(nt):
            for a in range(pre_ptr[t], pre_ptr[t + 1]):
                consumers[pre_idx[a]].append(t)
        self.cons = _csr(consumers)
        # per place: the transitions that add tokens to it, then those that take tokens from it
        up: list[list[int]] = [[] for _ in range(np_)]
        down: list[list[int]] = [[] for _ in range(np_)]
        self.delta: list[tuple[np.ndarray, np.ndarray]] = []
        for t, d in enumerate(net.deltas()):
            idx = np.array([i for i, _ in d], dtype=np.int64)
            val = np.array([c for _, c in d], dtype=np.int64)
            self.delta.append((idx, val))
            for i, c in d:
                (up if c > 0 else down)[i].append(t)
        chg_ptr = np.zeros(2 * np_ + 1, dtype=np.int64)
        chg_tr: list[int] = []
        for i in range(np_):
            chg_tr += up[i]
            chg_ptr[2 * i + 1] = len(chg_tr)
            chg_tr += down[i]
            chg_ptr[2 * i + 2] = len(chg_tr)
        self.chg = (chg_ptr, np.array(chg_tr, dtype=np.int64))
        self.out = np.zeros(max(1, nt), dtype=np.int64)

    def enabled(self, m: np.ndarray) -> np.ndarray:
        """The transitions enabled at ``m`` (indices; a view of a buffer the next call overwrites)."""
        n = self._enabled_list(m, *self.pre, *self.inh, *self.pivots, self.out)
        return self.out[:n]


#: the last net's arrays, with the net they are of (one entry: a chase searches one net many times)
_LAST: list = [None, None]


def net_arrays(net: PetriNet) -> _NetArrays:
    """The kernels' arrays of ``net``, built once for the last net asked (the Parikh realisation shares them)."""
    if _LAST[0] is not net:
        _LAST[:] = [net, _NetArrays(net)]
    return _LAST[1]


class _Arrays:
    """The net (:class:`_NetArrays`, reused for the same net) and the target in the arrays the kernels read."""

    def __init__(self, net: PetriNet, systems: list) -> None:
        base = net_arrays(net)
        self._enabled_list = base._enabled_list
        self.pre, self.inh, self.pivots, self.post = base.pre, base.inh, base.pivots, base.post
        self.cons, self.delta, self.chg = base.cons, base.delta, base.chg
        np_, nt = len(net.places), len(net.transitions)
        dis_ptr, row_ptr, co_idx, co_val, row_bound = [0], [0], [], [], []
        for system in systems:
            for row in system:
                for i, c in row.coef:
                    co_idx.append(i)
                    co_val.append(c)
                row_ptr.append(len(co_idx))
                row_bound.append(row.bound)
            dis_ptr.append(len(row_bound))
        self.target = (np.array(dis_ptr, dtype=np.int64), np.array(row_ptr, dtype=np.int64),
                       np.array(co_idx, dtype=np.int64), np.array(co_val, dtype=np.int64),
                       np.array(row_bound, dtype=np.int64))
        self.work = (np.zeros(np_, dtype=np.int64), np.zeros(nt, dtype=np.int64), np.zeros(np_, dtype=np.int64),
                     np.zeros(nt, dtype=np.int64), np.zeros(max(1, np_), dtype=np.int64))
        self.mark = np.zeros(nt, dtype=np.int64)
        self.stack = np.zeros(max(1, nt), dtype=np.int64)
        self.out = np.zeros(max(1, nt), dtype=np.int64)
        self.stamp = 0

    def score(self, jit, m: np.ndarray) -> int:
        """The relaxed-plan length of ``m`` (-1: no relaxed plan reaches the target)."""
        h, self.stamp = jit.heuristic(m, *self.pre[:2], *self.post, *self.cons, *self.chg, *self.target, *self.work,
                                      self.stamp, self.mark, self.stack)
        return int(h)

    def enabled(self, jit, m: np.ndarray) -> np.ndarray:
        n = self._enabled_list(m, *self.pre, *self.inh, *self.pivots, self.out)
        return self.out[:n]


class _Frontier:
    """The open lists: by score (first come first served among equals), the markings reached by a helpful transition
    (one of the parent's relaxed plan, enabled: Fast Downward's preferred operators, boosted for ``_BOOST`` pops each
    time the best score improves), and type buckets (score, depth) one of which is drawn at random (type-based
    exploration, Xie et al. 2014: it leaves the plateaus and local minima a greedy order stays in). Popped in turn;
    the draws are seeded, so a run repeats."""

    def __init__(self, h0: int) -> None:
        self.scored: list[tuple[int, int]] = [(h0, 0)]
        self.helpful: list[tuple[int, int]] = [(h0, 0)]
        self.types: dict[tuple[int, int], list[int]] = {(h0, 0): [0]}
        self.type_keys: list[tuple[int, int]] = [(h0, 0)]
        self.closed = bytearray(1)
        self.best, self.boost, self.turn = h0, 0, 0
        self.rng = random.Random(0)

    def push(self, k: int, h: int, g: int, helpful: bool) -> None:
        self.closed.append(0)
        heapq.heappush(self.scored, (h, k))
        if helpful:
            heapq.heappush(self.helpful, (h, k))
        bucket = self.types.get((h, g))
        if bucket is None:
            bucket = self.types[(h, g)] = []
            self.type_keys.append((h, g))
        bucket.append(k)
        if h < self.best:
            self.best, self.boost = h, _BOOST

    def _draw(self) -> int | None:
        while self.type_keys:
            i = self.rng.randrange(len(self.type_keys))
            bucket = self.types[self.type_keys[i]]
            if bucket:
                j = self.rng.randrange(len(bucket))
                bucket[j], bucket[-1] = bucket[-1], bucket[j]
                return bucket.pop()
            del self.types[self.type_keys[i]]
            self.type_keys[i] = self.type_keys[-1]
            self.type_keys.pop()
        return None

    def pop(self) -> int | None:
        """The next marking to expand (never one expanded before); None when every list is empty."""
        while self.scored or self.helpful or self.type_keys:
            if self.boost > 0 and self.helpful:
                self.boost -= 1
                which = 1
            else:
                which = self.turn % 3
                self.turn += 1
            if which == 1 and self.helpful:
                k = heapq.heappop(self.helpful)[1]
            elif which == 2 and self.type_keys:
                k = self._draw()
                if k is None:
                    continue
            elif self.scored:
                k = heapq.heappop(self.scored)[1]
            else:
                continue
            if not self.closed[k]:
                self.closed[k] = 1
                return k
        return None


def _csr(lists: list[list[int]]) -> tuple[np.ndarray, np.ndarray]:
    ptr = np.zeros(len(lists) + 1, dtype=np.int64)
    ptr[1:] = np.cumsum([len(x) for x in lists]) if lists else []
    return ptr, np.array([v for x in lists for v in x], dtype=np.int64)


def _bytes_of(net: PetriNet) -> int:
    """Bytes of the kernels' arrays for ``net`` (counted against the memory limit before they are built)."""
    return 8 * (6 * len(net.places) + 8 * len(net.transitions) + 6 * net.arc_count)


_WARM = False


def warm() -> None:
    """Compile (or load from numba's cache) the kernels once per process, on a two-place net (the registry's hook)."""
    global _WARM
    if not _WARM:
        from pnrd_formal.check.formula import Compare, IntConst, TokensCount, bind

        net = PetriNet.from_arcs("warm-up", ["p", "q"], ["t"], [("p", "t", 1), ("t", "q", 1)], {"p": 1})
        search(net, bind(Compare("ge", TokensCount(("q",)), IntConst(1)), net), deadline=time.perf_counter() + 60)
        _WARM = True


def search(net: PetriNet, bound: Bound, *, deadline: float, max_bytes: int = CheckLimits().max_bytes,
           visit: Callable[[np.ndarray, np.ndarray, Callable[[], list[int]]], bool] | None = None) -> ReachAnswer:
    """Look for a marking satisfying ``bound`` by greedy best-first search (see module doc).

    ``visit``, if given, sees every expanded marking: ``visit(m, enabled, path)`` with the
    marking, the transitions enabled there (indices) and a function giving the firing indices
    that lead to it; a true return stops the search (UNKNOWN, "stopped by the caller"). The
    global properties collect what each marking shows on the way (:mod:`global_properties`).
    """
    from pnrd_formal.check.certificate import check_trace

    def path_to(k: int) -> list[int]:
        out = []
        while parent[k] >= 0:
            out.append(via[k])
            k = parent[k]
        return out[::-1]

    t0 = time.perf_counter()

    def unknown(reason: str) -> ReachAnswer:
        return ReachAnswer(Reach.UNKNOWN, _NAME, time.perf_counter() - t0, reason=reason)

    if net.initial is None:
        raise InputError(f"net {net.name} has no initial marking")
    if max(net.initial, default=0) > _INT64_MAX:
        return unknown("the initial marking does not fit in int64")
    try:
        systems = dnf(bound)
    except NotLinear as exc:
        return unknown(f"the target is not linear: {exc}")
    if not systems:
        return unknown("the target holds in no marking (no witness to look for)")
    need = _bytes_of(net)
    if need > max_bytes:
        return unknown(f"the net's arrays ({need:,} bytes) do not fit in the memory limit ({max_bytes:,} bytes)")
    try:
        arrays = _Arrays(net, systems)
    except (InputError, OverflowError) as exc:
        return unknown(f"the net does not fit the compiled search: {exc}")
    jit = _jit()
    places = len(net.places)
    m0 = np.array(net.initial, dtype=np.int64)
    key0 = pack(m0)
    keys, parent, via = [key0], [-1], [-1]
    seen = {key0}  # every marking met, dead ends included (they are never scored again)
    used = len(key0) + NODE_OVERHEAD_BYTES
    h0 = arrays.score(jit, m0)
    if h0 < 0:
        return unknown("no relaxed plan reaches the target from the initial marking (the search has nowhere to go; "
                       "an unreachability proof is the state equation's or the explicit search's)")
    frontier = _Frontier(h0)
    depth = [0]
    expanded = 0
    found = 0 if bound.holds(tuple(net.initial)) else -1
    while found < 0:
        if expanded % _CHECK_EVERY == 0 and time.perf_counter() >= deadline:
            return unknown(f"time limit: no witness after {expanded:,} expansion(s), {len(keys):,} marking(s) stored")
        node = frontier.pop()
        if node is None:
            return unknown(f"the open lists are exhausted after {expanded:,} expansion(s) (the search proves "
                           "reachability only)")
        expanded += 1
        m = unpack(keys[node], places)
        arrays.score(jit, m)  # again: its relaxed plan marks the helpful transitions
        moves = np.sort(arrays.enabled(jit, m))  # in transition order, whatever the pivots
        if visit is not None and visit(m, moves, lambda k=node: path_to(k)):
            return unknown(f"stopped by the caller after {expanded:,} expansion(s)")
        helpful_moves = arrays.mark[moves] == arrays.stamp  # read now: scoring a child re-marks the array
        for n, (j, helpful) in enumerate(zip(moves.tolist(), helpful_moves.tolist())):
            if n % _CHECK_EVERY == _CHECK_EVERY - 1 and time.perf_counter() >= deadline:
                # a marking of a large net enables thousands of transitions, each child scored: the clock is read
                # between children too
                return unknown(f"time limit: no witness after {expanded:,} expansion(s), {len(keys):,} marking(s) "
                               "stored")
            idx, val = arrays.delta[j]
            grows = val > 0
            if grows.any() and np.any(m[idx[grows]] > _INT64_MAX - val[grows]):
                continue  # the firing would leave int64: not a marking this search can hold
            child = m.copy()
            child[idx] += val
            key = pack(child)
            if key in seen:
                continue
            used += len(key) + NODE_OVERHEAD_BYTES
            if used > max_bytes:
                return unknown(f"memory limit: {len(keys):,} marking(s) stored in {max_bytes:,} bytes, no witness")
            seen.add(key)
            h = arrays.score(jit, child)
            if h < 0:
                continue  # a dead end: remembered (so it is not scored again), never expanded
            keys.append(key)
            parent.append(node)
            via.append(j)
            depth.append(depth[node] + 1)
            k = len(keys) - 1
            if h == 0 and bound.holds(tuple(int(v) for v in child)):
                found = k
                break
            frontier.push(k, h, depth[k], helpful)
    trace = tuple(net.transitions[j] for j in path_to(found))
    ok, why = check_trace(net, net.initial, trace, bound)
    if not ok:  # never report a witness the kernel does not confirm
        return unknown(f"witness rejected on replay: {why}")
    return ReachAnswer(Reach.REACHABLE, _NAME, time.perf_counter() - t0,
                       Evidence("trace", f"firing sequence of {len(trace)} step(s) found by best-first search "
                                f"(relaxed-plan heuristic; {expanded:,} expansion(s), {len(keys):,} marking(s)), "
                                "replayed on the kernel", trace, {"expanded": expanded, "stored": len(keys)}))


def prove(net: PetriNet, target: Bound, *, deadline: float, limits: CheckLimits | None = None,
          memo: dict | None = None) -> ReachAnswer:
    """The registry's interface (:mod:`pnrd_formal.check.methods`): search until the deadline, within the memory
    limit."""
    limits = limits or CheckLimits()
    return search(net, target, deadline=deadline, max_bytes=limits.max_bytes)
