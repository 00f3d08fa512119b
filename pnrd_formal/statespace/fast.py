"""The fast engine: a numba-compiled, level-synchronous BFS of the n-block state space.

Design (docs/statespace.md has the figures):

- **Perfect ranking instead of a hash set.** States of n labelled blocks are "sets of
  lists"; :func:`_rank` maps each one to a unique integer in ``[0, S(n))`` and
  :func:`_unrank` maps it back. The visited set is then a plain byte array indexed by
  rank, holding the state's BFS level + 1 (0 = not reached): 1 byte a state, no keys, no
  collisions, no resizing. n = 11 (824 M states) needs 824 MB where a hash set of
  64-bit keys at a sane load factor would need 8-16 GiB plus frontier queues.
- **Still a real BFS over the reachability graph.** Nothing is enumerated by counting:
  only the initial state (all blocks on the table) is marked at the start; level d + 1 is
  exactly the set of unmarked states obtained by *firing a move* from a level-d state.
  Every move of every reached state is generated, ranked and looked up, and counted as
  one transition. The rank is only the address of a state in the visited array.
- **Parallel without atomics.** A level is expanded by ``prange`` over slices of the rank
  space. Two threads that reach the same new state both write the same byte value, so
  the race is benign; states are counted afterwards by scanning the array (a state is
  counted when its level is expanded), never by the racing writers.
- **Encoding.** Inside the kernel a state is its set of stacks keyed by each stack's
  smallest block: a key bitmask plus, per key, the members (bitmask), the height and the
  rank of the bottom-to-top order. Moving a top block touches two stacks; the successor's
  rank is the sum of per-stack terms, each O(1) with popcount / pext (BMI2) and tables,
  so ranking a successor costs O(number of stacks) with no inner loops. n <= 15.

Ranking ("sets of lists", recursively on the stack of the smallest remaining block b):
with m blocks left and b's stack holding j others,

    rank = OFF[m, j] + (subset * (j+1)! + order) * S(m-1-j) + rank(rest)

where ``OFF[m, j] = sum_{i<j} C(m-1, i) (i+1)! S(m-1-i)`` counts the states whose b-stack
is smaller, ``subset`` is the colex rank of the j companions among the other m - 1
blocks, ``order`` the rank of the stack's bottom-to-top order in the insertion code
(digit k = how many blocks below position k are smaller than the block at k, weight k!,
so pushing or popping a top changes it by one term), and ``rest`` the remaining blocks.
Each term is bounded by the next, so the map is a bijection onto ``[0, S(n))`` (tested
exhaustively against brute force for small n). The sum does not depend on the order the
stacks are visited in, which is what makes the per-stack terms independent.
"""

from __future__ import annotations

import mmap
import time
from collections.abc import Callable
from typing import NamedTuple
from math import comb, factorial

import numpy as np

from pnrd_formal import jit  # before the kernels: where numba caches them, which threads it uses
from llvmlite import ir
from numba import njit, prange, set_parallel_chunksize, types
from numba.core import cgutils
from numba.extending import intrinsic

from pnrd_formal.errors import InputError
from pnrd_formal.blocks.counting import state_count


#: largest n: the full decoder packs a stack's order 4 bits a block; the colex tables have 2**(n-1)
#: entries (past 12 blocks the visited array would not fit in a 24 GiB machine anyway)
MAX_BLOCKS = 15

#: slices of the rank space per prange task: small enough to balance two threads
_SLICE = 1 << 14


@intrinsic
def _popcount(typingctx, x):  # type: ignore[no-untyped-def]
    """Count set bits with the CPU instruction (llvm.ctpop)."""
    if not isinstance(x, types.Integer):
        return None

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        return builder.ctpop(args[0])

    return x(x), codegen


@intrinsic
def _ctz(typingctx, x):  # type: ignore[no-untyped-def]
    """Index of the lowest set bit (llvm.cttz); callers never pass 0."""
    if not isinstance(x, types.Integer):
        return None

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        return builder.cttz(args[0], ir.Constant(ir.IntType(1), 1))

    return x(x), codegen


@intrinsic
def _clz(typingctx, x):  # type: ignore[no-untyped-def]
    """Number of leading zero bits (llvm.ctlz); callers never pass 0."""
    if not isinstance(x, types.Integer):
        return None

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        return builder.ctlz(args[0], ir.Constant(ir.IntType(1), 1))

    return x(x), codegen


def _bmi2_intrinsic(name: str):  # type: ignore[no-untyped-def]
    """Make a numba intrinsic calling the BMI2 instruction ``name`` (pext / pdep) on two uint64s."""

    @intrinsic
    def bmi2(typingctx, a, b):  # type: ignore[no-untyped-def]
        def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
            i64 = ir.IntType(64)
            fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(i64, [i64, i64]),
                                                f"llvm.x86.bmi.{name}.64")
            return builder.call(fn, args)

        return types.uint64(types.uint64, types.uint64), codegen

    return bmi2


@njit(cache=True)
def _pext_soft(src, mask):  # type: ignore[no-untyped-def]
    """Gather the bits of ``src`` at the set positions of ``mask`` into the low bits (portable pext)."""
    out = np.uint64(0)
    k = np.uint64(0)
    while mask:
        low = mask & (~mask + np.uint64(1))
        if src & low:
            out |= np.uint64(1) << k
        k += np.uint64(1)
        mask &= mask - np.uint64(1)
    return out


@njit(cache=True)
def _pdep_soft(src, mask):  # type: ignore[no-untyped-def]
    """Scatter the low bits of ``src`` to the set positions of ``mask`` (portable pdep)."""
    out = np.uint64(0)
    k = np.uint64(0)
    while mask:
        low = mask & (~mask + np.uint64(1))
        if (src >> k) & np.uint64(1):
            out |= low
        k += np.uint64(1)
        mask &= mask - np.uint64(1)
    return out


def _has_bmi2() -> bool:
    try:
        import llvmlite.binding as llvm

        return bool(llvm.get_host_cpu_features().get("bmi2"))
    except Exception:  # unknown host: take the portable path
        return False


# Decision: one instruction each on x86 with BMI2 (this machine), a short loop elsewhere.
if _has_bmi2():
    _pext = _bmi2_intrinsic("pext")
    _pdep = _bmi2_intrinsic("pdep")
else:  # pragma: no cover - depends on the CPU
    _pext = _pext_soft
    _pdep = _pdep_soft


class Tables(NamedTuple):
    """Ranking tables for n blocks (see the module docstring)."""

    fact: np.ndarray     # k!
    count: np.ndarray    # S(m), states of m blocks
    off: np.ndarray      # OFF[m, j]
    colex: np.ndarray    # colex rank of a subset (bitmask) of {0..n-2}
    uncolex: np.ndarray  # subsets of size j in colex order, from uncolex_at[j]
    uncolex_at: np.ndarray
    invfact: np.ndarray  # 1 / k! as float64, for division by multiplication
    invcount: np.ndarray  # 1 / S(m)


def _tables(n: int) -> Tables:
    """Build the ranking tables for n blocks."""
    size = MAX_BLOCKS + 2
    fact = np.array([factorial(i) for i in range(size)], dtype=np.int64)
    count = np.array([state_count(m) for m in range(size)], dtype=np.int64)
    off = np.zeros((size, size), dtype=np.int64)
    for m in range(1, size):
        acc = 0
        for j in range(m):
            off[m, j] = acc
            acc += comb(m - 1, j) * factorial(j + 1) * state_count(m - 1 - j)
        off[m, m] = acc
        if acc != state_count(m):  # the recursion must partition the states exactly
            raise RuntimeError(f"ranking offsets do not add up for m={m}")
    bits = max(n - 1, 0)
    colex = np.zeros(1 << bits, dtype=np.int64)
    by_size: list[list[int]] = [[] for _ in range(bits + 1)]
    for mask in range(1 << bits):
        members = [p for p in range(bits) if mask >> p & 1]
        colex[mask] = sum(comb(p, i + 1) for i, p in enumerate(members))
        by_size[len(members)].append(mask)
    uncolex = np.zeros(1 << bits, dtype=np.int64)
    uncolex_at = np.zeros(bits + 2, dtype=np.int64)
    at = 0
    for j, masks in enumerate(by_size):
        uncolex_at[j] = at
        for mask in masks:
            uncolex[at + colex[mask]] = mask
        at += len(masks)
    uncolex_at[bits + 1] = at
    return Tables(fact, count, off, colex, uncolex, uncolex_at, 1.0 / fact.astype(np.float64),
                  1.0 / count.astype(np.float64))


# A state inside the kernel is a set of stacks keyed by their smallest block b: ``mins`` is the
# bitmask of keys; MEM[b] the members (bitmask), SIZE[b], SEQ[b] the bottom-to-top order packed 4
# bits a block, ORD[b] the order's insertion-code rank (digit k = how many blocks below position k
# are smaller than the block at k, weight k!), which changes in O(1) when a top is pushed or popped.


@njit(cache=True, inline="always")
def _rank(mins, mem_, size_, ord_, fact, count, off, colex):  # type: ignore[no-untyped-def]
    """Rank a state given as stacks keyed by their smallest block (see the module docstring)."""
    one = np.uint64(1)
    rem = np.uint64(0)
    r = np.int64(0)
    mm = mins
    while mm:
        b = np.int64(63 - _clz(mm))  # the largest key first: ``rem`` grows from the last stack back
        bit = one << np.uint64(b)
        mm &= ~bit
        mem = mem_[b]
        s = size_[b]
        rem |= mem
        m = np.int64(_popcount(rem))
        sub = colex[np.int64(_pext(mem & ~bit, rem & ~bit))]
        r += off[m, s - 1] + (sub * fact[s] + ord_[b]) * count[m - s]
    return r


@njit(cache=True)
def _unrank(r, n, mem_, size_, seq_, ord_, fact, count, off, uncolex, uncolex_at):  # type: ignore[no-untyped-def]
    """Decode rank ``r`` into stacks keyed by their smallest block; return the key mask."""
    one = np.uint64(1)
    rem = (one << np.uint64(n)) - one
    m = n
    mins = np.uint64(0)
    while rem:
        b = np.int64(_ctz(rem))
        bit = one << np.uint64(b)
        j = 0
        while off[m, j + 1] <= r:
            j += 1
        r -= off[m, j]
        rest = m - 1 - j
        local = r // count[rest]
        r -= local * count[rest]
        s = j + 1
        sub = local // fact[s]
        order = local - sub * fact[s]
        mem = _pdep(np.uint64(uncolex[uncolex_at[j] + sub]), rem & ~bit) | bit
        # decode the insertion code from the top down: the block at position k is the
        # digit-th smallest of the blocks at positions <= k
        seq = np.uint64(0)
        left = mem
        for k in range(s - 1, -1, -1):
            d = (order // fact[k]) % (k + 1)
            y = left
            for _ in range(d):
                y &= y - one
            y = np.uint64(_ctz(y))
            left &= ~(one << y)
            seq |= y << np.uint64(4 * k)
        mins |= bit
        mem_[b] = mem
        size_[b] = s
        seq_[b] = seq
        ord_[b] = order
        rem &= ~mem
        m = rest
    return mins


@njit(cache=True, inline="always")
def _div(a, b, inv):  # type: ignore[no-untyped-def]
    """Return a // b for 0 <= a < 2**52 by a float multiply and an exact correction (no integer divide)."""
    q = np.int64(a * inv)
    while q * b > a:
        q -= 1
    while (q + 1) * b <= a:
        q += 1
    return q


@njit(cache=True)
def _unrank_tops(r, n, mem_, size_, ord_, top_, fact, count, off, uncolex, uncolex_at, invfact,
                 invcount):  # type: ignore[no-untyped-def]
    """Decode rank ``r`` as :func:`_unrank` does, but only each stack's top block (all a move needs).

    The top's insertion digit is the leading one, ``order // (s-1)!``, so the rest of the
    order is never decoded; divisions go through :func:`_div`.
    """
    one = np.uint64(1)
    rem = (one << np.uint64(n)) - one
    m = n
    mins = np.uint64(0)
    while rem:
        b = np.int64(_ctz(rem))
        bit = one << np.uint64(b)
        j = 0
        while off[m, j + 1] <= r:
            j += 1
        r -= off[m, j]
        rest = m - 1 - j
        local = _div(r, count[rest], invcount[rest])
        r -= local * count[rest]
        s = j + 1
        sub = _div(local, fact[s], invfact[s])
        order = local - sub * fact[s]
        mem = _pdep(np.uint64(uncolex[uncolex_at[j] + sub]), rem & ~bit) | bit
        d = _div(order, fact[s - 1], invfact[s - 1])
        mins |= bit
        mem_[b] = mem
        size_[b] = s
        ord_[b] = order
        top_[b] = np.int64(_ctz(_pdep(one << np.uint64(d), mem)))
        rem &= ~mem
        m = rest
    return mins


@njit(cache=True)
def _expand_slice(level, start, stop, mark, n, fact, count, off, colex, uncolex, uncolex_at, invfact,
                  invcount):  # type: ignore[no-untyped-def]
    """Expand the states of ranks [start, stop) marked ``mark``; return (expanded, transitions).

    Every move of every such state is generated and ranked; successors not yet reached
    are marked ``mark + 1``.
    """
    one = np.uint64(1)
    mem_ = np.zeros(n, dtype=np.uint64)
    size_ = np.zeros(n, dtype=np.int64)
    top_ = np.zeros(n, dtype=np.int64)
    ord_ = np.zeros(n, dtype=np.int64)
    keys = np.zeros(n, dtype=np.int64)
    e = 0
    t = 0
    nxt = np.uint8(mark + 1)
    for r in range(start, stop):
        if level[r] != mark:
            continue
        e += 1
        mins = _unrank_tops(np.int64(r), n, mem_, size_, ord_, top_, fact, count, off, uncolex, uncolex_at,
                            invfact, invcount)
        k = 0
        mm = mins
        while mm:
            keys[k] = np.int64(_ctz(mm))
            mm &= mm - one
            k += 1
        for a in range(k):
            bp = keys[a]
            pmem = mem_[bp]
            ps = size_[bp]
            pord = ord_[bp]
            x = top_[bp]  # the top block of P
            xbit = one << np.uint64(x)
            # P without its top, re-keyed by its new smallest block
            qmem = pmem & ~xbit
            base = mins & ~(one << np.uint64(bp))
            nbp = bp
            popped_ord = np.int64(0)
            if ps > 1:
                nbp = np.int64(_ctz(qmem))
                base |= one << np.uint64(nbp)
                popped_ord = pord - np.int64(_popcount(qmem & (xbit - one))) * fact[ps - 1]
            sv_mem = np.uint64(0)
            sv_size = np.int64(0)
            sv_ord = np.int64(0)
            # the moves of x; P's new entry is written into the arrays only while a move uses it
            for d in range(k + 1):
                if d == a:
                    continue
                if d == k:  # onto the table
                    if ps == 1:
                        continue
                    live = base | xbit
                else:
                    bq = keys[d]
                    live = base & ~(one << np.uint64(bq))
                # write P' (after saving what its slot held: it may be another key's slot only if
                # that key is bp itself, which is no longer live)
                if ps > 1:
                    sv_mem = mem_[nbp]
                    sv_size = size_[nbp]
                    sv_ord = ord_[nbp]
                    mem_[nbp] = qmem
                    size_[nbp] = ps - 1
                    ord_[nbp] = popped_ord
                if d == k:
                    sx_mem = mem_[x]
                    sx_size = size_[x]
                    sx_ord = ord_[x]
                    mem_[x] = xbit
                    size_[x] = 1
                    ord_[x] = 0
                    q = _rank(live, mem_, size_, ord_, fact, count, off, colex)
                    mem_[x] = sx_mem
                    size_[x] = sx_size
                    ord_[x] = sx_ord
                else:
                    qm = mem_[bq]
                    qs = size_[bq]
                    qo = ord_[bq]
                    nbq = bq if bq < x else x
                    live |= one << np.uint64(nbq)
                    sq_mem = mem_[nbq]
                    sq_size = size_[nbq]
                    sq_ord = ord_[nbq]
                    mem_[nbq] = qm | xbit
                    size_[nbq] = qs + 1
                    ord_[nbq] = qo + np.int64(_popcount(qm & (xbit - one))) * fact[qs]
                    q = _rank(live, mem_, size_, ord_, fact, count, off, colex)
                    mem_[nbq] = sq_mem
                    size_[nbq] = sq_size
                    ord_[nbq] = sq_ord
                if ps > 1:
                    mem_[nbp] = sv_mem
                    size_[nbp] = sv_size
                    ord_[nbp] = sv_ord
                # restore P's own slot (P' or Q' may have been written over it)
                mem_[bp] = pmem
                size_[bp] = ps
                ord_[bp] = pord
                t += 1
                if level[q] == 0:
                    level[q] = nxt
    return e, t


@njit(cache=True, parallel=True)
def _expand(level, lo, hi, mark, n, fact, count, off, colex, uncolex, uncolex_at, invfact, invcount):  # type: ignore[no-untyped-def]
    """Expand ranks [lo, hi) on all threads, one slice of the rank space per task."""
    nslices = (hi - lo + _SLICE - 1) // _SLICE
    expanded = 0
    moves = 0
    for c in prange(nslices):
        start = lo + c * _SLICE
        e, t = _expand_slice(level, start, min(start + _SLICE, hi), mark, n, fact, count, off, colex, uncolex,
                             uncolex_at, invfact, invcount)
        expanded += e
        moves += t
    return expanded, moves


@njit(cache=True)
def _expand_serial(level, lo, hi, mark, n, fact, count, off, colex, uncolex, uncolex_at, invfact, invcount):  # type: ignore[no-untyped-def]
    """Expand ranks [lo, hi) on this thread (small n: starting threads costs more than it saves)."""
    return _expand_slice(level, lo, hi, mark, n, fact, count, off, colex, uncolex, uncolex_at, invfact, invcount)


#: rank spaces smaller than this are expanded on one thread
_SERIAL_BELOW = 1 << 20


def _visited_array(size: int) -> np.ndarray:
    """Allocate a zeroed byte array, asking for transparent huge pages (fewer TLB misses)."""
    if size < (1 << 22):
        return np.zeros(size, dtype=np.uint8)
    buf = mmap.mmap(-1, size)
    if hasattr(mmap, "MADV_HUGEPAGE"):
        try:
            buf.madvise(mmap.MADV_HUGEPAGE)
        except OSError:  # not supported here: plain pages are merely slower
            pass
    return np.frombuffer(buf, dtype=np.uint8)


def check_blocks(n: int) -> None:
    """Raise :class:`InputError` unless the fast engine can enumerate n blocks in this memory."""
    if not isinstance(n, int) or n < 1 or n > MAX_BLOCKS:
        raise InputError(f"the fast engine handles 1 to {MAX_BLOCKS} blocks, got {n}", where="--blocks")
    import psutil

    need = state_count(n)
    avail = psutil.virtual_memory().available
    if need > avail * 0.9:
        raise InputError(f"{n} blocks have {need:,} states; the visited array needs {need / 2**30:.1f} GiB but "
                         f"only {avail / 2**30:.1f} GiB is available", where="--blocks")


def _stacks_of(support: tuple[int, ...]) -> list[list[int]]:
    """Return the stacks (bottom first) of a state given as ``support[b]`` (-1 = table)."""
    above = {sup: b for b, sup in enumerate(support) if sup >= 0}
    stacks = []
    for b, sup in enumerate(support):
        if sup < 0:
            stack = [b]
            while stack[-1] in above:
                stack.append(above[stack[-1]])
            stacks.append(stack)
    return stacks


def rank_supports(support: tuple[int, ...]) -> int:
    """Rank a state given as ``support[b]`` (-1 = table); for tests and tools, not the hot loop."""
    n = len(support)
    mem = np.zeros(n, dtype=np.uint64)
    size = np.zeros(n, dtype=np.int64)
    order = np.zeros(n, dtype=np.int64)
    mins = 0
    for stack in _stacks_of(tuple(support)):
        b = min(stack)
        mins |= 1 << b
        mem[b] = sum(1 << x for x in stack)
        size[b] = len(stack)
        order[b] = sum(sum(1 for y in stack[:k] if y < x) * factorial(k) for k, x in enumerate(stack))
    t = _tables(n)
    return int(_rank(np.uint64(mins), mem, size, order, t.fact, t.count, t.off, t.colex))


def unrank_supports(r: int, n: int) -> tuple[int, ...]:
    """Return ``support`` (-1 = table) of the state of rank ``r``."""
    if not 0 <= r < state_count(n):
        raise InputError(f"rank {r} is outside [0, {state_count(n)})", where="rank")
    mem = np.zeros(n, dtype=np.uint64)
    size = np.zeros(n, dtype=np.int64)
    seq = np.zeros(n, dtype=np.uint64)
    order = np.zeros(n, dtype=np.int64)
    t = _tables(n)
    mins = int(_unrank(np.int64(r), n, mem, size, seq, order, t.fact, t.count, t.off, t.uncolex, t.uncolex_at))
    support = [-1] * n
    for b in range(n):
        if mins >> b & 1:
            stack = [int(seq[b]) >> (4 * k) & 15 for k in range(int(size[b]))]
            for lower, upper in zip(stack, stack[1:]):
                support[upper] = lower
    return tuple(support)


#: what :func:`ensure_compiled` prints on stderr before a compilation (never on stdout: --json stays clean)
COMPILE_NOTICE = "compiling the state-space kernels, once (cached in {where})"  # the text jit.announce prints

#: the kernels called from Python; the functions they call are compiled (and cached) with them
_ENTRY_KERNELS = ("_rank", "_expand", "_expand_serial")

_compiled = False


def cache_location() -> str:
    """Return where numba keeps this module's compiled kernels (the folder, for the notice and the docs)."""
    return jit.cache_location(_expand)


def kernels_cached() -> bool:
    """Whether every entry kernel has a compiled version in the on-disk cache for this source."""
    return jit.cached(globals()[k] for k in _ENTRY_KERNELS)


def ensure_compiled(*, notice: bool = True) -> float:
    """Compile the kernels (or load them from the cache) once per process; return the seconds it took.

    The first run on a fresh install compiles for several seconds. This says so
    on stderr (``notice``) when nothing is cached yet, and callers run it before any clock or
    budget they report (``enumerate_fast``, the scaling experiment's children).
    """
    global _compiled
    if _compiled:
        return 0.0
    t0 = time.perf_counter()
    if notice:
        jit.announce("state-space kernels", (globals()[k] for k in _ENTRY_KERNELS))
    t2 = _tables(2)
    warm = np.zeros(state_count(2), dtype=np.uint8)
    for kernel in (_expand, _expand_serial):
        warm[:] = 0
        warm[rank_supports((-1, -1))] = 1
        kernel(warm, 0, warm.size, np.uint8(1), 2, *t2)
    _compiled = True
    return time.perf_counter() - t0


def enumerate_fast(n: int, *, progress: Callable[[int, int], None] | None = None,
                   ) -> tuple[int, int, tuple[int, ...], float]:
    """Run the BFS from all-on-table; return (states, transitions, level sizes, seconds).

    ``seconds`` excludes compiling or loading the kernels (:func:`ensure_compiled`, once per
    process); ``progress(states, transitions)`` is called between slices of each level.
    """
    check_blocks(n)
    t = _tables(n)
    args = tuple(t)
    ensure_compiled()  # compile or load from the cache before the clock starts: the timing is the BFS alone
    set_parallel_chunksize(1)  # hand out slices one by one: frontier density varies across ranks

    t0 = time.perf_counter()
    total = state_count(n)  # the size of the rank space, not a count of reached states
    level = _visited_array(total)
    level[rank_supports((-1,) * n)] = 1  # the initial state: every block on the table
    expand = _expand_serial if total < _SERIAL_BELOW else _expand
    sizes: list[int] = []
    transitions = 0
    states = 0
    mark = 1
    # few big calls per level: each parallel call is a thread wake-up, costly on a loaded machine
    step = max(_SLICE * 64, -(-total // 8))
    while True:
        expanded = 0
        for lo in range(0, total, step):
            e, tr = expand(level, lo, min(lo + step, total), np.uint8(mark), n, *args)
            expanded += int(e)
            transitions += int(tr)
            if progress is not None:
                progress(states + expanded, transitions)
        if expanded == 0:
            break
        sizes.append(expanded)
        states += expanded
        mark += 1
        if mark >= 255:  # cannot happen for n <= 15 (the depth is n - 1), but never wrap silently
            raise RuntimeError("BFS deeper than the level byte allows")
    seconds = time.perf_counter() - t0
    return states, transitions, tuple(sizes), seconds
