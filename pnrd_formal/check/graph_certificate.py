"""Re-check, state by state, what the graph algorithms claim: fixpoints from their ranks, components with scipy.

The second path of every answer decided on the graph (:mod:`pnrd_formal.check.graph`). The
compiled worklists compute a set Z and a rank per state; here other compiled loops
(:mod:`pnrd_formal.check._certificate_jit`: no queue, no counter) check, state by state, the
local conditions that make Z the fixpoint whatever algorithm produced it:

* a **least** fixpoint Z = lfp f (E[φ U ψ]) is proved by f(Z) ⊆ Z (every state
  left out really fails f: so lfp ⊆ Z) and by ranks that decrease along the edges that justify
  each member (so Z ⊆ lfp: a member's justification bottoms out in ψ);
* a **greatest** fixpoint (E G φ) by Z ⊆ f(Z) (so Z ⊆ gfp) and by ranks proving that every
  state left out reaches ¬φ or a dead end of non-members on every path (so gfp ⊆ Z);
* E X by recomputing it from the edges.

Strongly connected components are recomputed by scipy's own algorithm
(``scipy.sparse.csgraph.connected_components``) and the partitions compared. Paths are
replayed on the kernel's firing rule.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from pnrd_formal.errors import PnrdFormalError
from pnrd_formal.petri.net import PetriNet

def _jit():
    from pnrd_formal.check import _certificate_jit

    return _certificate_jit


def _verdict(g, kernel, args: tuple, what: dict[int, str], deadline: float) -> tuple[bool, str]:
    """Run a re-check over the graph's rows in pieces (``graph.TimeUp`` past ``deadline``); the first failure."""
    for lo, hi in g._spans(deadline):
        s, code = (int(v) for v in kernel(g.succ_ptr, g.succ, *args, lo, hi))
        if s >= 0:
            return False, f"state {s}: {what[code]}"
    return True, ""


def check_ex(g, phi: np.ndarray, z: np.ndarray, deadline: float = float("inf")) -> tuple[bool, str]:
    """Z = E X φ: exactly the states with a successor in φ."""
    return _verdict(g, _jit().ex_check, (phi, z), {1: "E X membership differs from its edges"}, deadline)


def check_eu(g, phi: np.ndarray, psi: np.ndarray, z: np.ndarray, rank: np.ndarray,
             deadline: float = float("inf")) -> tuple[bool, str]:
    """Z = E[φ U ψ] = lfp Y. ψ ∨ (φ ∧ E X Y).

    ψ ⊆ Z; Z ⊆ φ ∪ ψ; every member outside ψ has a positive rank and a member successor of
    smaller rank (its justification ends in ψ: Z ⊆ lfp); every φ state left out has no successor
    inside (f(Z) ⊆ Z: lfp ⊆ Z).
    """
    return _verdict(g, _jit().eu_check, (phi, psi, z, rank), {
        1: "a ψ state outside the set", 2: "a member satisfying neither φ nor ψ",
        3: "a member outside ψ without a positive rank",
        4: "a member without a successor of smaller rank in the set",
        5: "a φ state left out with a successor in the set"}, deadline)


def check_eg(g, phi: np.ndarray, z: np.ndarray, rank: np.ndarray, ends: np.ndarray | None = None,
             deadline: float = float("inf")) -> tuple[bool, str]:
    """Z = E G φ = gfp Y. φ ∧ (end ∨ E X Y) over maximal paths; ``ends`` (default: the deadlocks) end a path.

    Z ⊆ φ, and a member that does not end has a successor inside (Z ⊆ f(Z): Z ⊆ gfp); every φ
    state left out goes on, and all its successors were left out before it (ranks: the states
    left out reach ¬φ on every path, so gfp ⊆ Z).
    """
    end = g.dead if ends is None else ends
    return _verdict(g, _jit().eg_check, (phi, z, rank, end), {
        1: "a member outside φ", 2: "a member that does not end without a successor in the set",
        3: "a φ state left out that ends or is unranked",
        4: "a φ state left out with a successor inside or not ranked below it"}, deadline)


def check_components(g, comp: np.ndarray, ncomp: int) -> tuple[bool, str]:
    """The partition into strongly connected components equals scipy's (same blocks, whatever the numbering)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import connected_components

    data = np.ones(g.edges, dtype=np.int8)
    m = csr_matrix((data, g.succ, g.succ_ptr), shape=(g.n, g.n))
    k, labels = connected_components(m, directed=True, connection="strong")
    if k != ncomp:
        return False, f"{ncomp} components, scipy finds {k}"
    # same partition: the pairs (ours, scipy's) are as many as the components
    pairs = np.unique(comp.astype(np.int64) * k + labels.astype(np.int64))
    if pairs.size != k:
        return False, "the components differ from scipy's"
    return True, ""


def replay_path(net: PetriNet, m0: Sequence[int], trace: Sequence[str],
                markings: Sequence[Sequence[int]], deadline: float = float("inf")) -> tuple[bool, str]:
    """Fire ``trace`` on the kernel from ``m0``; each marking reached must be the next of ``markings``
    (``graph.TimeUp`` past ``deadline``, looked at every 256 steps)."""
    from pnrd_formal.check.graph import TimeUp
    from pnrd_formal.petri.firing import fire

    m = tuple(int(v) for v in m0)
    if list(m) != list(markings[0]):
        return False, "the path does not start at the initial marking"
    for step, t in enumerate(trace, 1):
        if step % 256 == 0 and time.perf_counter() >= deadline:
            raise TimeUp()
        try:
            m = fire(net, m, t)
        except PnrdFormalError as exc:
            return False, f"step {step}: {exc}"
        if list(m) != [int(v) for v in markings[step]]:
            return False, f"step {step}: {t} leads to another marking than the graph's"
    return True, ""
