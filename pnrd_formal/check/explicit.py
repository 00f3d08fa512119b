"""Explicit-state search over the sparse net: compiled, packed, memory-bounded, never wrapping.

The reachable markings are enumerated breadth first by a numba kernel
(:mod:`pnrd_formal.check._explicit_jit`) straight from the kernel's arcs (``net.csr()``
layout), inhibitor arcs included. Markings are *packed*: each place a field of the narrowest
width (1, 2, 4, ... 32 bits, else int64) that holds every value seen, packed into 64-bit words; a marking that outgrows the
width restarts the search one width up, and an addition that would leave int64 stops it with
UNKNOWN -- a wrapped value is never stored. Memory is bounded before it is allocated
(``max_states``, ``max_bytes``) and reported.

Rows are stored in BFS order, so the first row meeting a target is at the least depth: the
witness is a shortest firing sequence. It is rebuilt from parent pointers and *replayed on the
kernel* (exact firing rule, exact formula evaluation) before it is reported. A target absent
from a *complete* enumeration is unreachable (the proof is the exhaustion). One
:class:`Explorer` serves every property of a net: each query scans the rows already stored
and explores further only when needed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from pnrd_formal.check.formula import Bound, Columns, Deadlock, holds_many, nodes
from pnrd_formal.check.result import Evidence, Reach, ReachAnswer, StateSpaceBounds, StateSpaceResult
from pnrd_formal.errors import InputError
from pnrd_formal.limits import CHECK_MAX_BYTES as MAX_BYTES, CHECK_MAX_STATES as MAX_STATES, CheckLimits
from pnrd_formal.petri.net import PetriNet
_WIDTHS = (1, 2, 4, 8, 16, 32, 64)  # bits per place in a packed marking
_INT64_MAX = (1 << 63) - 1
_MAX_ROWS = (1 << 31) - 1  # a row number fits the uint32 parent, and a table slot keeps a fingerprint bit
_MAX_LOAD = 0.9  # the hash table is never fuller than this (linear probing stays short)
_GROW_LOAD, _AFTER_GROW = 0.7, 0.4  # past 70 % full the table grows to 40 % full (x 1.75)
_BUDGET = 20_000  # at most this many markings expanded between two checks of time and formula
_SCAN_ROWS = 1 << 16  # stored rows a formula is evaluated on at once, between two checks of time
#: seconds one step aims at: the budget adapts to the net (a contest net's expansion costs 50 us, a tiny one's 0.1 us),
#: so the deadline is looked at every few tenths of a second whatever the net
_STEP_S = 0.1


def _jit():
    try:
        from pnrd_formal.check import _explicit_jit
    except ImportError as exc:  # pragma: no cover - numba is a core dependency
        raise InputError(f"the explicit engine needs numba ({exc}); install it with 'pip install numba'") from None
    return _explicit_jit


def _vmax(bits: int) -> int:
    """The largest token count a field of ``bits`` bits holds (64 bits: int64's, never more)."""
    return _INT64_MAX if bits == 64 else (1 << bits) - 1


@dataclass(frozen=True)
class _Compiled:
    """The net in the arrays the compiled kernel reads."""

    pre_ptr: np.ndarray
    pre_idx: np.ndarray
    pre_w: np.ndarray
    d_ptr: np.ndarray
    d_idx: np.ndarray
    d_val: np.ndarray
    inh_ptr: np.ndarray
    inh_idx: np.ndarray
    inh_w: np.ndarray
    piv_ptr: np.ndarray
    piv_tr: np.ndarray
    free_tr: np.ndarray
    #: the word masks of :func:`successors_safe` (None unless every input and output weight is 1)
    masks: tuple[np.ndarray, ...] | None


def _word_masks(ptr: np.ndarray, idx: np.ndarray, keep: np.ndarray) -> tuple[np.ndarray, ...]:
    """Per transition, the 64-bit words its arcs touch in a 1-bit marking and the bits in each.

    Vectorised (a net may have hundreds of thousands of transitions): the kept arcs are grouped
    by (transition, word) -- within a transition the arcs are sorted by place, so a group is a
    run -- and each group's bits are OR-reduced.
    """
    ntr = len(ptr) - 1
    owner = np.repeat(np.arange(ntr, dtype=np.int64), np.diff(ptr))[keep]
    places = idx[keep]
    out_ptr = np.zeros(ntr + 1, dtype=np.int64)
    if places.size == 0:
        return out_ptr, np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.uint64)
    word = places >> 6
    bits = np.left_shift(np.uint64(1), (places & 63).astype(np.uint64))
    start = np.flatnonzero(np.r_[True, (owner[1:] != owner[:-1]) | (word[1:] != word[:-1])])
    out_ptr[1:] = np.cumsum(np.bincount(owner[start], minlength=ntr))
    return out_ptr, word[start].astype(np.int64), np.bitwise_or.reduceat(bits, start)


_NO_INT, _NO_WORD = np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.uint64)


def _phase_arrays(c: _Compiled, safe: bool) -> tuple[np.ndarray, ...]:
    """The nine arrays of ``jit.run`` from ``pre_ptr`` to ``inh_mk``.

    For the safe kernel, its word masks; for the general one, its own input and inhibitor
    pointers with empty arrays in the mask places (the compiled function has one signature).
    """
    if safe:
        return c.masks
    return (c.pre_ptr, _NO_INT, _NO_WORD, _NO_INT, _NO_INT, _NO_WORD, c.inh_ptr, _NO_INT, _NO_WORD)


def compile_net(net: PetriNet) -> _Compiled:
    """The net's arrays for the compiled kernels (also read by :mod:`pnrd_formal.check.walk`)."""
    # writable int64 copies: numba types read-only arrays apart, which would compile (and cache) a
    # second specialisation of the kernel
    pre_ptr, pre_idx, pre_w, post_ptr, post_idx, post_w, inh_ptr, inh_idx, inh_w = (
        np.array(a, dtype=np.int64) for a in net.csr())
    masks = None
    if np.all(pre_w == 1) and np.all(post_w == 1):
        masks = (*_word_masks(pre_ptr, pre_idx, pre_w == 1), *_word_masks(post_ptr, post_idx, post_w == 1),
                 *_word_masks(inh_ptr, inh_idx, inh_w == 1))
    ntr = len(net.transitions)
    # per-transition net change: the kernel's sparse columns of A
    d_ptr = np.zeros(ntr + 1, dtype=np.int64)
    d_idx: list[int] = []
    d_val: list[int] = []
    for j, d in enumerate(net.deltas()):
        for i, c in d:
            d_idx.append(i)
            d_val.append(c)
        d_ptr[j + 1] = len(d_idx)
    pre = net.pre_arcs
    piv: list[list[int]] = [[] for _ in net.places]
    free = []
    for j in range(ntr):
        if pre[j]:
            piv[pre[j][0][0]].append(j)
        else:
            free.append(j)
    piv_ptr = np.zeros(len(net.places) + 1, dtype=np.int64)
    piv_ptr[1:] = np.cumsum([len(x) for x in piv]) if piv else []
    piv_tr = np.array([j for x in piv for j in x], dtype=np.int64)
    return _Compiled(pre_ptr, pre_idx, pre_w, d_ptr, np.array(d_idx, dtype=np.int64),
                     np.array(d_val, dtype=np.int64), inh_ptr, inh_idx, inh_w, piv_ptr, piv_tr,
                     np.array(free, dtype=np.int64), masks)


_WARM = False


def _warm() -> None:
    """Compile (or load from numba's cache) the kernels once per process, on one-place nets.

    One token runs :func:`successors_safe`, two tokens (2-bit fields) the general :func:`successors`;
    each also rebuilds its graph's edges (:meth:`Explorer.successor_graph`).
    """
    global _WARM
    if not _WARM:
        tiny = PetriNet.from_arcs("warm-up", ["p"], ["t"], [("p", "t", 1)], {"p": 1})
        for tokens in (1, 2):
            ex = Explorer.__new__(Explorer)
            ex._setup(tiny, (tokens,), 10, MAX_BYTES)
            ex.exhaust()
            _jit().maxima(ex.words, ex.count, ex.pos_w, ex.pos_s, ex.bits)
            ex.successor_graph()
            ex.first_changes(float("inf"))
        _WARM = True


#: the registry's warm-up hook (:func:`pnrd_formal.check.methods.warm`)
warm = _warm


class Explorer:
    """A resumable BFS of one net's reachable markings (see module doc)."""

    def __init__(self, net: PetriNet, initial: tuple[int, ...] | None = None, *, max_states: int = MAX_STATES,
                 max_bytes: int = MAX_BYTES) -> None:
        m0 = initial if initial is not None else net.initial
        if m0 is None:
            raise InputError(f"net {net.name} has no initial marking")
        _warm()  # compile before any time limit starts counting
        self._setup(net, m0, max_states, max_bytes)

    def _setup(self, net: PetriNet, m0, max_states: int, max_bytes: int) -> None:
        self.net = net
        self.m0 = tuple(int(v) for v in m0)
        self.max_states = max_states
        self.max_bytes = max_bytes
        top = max(self.m0, default=0)
        self.overflow = top > _INT64_MAX
        self.stopped = ""  # why the search cannot go on ('' while it can)
        self._by_place: dict[int, list[int]] | None = None
        #: bytes each stored row costs beyond the store in a structure built over it (a reachability graph's edges and
        #: work, set by :class:`~pnrd_formal.check.graph.Graph`): the search stores rows only within what that leaves
        self.reserve_per_row = 0.0
        self.words = self.parent = self.dead = self.table = None
        try:
            self.code = compile_net(net)
        except (InputError, OverflowError):  # an arc weight beyond int64: this engine cannot, others may
            self.code = None
            self.overflow = True
        self._start(next((w for w in _WIDTHS if _vmax(w) >= top), 64))

    # -- storage ----------------------------------------------------------------------------

    def _words(self, bits: int) -> int:
        per = 64 // bits
        return max(1, -(-len(self.net.places) // per))

    def _row_bytes(self) -> float:
        """Bytes of one stored marking beside its table slot: the packed words, the parent row, the dead bit."""
        return 8 * self._words(self.bits) + 4 + 1 / 8

    def _batch_row_bytes(self) -> int:
        return 8 * self._words(self.bits) + 8 + 8  # successor, parent, hash

    def _alloc_batch(self, rows: int) -> None:
        self.buf = self.bpar = self.slot = None  # the old batch is freed before the new one is allocated
        self.buf = np.zeros((rows, self._words(self.bits)), dtype=np.uint64)
        self.bpar = np.zeros(rows, dtype=np.int64)
        self.slot = np.zeros(rows, dtype=np.uint64)
        self.batch_bytes = rows * self._batch_row_bytes()

    def _start(self, bits: int) -> None:
        self.bits = bits
        per = 64 // bits
        idx = np.arange(len(self.net.places), dtype=np.int64)
        self.pos_w = idx // per
        self.pos_s = ((idx % per) * bits).astype(np.uint64)
        self.state = np.zeros(3, dtype=np.int64)
        self.out = np.zeros(4, dtype=np.int64)
        self.complete = False
        self.table_at_max = False  # the hash table may not grow any more: the kernel fills it to _MAX_LOAD
        self.words = self.parent = self.dead = self.table = None  # a restart frees the old store first
        self._succ = None  # the edges being rebuilt (successor_graph), for a complete store only
        self.first = np.full(len(self.net.transitions), -1, dtype=np.int64)
        if self.overflow:
            self.stopped = "the initial marking or an arc weight does not fit in int64"
            self.cap = self.max_slots = 1
            self.fpbits = 31
            self._alloc_store()
            self._alloc_batch(1)
            return
        # batches of up to about 4 MiB (an eighth of a small limit): large enough that the probes overlap,
        # small enough for the caches
        self.batch_rows = max(64, min(self.max_states, min(4 << 20, self.max_bytes // 8) // self._batch_row_bytes()))
        self._alloc_batch(min(self.batch_rows, 4096))
        # the most rows: beside the largest batch, each row with its slot in a table at most _MAX_LOAD full
        room = self.max_bytes - self.batch_rows * self._batch_row_bytes()
        self.cap = max(1, min(self.max_states, _MAX_ROWS, int(room // (self._row_bytes() + 4 / _MAX_LOAD))))
        self.max_slots = max(2, int((room - self.cap * self._row_bytes()) // 4), -(-self.cap * 10 // 9) + 1)
        self.fpbits = 32 - self.cap.bit_length()  # row + 1 <= cap fits the slot's high bits
        self._alloc_store()
        self.words[0] = self._pack(self.m0)
        self._new_table(min(self.max_slots, 1 << 14), 1)
        self.state[1] = 1

    def _alloc_store(self) -> None:
        """Allocate the store for ``cap`` rows at once: zeroed pages are mapped lazily, so only rows written cost
        memory, and the store never moves (no copy on growth, no peak of old and new)."""
        self.words = np.zeros((self.cap, self._words(self.bits)), dtype=np.uint64)
        self.parent = np.zeros(self.cap, dtype=np.uint32)
        self.dead = np.zeros((self.cap + 7) // 8, dtype=np.uint8)
        if self.table is None:
            self.table = np.zeros(2, dtype=np.uint32)

    def _new_table(self, slots: int, count: int) -> None:
        self.table = None  # freed before the larger one is allocated
        self.table = np.zeros(slots, dtype=np.uint32)
        _jit().rehash(self.words, count, self.table, self.fpbits)

    def _grow_table(self, need: int) -> bool:
        """Grow the table so that ``need`` more rows keep it at most 40 % full (within the limits); False if it
        cannot grow at all."""
        slots = self.table.shape[0]
        fit = int((self.max_bytes - self.batch_bytes - (self.count + need) * (self._row_bytes() + self.reserve_per_row))
                  // 4)
        new = min(self.max_slots, fit, max(slots + 1, int((self.count + need) / _AFTER_GROW) + 1))
        if new <= slots:
            return False
        self._new_table(new, self.count)
        return True

    def _grow_at(self) -> int:
        """Rows past which the kernel returns GROW (never, once the table is at its largest)."""
        if self.table_at_max or self.table.shape[0] >= self.max_slots:
            return 1 << 62
        return int(self.table.shape[0] * _GROW_LOAD)

    def _cap_now(self) -> int:
        """Rows the store may hold now: the allocation, the table's load, the memory left beside table and batch (and
        beside what a graph over the store reserves a row)."""
        left = int((self.max_bytes - self.table.nbytes - self.batch_bytes) // (self._row_bytes() + self.reserve_per_row))
        return max(1, min(self.cap, int(self.table.shape[0] * _MAX_LOAD), left))

    def _pack(self, m: tuple[int, ...]) -> np.ndarray:
        per = 64 // self.bits
        row = [0] * self._words(self.bits)
        for i, v in enumerate(m):
            row[i // per] |= v << ((i % per) * self.bits)
        return np.array(row, dtype=np.uint64)

    def column(self, i: int, lo: int = 0, hi: int | None = None) -> np.ndarray:
        """Tokens of place ``i`` in rows ``lo..hi`` (unpacked, int64)."""
        per = 64 // self.bits
        hi = self.count if hi is None else hi
        col = self.words[lo:hi, i // per]
        if self.bits == 64:
            return col.astype(np.int64)
        out = np.right_shift(col, np.uint64((i % per) * self.bits))  # one array: shifted, masked, read as int64
        np.bitwise_and(out, np.uint64((1 << self.bits) - 1), out=out)
        return out.view(np.int64)

    def columns(self, lo: int, hi: int, *, max_cache_bytes: int | None = None) -> Columns:
        return Columns(hi - lo, lambda i: self.column(i, lo, hi), total=lambda ps: self.total(ps, lo, hi),
                       max_cache_bytes=max_cache_bytes)

    def total(self, places: tuple[int, ...], lo: int, hi: int) -> np.ndarray | None:
        """Tokens of ``places`` summed per row of ``lo..hi`` (int64, exact), unpacked a block of rows at a time;
        None when the sum could pass 2**62 (the caller sums exact columns instead)."""
        if self.bits == 64 or len(places) * ((1 << self.bits) - 1) >= 1 << 62:
            return None
        idx = np.asarray(places, dtype=np.int64)
        per = 64 // self.bits
        out = np.empty(hi - lo, dtype=np.int64)
        if self.bits == 1 and hasattr(np, "bitwise_count") and len(set(places)) == len(places):
            # one bit a place: the sum is the set bits of each row under the places' mask, a word at a time
            masks = np.zeros(self.words.shape[1], dtype=np.uint64)
            np.bitwise_or.at(masks, idx // 64, np.left_shift(np.uint64(1), (idx % 64).astype(np.uint64)))
            used = np.flatnonzero(masks)
            block = max(1, (8 << 20) // (8 * max(1, len(used))))
            for a in range(lo, hi, block):
                b = min(hi, a + block)
                out[a - lo:b - lo] = np.bitwise_count(self.words[a:b][:, used] & masks[used]).sum(axis=1,
                                                                                               dtype=np.int64)
            return out
        wd, sh = idx // per, ((idx % per) * self.bits).astype(np.uint64)
        mask = np.uint64((1 << self.bits) - 1)
        block = max(1, (8 << 20) // (8 * len(idx)))  # about 8 MiB of unpacked fields at a time
        for a in range(lo, hi, block):
            b = min(hi, a + block)
            out[a - lo:b - lo] = ((self.words[a:b][:, wd] >> sh) & mask).sum(axis=1, dtype=np.int64)
        return out

    def dead_flags(self, lo: int = 0, hi: int | None = None) -> np.ndarray:
        """Whether each of rows ``lo..hi`` was expanded and has no successor (bool array)."""
        hi = self.expanded if hi is None else hi
        if hi <= lo:
            return np.zeros(0, dtype=bool)
        bits = np.unpackbits(self.dead[lo >> 3:(hi + 7) >> 3], bitorder="little")  # one byte a row, no index arrays
        return bits[lo & 7:(lo & 7) + hi - lo].view(bool)

    def _grow_batch(self, need: int) -> bool:
        """Make the batch hold the ``need`` successors of one marking; False past a quarter of the memory limit."""
        size = need * self._batch_row_bytes()
        if size > self.max_bytes // 4 or self.count * self._row_bytes() + self.table.nbytes + size > self.max_bytes:
            return False
        self._alloc_batch(need)
        return True

    @property
    def count(self) -> int:
        """Markings stored so far."""
        return int(self.state[1])

    @property
    def expanded(self) -> int:
        """Markings whose successors have all been stored."""
        return int(self.state[0])

    @property
    def edges(self) -> int:
        """Firings counted from the expanded markings (edges of the reachability graph)."""
        return int(self.state[2])

    @property
    def memory_bytes(self) -> int:
        """Bytes in use: the rows stored (markings, parents, dead bits), the hash table, the batch buffer."""
        n = self.count
        return int(n * 8 * self.words.shape[1] + 4 * n + (n + 7) // 8 + self.table.nbytes + self.batch_bytes
                   + self.first.nbytes)

    @property
    def bytes_per_marking(self) -> float:
        """:attr:`memory_bytes` over the markings stored."""
        return self.memory_bytes / max(1, self.count)

    # -- search -----------------------------------------------------------------------------

    def _args(self) -> tuple:
        """The arguments of the kernels after the batch: the layout, the phase arrays and the net's arrays."""
        c = self.code
        safe = self.bits == 1 and c.masks is not None
        return (self.pos_w, self.pos_s, self.bits, safe, *_phase_arrays(c, safe), c.pre_idx, c.pre_w, c.d_ptr,
                c.d_idx, c.d_val, c.inh_idx, c.inh_w, c.piv_ptr, c.piv_tr, c.free_tr, _vmax(self.bits))

    def step(self, deadline: float) -> bool:
        """Explore up to one budget of markings; return False when nothing more can be explored."""
        if self.complete or self.stopped:
            return False
        if time.perf_counter() >= deadline:
            return False
        jit, out = _jit(), self.out
        want = min(self.batch_rows, max(4096, self.count))  # the batch grows with the store
        if self.buf.shape[0] < want:
            self._alloc_batch(want)
        budget = getattr(self, "_budget", 32)  # small first: one expansion of a contest net may cost a millisecond
        before, t0 = self.expanded, time.perf_counter()
        status = jit.run(self.words, self.table, self.fpbits, self.parent, self.dead, self.first, self.state, out,
                         budget, self._grow_at(), self._cap_now(), self.buf, self.bpar, self.slot, *self._args())
        spent = time.perf_counter() - t0
        if self.expanded - before >= budget // 2:  # a full step: aim the next one at _STEP_S
            self._budget = max(16, min(_BUDGET, 4 * budget, int(budget * _STEP_S / max(spent, 1e-6))))
        if status == jit.DONE:
            self.complete = True
            return False
        if status == jit.GROW:
            if not self._grow_table(self.buf.shape[0]):
                self.table_at_max = True  # fill the table up to _MAX_LOAD instead
            return True
        if status == jit.WIDEN:
            self._start(_WIDTHS[_WIDTHS.index(self.bits) + 1])  # restart one width up: simpler than repacking
            return True
        if status == jit.OVERFLOW:
            self.stopped = "a marking needs more than int64 tokens in a place (exact value not representable here)"
            return False
        if status == jit.BUFFER and not self._grow_batch(int(out[3])):
            self.stopped = (f"one marking may have {int(out[3]):,} successors: a batch of them would need more than "
                            f"a quarter of the memory limit ({self.max_bytes:,} bytes)")
            return False
        if status == jit.FULL:
            need = int(out[3])
            if self.count + need <= self.cap and self._grow_table(need):
                return True
            beside = (f", {self.reserve_per_row:,.0f} bytes a marking kept for the graph over them"
                      if self.reserve_per_row else "")
            self.stopped = (f"state limit reached: {self.count:,} markings stored ({self.memory_bytes:,} bytes{beside}; "
                            f"limits {self.max_states:,} states, {self.max_bytes:,} bytes)")
            return False
        return True

    def exhaust(self, deadline: float = float("inf")) -> None:
        """Explore until the search completes, stops at a limit, or ``deadline`` passes."""
        while self.step(deadline):
            pass

    def rows_ready(self, uses_deadlock: bool) -> int:
        """Rows on which a formula can be evaluated (deadlock needs the row's successors counted)."""
        return self.expanded if uses_deadlock else self.count

    def find(self, bound: Bound, deadline: float) -> int | None:
        """Return the first row (least depth) satisfying ``bound``, exploring as far as needed; None if none yet."""
        uses_dead = _uses_deadlock(bound)
        checked = 0
        bits = self.bits
        while True:
            if self.bits != bits:  # restarted one width up: the rows are renumbered from scratch
                bits, checked = self.bits, 0
            ready = self.rows_ready(uses_dead)
            if ready > checked:  # in chunks, so that a long scan of stored rows still meets the deadline
                hi = min(ready, checked + _SCAN_ROWS)
                dead = self.dead_flags(checked, hi) if uses_dead else None
                hits = np.flatnonzero(holds_many(bound, self.columns(checked, hi), dead))
                if hits.size:
                    return checked + int(hits[0])
                checked = hi
                if hi < ready:
                    if time.perf_counter() >= deadline:
                        return None
                    continue
            if not self.step(deadline):
                if self.rows_ready(uses_dead) > checked:
                    continue
                return None

    def first_changes(self, deadline: float) -> np.ndarray:
        """For each place, the first stored row (least depth) where its tokens differ from the initial marking's,
        or -1 (none among the rows scanned before ``deadline``)."""
        out = np.full(len(self.net.places), -1, dtype=np.int64)
        m0row = self._pack(self.m0)
        jit = _jit()
        for lo in range(0, self.count, 1 << 18):
            if jit.first_change(self.words, lo, min(self.count, lo + (1 << 18)), m0row, self.pos_w, self.pos_s,
                                self.bits, out) == 0 or time.perf_counter() >= deadline:
                break
        return out

    def marking(self, row: int) -> tuple[int, ...]:
        """The marking of ``row`` (exact ints)."""
        w = self.words[row]
        if self.bits == 64:
            return tuple(int(v) for v in w[self.pos_w])
        mask = np.uint64((1 << self.bits) - 1)
        return tuple(int(v) for v in (w[self.pos_w] >> self.pos_s) & mask)

    def path_rows(self, row: int) -> list[int]:
        """The rows from the initial marking (row 0) to ``row`` along the parent pointers."""
        out = [row]
        while row > 0:
            row = int(self.parent[row])
            out.append(row)
        return out[::-1]

    def transition_between(self, before: tuple[int, ...], after: tuple[int, ...]) -> int:
        """A transition whose firing in ``before`` gives ``after`` (by the kernel's rule), or -1 if none.

        The store keeps no transition per row: the step is recovered from the two markings,
        trying only the transitions that change the first place that changed.
        """
        from pnrd_formal.errors import NotEnabled
        from pnrd_formal.petri.firing import fire_index

        if self._by_place is None:
            self._by_place = {}
            for j, d in enumerate(self.net.deltas()):
                for i, _ in d:
                    self._by_place.setdefault(i, []).append(j)
        first = next((i for i, (a, b) in enumerate(zip(before, after)) if a != b), None)
        candidates = self._by_place.get(first, []) if first is not None else range(len(self.net.transitions))
        for j in candidates:
            try:
                if fire_index(self.net, before, j) == after:
                    return j
            except NotEnabled:
                continue
        return -1

    def path(self, rows: list[int]) -> tuple[str, ...]:
        """The transitions between consecutive rows of a path of the graph (``?`` where no transition fits)."""
        ms = [self.marking(r) for r in rows]
        names = []
        for a, b in zip(ms, ms[1:]):
            j = self.transition_between(a, b)
            names.append(self.net.transitions[j] if j >= 0 else "?")
        return tuple(names)

    def trace(self, row: int) -> tuple[str, ...]:
        """The firing sequence from the initial marking to ``row`` (transition ids)."""
        return self.path(self.path_rows(row))

    def successor_graph(self, deadline: float = float("inf"), *, partial: bool = False
                        ) -> tuple[np.ndarray, np.ndarray] | None:
        """The graph's edges as CSR row numbers ``(succ_ptr, succ)``, recomputed from the stored markings.

        The search stores no edges; they are rebuilt here, for the graph algorithms (CTL,
        liveness), in steps of about a tenth of a second, for the expanded rows (their
        successors are all stored; the other rows get no edges): a call stopped by ``deadline``
        returns None and the next one goes on from there, and once the search has gone further
        only the rows expanded since are added. None when the search is not complete (and not
        ``partial``) or the edges do not fit the memory limit beside the store (4 bytes an edge,
        8 a marking).
        """
        if not self.complete and not partial:
            return None
        n, upto, e = self.count, self.expanded, self.edges
        if self.memory_bytes + 16 * (n + 1) + 4 * e > self.max_bytes:
            return None
        st = self._succ
        if st is None:
            # sized once for the most rows and edges the limit allows: zeroed pages are mapped when first written, so
            # only the rows and edges present cost memory, and the arrays never move (no copy of old and new)
            st = self._succ = {"deg": np.zeros(self.cap + 1, dtype=np.int64),
                               "succ": np.zeros(max(e, self.max_bytes // 4 + 1), dtype=np.int32),
                               "row": 0, "at": 0, "chunk": 4096}
        jit = _jit()
        out = np.zeros(4, dtype=np.int64)
        while st["row"] < upto:
            if time.perf_counter() >= deadline:
                return None
            hi = min(upto, st["row"] + st["chunk"])
            t0 = time.perf_counter()
            status, st["at"] = jit.successor_rows(self.words, self.table, self.fpbits, n, self.dead, self.first, out,
                                                  self.buf, self.bpar, self.slot, *self._args(), st["row"], hi,
                                                  st["at"], st["deg"], st["succ"])
            if status != jit.DONE:  # pragma: no cover - the successors of an expanded row are stored
                raise RuntimeError(f"successor graph not closed (status {status} at row {st['row']})")
            spent = time.perf_counter() - t0
            st["chunk"] = max(256, min(1 << 22, int((hi - st["row"]) * _STEP_S / max(spent, 1e-6))))
            st["row"] = hi
        ptr = np.cumsum(st["deg"][:n + 1])
        if ptr[n] != e:  # pragma: no cover - every firing counted by the search is found again
            raise RuntimeError(f"successor graph has {int(ptr[n])} of {e} edges")
        return ptr, st["succ"][:e]


def _uses_deadlock(bound: Bound) -> bool:
    return any(isinstance(g, Deadlock) for g in nodes(bound.formula))


def replay(net: PetriNet, m0: tuple[int, ...], trace: tuple[str, ...], bound: Bound) -> tuple[bool, str]:
    """Replay ``trace`` on the kernel and evaluate the target exactly; return (ok, why not)."""
    from pnrd_formal.check.certificate import check_trace

    return check_trace(net, m0, trace, bound)


def search(net: PetriNet, bound: Bound, *, timeout: float, explorer: Explorer | None = None,
           max_states: int = MAX_STATES, max_bytes: int = MAX_BYTES) -> ReachAnswer:
    """Decide whether a marking satisfying ``bound`` is reachable by explicit search (see module doc)."""
    ex = explorer if explorer is not None else Explorer(net, max_states=max_states, max_bytes=max_bytes)
    t0 = time.perf_counter()
    row = ex.find(bound, t0 + timeout)
    secs = time.perf_counter() - t0
    width = f"{ex.bits}-bit"
    if row is not None:
        trace = ex.trace(row)
        ok, why = replay(net, ex.m0, trace, bound)
        if not ok:  # never report a witness the kernel does not confirm
            return ReachAnswer(Reach.UNKNOWN, "explicit", secs, reason=f"witness rejected on replay: {why}")
        return ReachAnswer(Reach.REACHABLE, "explicit", secs,
                           Evidence("trace", f"shortest firing sequence of {len(trace)} step(s), replayed on the "
                                    "kernel", trace, {"markings_stored": ex.count}))
    if ex.complete:
        return ReachAnswer(Reach.UNREACHABLE, "explicit", secs,
                           Evidence("exhaustive", f"all {ex.count:,} reachable markings visited ({width} packed, "
                                    f"{ex.memory_bytes:,} bytes); none satisfies the target",
                                    certificate={"states": ex.count, "edges": ex.edges,
                                                 "memory_bytes": ex.memory_bytes}))
    reason = ex.stopped or f"time limit after {ex.count:,} markings ({ex.memory_bytes:,} bytes)"
    return ReachAnswer(Reach.UNKNOWN, "explicit", secs, reason=reason)


def prove(net: PetriNet, target: Bound, *, deadline: float, limits: CheckLimits | None = None,
          memo: dict | None = None) -> ReachAnswer:
    """The registry's interface (:mod:`pnrd_formal.check.methods`): one :class:`Explorer` per net, kept in ``memo``."""
    limits = limits or CheckLimits()
    ex = memo.get("explicit") if memo is not None else None
    if ex is None or ex.net is not net:
        ex = Explorer(net, max_states=limits.max_states, max_bytes=limits.max_bytes)
        if memo is not None:
            memo["explicit"] = ex
    return search(net, target, timeout=deadline - time.perf_counter(), explorer=ex)


def _maxima_exact(ex: Explorer) -> tuple[int, int]:
    """(most tokens in one place, most in one marking) with exact Python sums (64-bit fields may overflow int64)."""
    place_max, marking_max = 0, 0
    for lo in range(0, ex.count, 1 << 16):  # in chunks: one int64 column and one exact total per chunk
        hi = min(ex.count, lo + (1 << 16))
        total = np.zeros(hi - lo, dtype=object)
        for i in range(len(ex.net.places)):
            col = ex.column(i, lo, hi)
            place_max = max(place_max, int(col.max()))
            total = total + col.astype(object)
        marking_max = max(marking_max, int(total.max()))
    return place_max, marking_max


def _maxima(ex: Explorer) -> tuple[int, int]:
    """(most tokens in one place, most in one marking) over the rows stored, exact."""
    if ex.bits < 64 and len(ex.net.places) < (1 << 31):
        return tuple(int(v) for v in _jit().maxima(ex.words, ex.count, ex.pos_w, ex.pos_s, ex.bits))
    return _maxima_exact(ex)


def state_space(net: PetriNet, *, timeout: float, max_states: int = MAX_STATES,
                max_bytes: int = MAX_BYTES) -> StateSpaceResult:
    """Enumerate the reachability graph (MCC StateSpace): states, edges, max tokens in a place and a marking.

    An incomplete enumeration reports no figure as exact: the counts and maxima over the
    markings it stored (all reachable) are lower bounds, kept apart in ``lower_bounds``.
    """
    _warm()  # compiling (or loading the compiled kernels) is not part of the measured time
    t0 = time.perf_counter()
    ex = Explorer(net, max_states=max_states, max_bytes=max_bytes)
    ex.exhaust(t0 + timeout)
    place_max, marking_max = _maxima(ex)
    secs = time.perf_counter() - t0
    if not ex.complete:
        reason = ex.stopped or f"time limit ({timeout:g} s) after {ex.count:,} markings"
        return StateSpaceResult(net.name, False, None, None, None, None, secs, ex.memory_bytes,
                                f"not completed: {reason}",
                                lower_bounds=StateSpaceBounds(ex.count, ex.edges, place_max, marking_max))
    return StateSpaceResult(net.name, True, ex.count, ex.edges, place_max, marking_max, secs, ex.memory_bytes)
