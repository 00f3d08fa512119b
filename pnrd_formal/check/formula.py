"""Reachability formulas of the Model Checking Contest: EF φ and AG φ over state formulas.

The subset of the MCC property language the checker answers: a path quantifier
(``exists-path``+``finally`` = EF, ``all-paths``+``globally`` = AG) over a state formula built
from ``true``, ``false``, ``deadlock``, ``is-fireable``, integer comparisons of ``tokens-count``,
``integer-constant``, ``integer-sum``, ``integer-product`` and ``integer-difference``, and the
Boolean connectives. As in SMPT, every property is one reachability question: EF φ asks whether
a marking satisfying φ is reachable, AG φ is ¬EF ¬φ.

The values here are plain frozen dataclasses over *ids*; :func:`bind` resolves the ids of one
net to indices (one-line :class:`InputError` for an unknown one) so that the engines evaluate
on markings (tuples of exact ints) or, vectorised, on arrays of markings.
"""

from __future__ import annotations

import enum
import operator
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Generic, Protocol, TypeVar, Union

import numpy as np

from pnrd_formal.errors import InputError
from pnrd_formal.petri.firing import enabled_by
from pnrd_formal.petri.net import PetriNet

# -- integer expressions ------------------------------------------------------------------


@dataclass(frozen=True)
class IntConst:
    """``integer-constant``: an exact integer."""

    value: int


@dataclass(frozen=True)
class TokensCount:
    """``tokens-count``: the total number of tokens in the listed places."""

    places: tuple[str, ...]


@dataclass(frozen=True)
class IntOp:
    """``integer-sum`` / ``integer-product`` / ``integer-difference`` (left to right) of two or more terms."""

    op: str  # 'sum' | 'product' | 'difference'
    args: tuple["IntExpr", ...]


IntExpr = Union[IntConst, TokensCount, IntOp]

INT_OPS = ("sum", "product", "difference")

# -- state formulas -----------------------------------------------------------------------


@dataclass(frozen=True)
class Const:
    """``true`` / ``false``."""

    value: bool


@dataclass(frozen=True)
class Deadlock:
    """``deadlock``: no transition is enabled."""


@dataclass(frozen=True)
class Fireable:
    """``is-fireable``: at least one of the listed transitions is enabled."""

    transitions: tuple[str, ...]


@dataclass(frozen=True)
class Comparison:
    """One comparison of the MCC (``integer-le`` ...): its test on exact integers, its negation, its symbol."""

    test: Callable[[Any, Any], Any]
    negation: str
    symbol: str


#: the one table of comparisons: every evaluator (exact, vectorised, Z3, linear) and the writers read it
COMPARISONS: dict[str, Comparison] = {
    "le": Comparison(operator.le, "gt", "<="), "lt": Comparison(operator.lt, "ge", "<"),
    "ge": Comparison(operator.ge, "lt", ">="), "gt": Comparison(operator.gt, "le", ">"),
    "eq": Comparison(operator.eq, "ne", "=="), "ne": Comparison(operator.ne, "eq", "!="),
}


@dataclass(frozen=True)
class Compare:
    """``integer-le`` etc.: ``left op right``."""

    op: str
    left: IntExpr
    right: IntExpr


@dataclass(frozen=True)
class Not:
    """``negation``."""

    arg: "StateFormula"


@dataclass(frozen=True)
class BoolOp:
    """``conjunction`` (op ``and``) / ``disjunction`` (op ``or``) of zero or more formulas."""

    op: str  # 'and' | 'or'
    args: tuple["StateFormula", ...]


StateFormula = Union[Const, Deadlock, Fireable, Compare, Not, BoolOp]


class Quantifier(str, enum.Enum):
    """The two path quantifiers the checker answers."""

    EF = "EF"  # exists-path finally: some reachable marking satisfies the body
    AG = "AG"  # all-paths globally: every reachable marking satisfies the body


@dataclass(frozen=True)
class Formula:
    """A reachability property: a quantifier over a state formula."""

    quantifier: Quantifier
    body: StateFormula

    @property
    def target(self) -> StateFormula:
        """The state formula whose reachability decides the property (EF φ: φ; AG φ: ¬φ)."""
        return self.body if self.quantifier == Quantifier.EF else Not(self.body)

    def verdict_if_reachable(self, reachable: bool) -> bool:
        """Return the property's truth from whether :attr:`target` is reachable."""
        return reachable if self.quantifier == Quantifier.EF else not reachable


@dataclass(frozen=True)
class UpperBound:
    """``place-bound`` (the MCC's UpperBounds): the most tokens the listed places hold together in a reachable marking.

    Answered by reachability questions too: the bound is ``k`` when ``tokens(places) >= k`` is
    reachable (a witness) and ``tokens(places) >= k + 1`` is not (a certificate).
    """

    places: tuple[str, ...]

    def at_least(self, k: int) -> Compare:
        """The state formula ``tokens(places) >= k``."""
        return Compare("ge", TokensCount(self.places), IntConst(k))


# -- traversal ----------------------------------------------------------------------------


def nodes(f: StateFormula | IntExpr):
    """Yield every node of the formula (iteratively: deep formulas do not exhaust the stack)."""
    stack: list = [f]
    while stack:
        g = stack.pop()
        yield g
        if isinstance(g, IntOp | BoolOp):
            stack.extend(g.args)
        elif isinstance(g, Compare):
            stack.extend((g.left, g.right))
        elif isinstance(g, Not):
            stack.append(g.arg)


def places_of(f: StateFormula | IntExpr) -> set[str]:
    """Return every place id the formula reads."""
    return {p for g in nodes(f) if isinstance(g, TokensCount) for p in g.places}


def transitions_of(f: StateFormula) -> set[str]:
    """Return every transition id the formula lists (``deadlock`` reads all of them, not listed)."""
    return {t for g in nodes(f) if isinstance(g, Fireable) for t in g.transitions}


def size(f: StateFormula | IntExpr) -> int:
    """Count the nodes of the formula."""
    return sum(1 for _ in nodes(f))


def text(f: StateFormula | IntExpr | Formula) -> str:
    """Render a formula on one line, e.g. ``EF (tokens(p1) >= 2 and not deadlock)``."""
    if isinstance(f, Formula):
        return f"{f.quantifier.value} {text(f.body)}"
    if isinstance(f, IntConst):
        return str(f.value)
    if isinstance(f, TokensCount):
        return f"tokens({', '.join(f.places)})"
    if isinstance(f, IntOp):
        sym = {"sum": " + ", "product": " * ", "difference": " - "}[f.op]
        return "(" + sym.join(text(a) for a in f.args) + ")"
    if isinstance(f, Const):
        return "true" if f.value else "false"
    if isinstance(f, Deadlock):
        return "deadlock"
    if isinstance(f, Fireable):
        return f"fireable({', '.join(f.transitions)})"
    if isinstance(f, Compare):
        return f"{text(f.left)} {COMPARISONS[f.op].symbol} {text(f.right)}"
    if isinstance(f, Not):
        return f"not ({text(f.arg)})"
    if isinstance(f, BoolOp):
        if not f.args:
            return "true" if f.op == "and" else "false"
        return "(" + f" {f.op} ".join(text(a) for a in f.args) + ")"
    raise TypeError(f"not a formula: {f!r}")


# -- binding to a net ---------------------------------------------------------------------


@dataclass(frozen=True)
class Bound:
    """A state formula resolved against one net: ids replaced by place/transition indices.

    ``pre``/``inh`` hold, per transition index, the kernel's input and inhibitor arcs so that
    ``is-fireable`` and ``deadlock`` are evaluated with the kernel's enabling rule
    (:func:`pnrd_formal.petri.firing.enabled_by`, inhibitors included).
    """

    formula: StateFormula
    place: dict[str, int]
    transition: dict[str, int]
    pre: tuple[tuple[tuple[int, int], ...], ...]
    inh: tuple[tuple[tuple[int, int], ...], ...]

    def enabled(self, m: Sequence[int], j: int) -> bool:
        """Return whether transition ``j`` is enabled in ``m`` (the kernel's rule)."""
        return enabled_by(m, self.pre[j], self.inh[j])

    def holds(self, m: Sequence[int]) -> bool:
        """Evaluate the formula on the marking ``m`` in exact integers."""
        return fold(self, _Exact(self, m))

    def value(self, e: IntExpr, m: Sequence[int]) -> int:
        """Evaluate an integer expression on ``m`` in exact integers."""
        return fold(self, _Exact(self, m), e)


def _resolve(kind: str, ident: str, ids: Sequence[str], names: dict[str, str], net: PetriNet) -> str:
    if ident in ids:
        return ident
    by_name = [k for k, v in names.items() if v == ident]
    if len(by_name) == 1:  # the MCC names by id; a unique display name is accepted as the same node
        return by_name[0]
    raise InputError(f"formula names unknown {kind} {ident!r}", where=f"net {net.name}")


def _rename(f, places: dict[str, str], transitions: dict[str, str]):
    if isinstance(f, TokensCount):
        return TokensCount(tuple(places[p] for p in f.places))
    if isinstance(f, Fireable):
        return Fireable(tuple(transitions[t] for t in f.transitions))
    if isinstance(f, IntOp | BoolOp):
        return type(f)(f.op, tuple(_rename(a, places, transitions) for a in f.args))
    if isinstance(f, Compare):
        return Compare(f.op, _rename(f.left, places, transitions), _rename(f.right, places, transitions))
    if isinstance(f, Not):
        return Not(_rename(f.arg, places, transitions))
    return f


def bind(f: StateFormula, net: PetriNet) -> Bound:
    """Resolve the place and transition ids of ``f`` against ``net`` (names by id, else a unique display name)."""
    pmap = {p: _resolve("place", p, net.places, dict(net.place_names), net) for p in places_of(f)}
    tmap = {t: _resolve("transition", t, net.transitions, dict(net.transition_names), net) for t in transitions_of(f)}
    g = _rename(f, pmap, tmap)
    return Bound(g, {p: net.place_index(p) for p in places_of(g)},
                 {t: net.transition_index(t) for t in transitions_of(g)}, net.pre_arcs, net.inhibitor_arcs)


# -- the one formula visitor ------------------------------------------------------------------

B = TypeVar("B")  # what a state formula evaluates to in an algebra (a bool, a bool array, a Z3 term, linear systems)
I = TypeVar("I")  # what an integer expression evaluates to (an int, an array, a Z3 term, a linear form)


class Algebra(Protocol, Generic[B, I]):
    """What :func:`fold` needs to evaluate a formula somewhere: markings, arrays of markings, Z3 terms, linear systems.

    There is no ``not``: :func:`fold` pushes negations down to the atoms (negation normal form
    on the fly: a negated comparison is the negated operator, exact on integers; a negated
    conjunction a disjunction), so an algebra without complement, such as a union of polyhedra,
    evaluates every formula. ``enabled(j, positive)`` may return ``None``: the visitor then
    builds the enabling rule from comparisons; ``deadlock(positive)`` likewise.
    """

    def const(self, value: bool) -> B: ...
    def integer(self, value: int) -> I: ...
    def tokens(self, places: tuple[int, ...]) -> I: ...
    def arith(self, op: str, args: list[I]) -> I: ...
    def compare(self, op: str, left: I, right: I) -> B: ...
    def conj(self, parts: list[B]) -> B: ...
    def disj(self, parts: list[B]) -> B: ...
    def enabled(self, j: int, positive: bool) -> B | None: ...
    def deadlock(self, positive: bool) -> B | None: ...


class _Marking:
    """A marking read through an algebra: ``m[i]`` is the algebra's tokens of place i."""

    def __init__(self, alg: Algebra) -> None:
        self.alg = alg

    def __getitem__(self, i: int):
        return self.alg.tokens((i,))


def _enabled_term(b: Bound, alg: Algebra, j: int, positive: bool):
    got = alg.enabled(j, positive)
    if got is not None:
        return got
    # the kernel's rule with the algebra's comparisons; negated, each atom's negation and a disjunction. (One class,
    # not one a call: a class made per transition and per block of rows stays in memory until a full collection)
    ge, lt = ("ge", "lt") if positive else ("lt", "ge")
    return enabled_by(_Marking(alg), b.pre[j], b.inh[j], ge=lambda x, w: alg.compare(ge, x, alg.integer(w)),
                      lt=lambda x, w: alg.compare(lt, x, alg.integer(w)), conj=alg.conj if positive else alg.disj)


def _kids(g) -> tuple:
    if isinstance(g, IntOp | BoolOp):
        return g.args
    if isinstance(g, Compare):
        return (g.left, g.right)
    return ()


def _apply(b: Bound, alg: Algebra, g, positive: bool, args: list):
    if isinstance(g, IntConst):
        return alg.integer(g.value)
    if isinstance(g, TokensCount):
        return alg.tokens(tuple(b.place[p] for p in g.places))
    if isinstance(g, IntOp):
        return alg.arith(g.op, args)
    if isinstance(g, Compare):
        return alg.compare(g.op if positive else COMPARISONS[g.op].negation, args[0], args[1])
    if isinstance(g, Const):
        return alg.const(g.value == positive)
    if isinstance(g, BoolOp):
        return alg.conj(args) if (g.op == "and") == positive else alg.disj(args)
    if isinstance(g, Fireable):
        parts = [_enabled_term(b, alg, b.transition[t], positive) for t in g.transitions]
        return alg.disj(parts) if positive else alg.conj(parts)
    if isinstance(g, Deadlock):
        got = alg.deadlock(positive)
        if got is not None:
            return got
        parts = [_enabled_term(b, alg, j, not positive) for j in range(len(b.pre))]
        return alg.conj(parts) if positive else alg.disj(parts)
    raise TypeError(f"not a formula: {g!r}")


def fold(b: Bound, alg: Algebra, f: StateFormula | IntExpr | None = None):
    """Evaluate ``f`` (default: the bound formula) in the algebra ``alg``; iterative, so deep formulas do not
    exhaust the stack. This is the one walker over formulas' meaning: the exact evaluation, the vectorised one,
    the Z3 terms and the linear systems are algebras of it."""
    work: list[tuple[Any, bool, bool]] = [(b.formula if f is None else f, True, False)]
    vals: list[Any] = []
    while work:
        g, positive, expanded = work.pop()
        if isinstance(g, Not):
            work.append((g.arg, not positive, False))
            continue
        kids = _kids(g)
        if kids and not expanded:
            work.append((g, positive, True))
            # integer operands carry no polarity; Boolean operands keep the parent's
            work.extend((k, positive if isinstance(g, BoolOp) else True, False) for k in reversed(kids))
            continue
        args = vals[len(vals) - len(kids):] if kids else []
        if kids:
            del vals[len(vals) - len(kids):]
        vals.append(_apply(b, alg, g, positive, args))
    return vals[0]


class _Exact:
    """Evaluate on one marking, in exact Python integers."""

    def __init__(self, b: Bound, m: Sequence[int]) -> None:
        self.b, self.m = b, m

    def const(self, value: bool) -> bool:
        return value

    def integer(self, value: int) -> int:
        return value

    def tokens(self, places: tuple[int, ...]) -> int:
        return sum(int(self.m[i]) for i in places)

    def arith(self, op: str, args: list[int]) -> int:
        return _arith(op, args)

    def compare(self, op: str, left: int, right: int) -> bool:
        return COMPARISONS[op].test(left, right)

    def conj(self, parts: list[bool]) -> bool:
        return all(parts)

    def disj(self, parts: list[bool]) -> bool:
        return any(parts)

    def enabled(self, j: int, positive: bool) -> bool:
        return self.b.enabled(self.m, j) == positive

    def deadlock(self, positive: bool) -> None:
        return None


def _arith(op: str, args: list):
    """``sum`` / ``product`` / ``difference`` (left to right), for any values with + - *."""
    out = args[0]
    for v in args[1:]:
        out = out + v if op == "sum" else out * v if op == "product" else out - v
    return out


# -- vectorised evaluation on many markings -----------------------------------------------


class Columns:
    """Marking columns of many markings, fetched lazily by place index (all or a few of the places)."""

    def __init__(self, n: int, fetch: Callable[[int], np.ndarray],
                 total: Callable[[tuple[int, ...]], np.ndarray | None] | None = None,
                 max_cache_bytes: int | None = None) -> None:
        self.n = n
        self._fetch = fetch
        #: optional: the exact int64 sum of many places per row in one pass (None when it could overflow)
        self._total = total
        self._cache: dict[int, np.ndarray] = {}
        self._max: dict[int, int] = {}
        #: fetched columns are kept while they fit this many bytes (None: all); past it each is fetched again
        #: when asked, so a formula over many places stays within the memory left beside the store
        self.max_cache_bytes = max_cache_bytes
        self._cached_bytes = 0

    def total(self, places: tuple[int, ...]) -> np.ndarray | None:
        """The per-row sum of ``places`` in one pass, when the source offers it (many places: one pass, not many)."""
        return self._total(places) if self._total is not None and len(places) > 8 else None

    @classmethod
    def of(cls, markings: np.ndarray) -> "Columns":
        """Columns of an ``S x P`` array of markings."""
        return cls(markings.shape[0], lambda i: markings[:, i])

    def __getitem__(self, i: int) -> np.ndarray:
        if i in self._cache:
            return self._cache[i]
        col = self._fetch(i)
        if self.max_cache_bytes is None or self._cached_bytes + col.nbytes <= self.max_cache_bytes:
            self._cache[i] = col
            self._cached_bytes += col.nbytes
        return col

    def max(self, i: int) -> int:
        if i not in self._max:
            col = self[i]
            self._max[i] = int(col.max()) if col.size else 0
        return self._max[i]


_EXACT_FROM = 1 << 62  # int64 arithmetic only while every value stays below this


class _Many:
    """Evaluate on many markings at once; integers are (values, bound on |values|) so int64 is used only when exact.

    A value is an int64 array (or a Python int) while its bound stays under 2**62, else an
    array of Python integers: no sum or product ever wraps.
    """

    def __init__(self, b: Bound, cols: Columns, dead: np.ndarray | None) -> None:
        self.b, self.cols, self.dead = b, cols, dead

    def const(self, value: bool) -> np.ndarray:
        return np.full(self.cols.n, value, dtype=bool)

    def integer(self, value: int) -> tuple[Any, int]:
        return value, abs(value)

    def tokens(self, places: tuple[int, ...]) -> tuple[Any, int]:
        fast = self.cols.total(places)
        if fast is not None:
            return fast, int(fast.max()) if fast.size else 0
        bound = sum(self.cols.max(i) for i in places)
        exact = bound >= _EXACT_FROM
        out: Any = np.zeros(self.cols.n, dtype=object if exact else np.int64)
        for i in places:
            out = out + self.cols[i].astype(object if exact else np.int64)
        return out, bound

    def arith(self, op: str, args: list[tuple[Any, int]]) -> tuple[Any, int]:
        bounds = [bd for _, bd in args]
        if op == "product":
            # a zero factor must not hide a large sibling: intermediate terms count too
            bound = 1
            for v in bounds:
                bound *= max(v, 1)
        else:
            bound = sum(bounds)
        vals = [_widen(v) if bound >= _EXACT_FROM else v for v, _ in args]
        return _arith(op, vals), bound

    def compare(self, op: str, left: tuple[Any, int], right: tuple[Any, int]) -> np.ndarray:
        (lv, lb), (rv, rb) = left, right
        if max(lb, rb) >= _EXACT_FROM:
            lv, rv = _widen(lv), _widen(rv)
        out = COMPARISONS[op].test(lv, rv)
        if np.ndim(out) == 0:  # two constants
            return np.full(self.cols.n, bool(out), dtype=bool)
        return np.asarray(out, dtype=bool)

    def conj(self, parts: list[np.ndarray]) -> np.ndarray:
        out = np.ones(self.cols.n, dtype=bool)
        for p in parts:
            out &= p
        return out

    def disj(self, parts: list[np.ndarray]) -> np.ndarray:
        out = np.zeros(self.cols.n, dtype=bool)
        for p in parts:
            out |= p
        return out

    def enabled(self, j: int, positive: bool) -> np.ndarray | None:
        """The kernel's rule on the (cached) columns themselves: one comparison an arc, no sum of one place."""
        pre, inh = self.b.pre[j], self.b.inh[j]
        if any(w >= _EXACT_FROM for _, w in pre) or any(w >= _EXACT_FROM for _, w in inh):
            return None  # the general rule, with its exact comparisons
        out = np.ones(self.cols.n, dtype=bool)
        for i, w in pre:
            out &= self.cols[i] >= w
        for i, w in inh:
            out &= self.cols[i] < w
        return out if positive else ~out

    def deadlock(self, positive: bool) -> np.ndarray | None:
        if self.dead is None:
            return None
        return self.dead.copy() if positive else ~self.dead


def _widen(v: Any) -> Any:
    """An exact (object) copy of an int64 array; Python ints are exact already."""
    return v.astype(object) if isinstance(v, np.ndarray) and v.dtype != object else v


def holds_many(b: Bound, markings: np.ndarray | Columns, deadlocked: np.ndarray | None = None) -> np.ndarray:
    """Evaluate the formula on many markings (rows of an S x P array, or :class:`Columns`).

    Exact: int64 only when no intermediate value can pass 2**62, else Python integers.
    ``deadlocked`` (one bool per row) is the explicit engine's record of rows without
    successors; without it ``deadlock`` is computed from the arcs.
    """
    cols = markings if isinstance(markings, Columns) else Columns.of(markings)
    return fold(b, _Many(b, cols, deadlocked))
