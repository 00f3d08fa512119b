"""Limits that hold from the first byte: deadlines on a net large enough that an unbounded encoding would overrun.

Not performance tests: each asserts that a time limit *bounds* the work (answers arrive within
their limit plus a generous constant, UNKNOWN with the reason), which a build of the Z3
encoding that cannot be interrupted fails by minutes on these nets. The figures themselves
(overrun per property on the contest's largest nets) are measured by
``experiments/check_scale.py``.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time

import pytest

from pnrd_formal import child
from pnrd_formal.check import methods
from pnrd_formal.check.formula import BoolOp, Compare, Formula, IntConst, Quantifier, TokensCount, bind
from pnrd_formal.check.properties import Property, write_properties
from pnrd_formal.limits import CHILD_GRACE_S, CheckLimits
from pnrd_formal.petri.net import PetriNet
from pnrd_formal.pnml import save_pnml

#: the slack every bound below allows on top of a limit: process start-up, loading the compiled kernels, a loaded
#: machine. An encoding built without looking at the clock overruns these nets by far more (minutes)
SLACK_S = 6.0
#: the same for a whole command in a fresh process (the interpreter, the kernels' load, the net's parse), on a
#: machine that may be loaded many times over by other jobs
CLI_SLACK_S = 20.0


def ring_of_processes(n: int) -> PetriNet:
    """n processes (idle_i -> busy_i -> idle_i) sharing k = n // 2 resource tokens: 2n + 1 places, 2n transitions.

    With n = 3,000 it is larger than the contest's largest model in the development set
    (MultiCrashLeafsetExtension-PT-S16C04, 4,260 places and 6,027 transitions); its reachability
    set has C(n, <= n/2) markings, so only structural arguments decide its properties.
    """
    places = [f"idle{i}" for i in range(n)] + [f"busy{i}" for i in range(n)] + ["res"]
    transitions = [f"go{i}" for i in range(n)] + [f"done{i}" for i in range(n)]
    arcs = []
    for i in range(n):
        arcs += [(f"idle{i}", f"go{i}", 1), ("res", f"go{i}", 1), (f"go{i}", f"busy{i}", 1),
                 (f"busy{i}", f"done{i}", 1), (f"done{i}", f"idle{i}", 1), (f"done{i}", "res", 1)]
    initial = {f"idle{i}": 1 for i in range(n)} | {"res": n // 2}
    return PetriNet.from_arcs(f"ring{n}", places, transitions, arcs, initial)


@pytest.fixture(scope="module")
def big() -> PetriNet:
    return ring_of_processes(3000)


def _busy(n: int, at_least: int) -> Compare:
    return Compare("ge", TokensCount(tuple(f"busy{i}" for i in range(n))), IntConst(at_least))


@pytest.mark.parametrize("name", ["bmc", "induction"])
def test_z3_methods_stop_at_their_deadline_on_a_large_net(big, name):
    """Building the unrolling (bmc) or the Horn clauses (induction) of 6,000 transitions is interrupted."""
    target = bind(_busy(3000, 1501), big)  # unreachable: only 1,500 resource tokens
    t0 = time.perf_counter()
    ans = methods.prove(name, big, target, deadline=t0 + 1.0, limits=CheckLimits())
    took = time.perf_counter() - t0
    assert ans.answer.value == "unknown" and ans.reason
    assert took < 1.0 + CHILD_GRACE_S + SLACK_S, (took, ans.reason)


def test_the_lp_state_equation_proves_on_the_large_net(big):
    """The HiGHS state equation settles the resource bound on 6,001 places x 6,000 transitions, exactly re-checked."""
    target = bind(_busy(3000, 1501), big)
    ans = methods.prove("state-equation", big, target, deadline=time.perf_counter() + 120)
    assert ans.answer.value == "unreachable", ans.reason
    from pnrd_formal.check.certificate import check_farkas

    assert check_farkas(big, big.initial, target, ans.evidence.certificate) == (True, "")


def test_a_child_is_killed_at_its_deadline():
    t0 = time.perf_counter()
    with pytest.raises(child.ChildFailed, match="killed at the deadline"):
        child.run(time.sleep, 60, deadline=t0 + 0.3)
    assert time.perf_counter() - t0 < 0.3 + CHILD_GRACE_S + SLACK_S


def _allocate(n: int) -> int:
    return len(bytearray(n))


def test_a_child_cannot_allocate_past_its_memory_limit():
    with pytest.raises(child.ChildFailed, match="memory"):
        child.run(_allocate, 4 << 30, deadline=time.perf_counter() + 60, max_bytes=64 << 20)
    assert child.run(_allocate, 1 << 20, deadline=time.perf_counter() + 60, max_bytes=64 << 20) == 1 << 20


def test_a_child_passes_its_exception_back():
    with pytest.raises(ZeroDivisionError):
        child.run(divmod, 1, 0, deadline=time.perf_counter() + 60)


def test_check_bounds_every_property_and_the_whole_run(tmp_path, big):
    """The user's view: ``check --timeout 2`` on the large net bounds the whole command; reading the files counts
    against the run."""
    save_pnml(big, tmp_path / "model.pnml")
    n = 3000
    props = [Property("hard-ef", Formula(Quantifier.EF, BoolOp("and", (_busy(n, 1500), Compare(
                 "ge", TokensCount(("busy0", "busy1")), IntConst(2)))))),
             Property("bound", Formula(Quantifier.AG, Compare("le", TokensCount(tuple(f"busy{i}" for i in range(n))),
                                                              IntConst(1500)))),
             Property("deep", Formula(Quantifier.EF, _busy(n, 1500)))]
    (tmp_path / "props.xml").write_text(write_properties(props))
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "pnrd_formal", "check", "--net", str(tmp_path / "model.pnml"),
                          "--properties", str(tmp_path / "props.xml"), "--timeout", "2", "--json"],
                         capture_output=True, text=True, timeout=600)
    wall = time.perf_counter() - t0
    assert out.returncode == 0, out.stderr
    results = json.loads(out.stdout)["results"]
    assert [r["id"] for r in results] == ["hard-ef", "bound", "deep"]
    for r in results:
        assert r["seconds"] < 2 + CLI_SLACK_S, r
        assert r["verdict"] in ("TRUE", "FALSE", "UNKNOWN")
    # no verdict is asserted: which ones fit in 2 s depends on the machine; that the run is bounded does not
    assert sum(r["seconds"] for r in results) < 2 + 1.0, results
    assert wall < 2 + CLI_SLACK_S, wall


def test_a_total_is_shared_by_the_properties_left(monkeypatch):
    """``total`` (check's --timeout): property k of N gets the time left over the N - k left, so the run ends by the
    total; a property that answers at once leaves its share to the later ones. Without ``total`` (the broken
    variant, per property) the same run takes N times as long."""
    from pnrd_formal.check import portfolio

    spent: list[float] = []

    def waits_out(session, prop, *, method, timeout, deadline):
        t = time.perf_counter()
        if prop.id != "quick":
            time.sleep(max(0.0, deadline - t))
        spent.append(time.perf_counter() - t)
        return None

    monkeypatch.setattr(portfolio, "check_property", waits_out)
    net = PetriNet.from_arcs("n", ["p"], ["t"], [("p", "t", 1)], {"p": 1})
    props = [Property(i, None) for i in ("quick", "a", "b", "c")]
    t0 = time.perf_counter()
    portfolio.check_properties(net, props, timeout=2.0, started=t0, total=2.0)
    assert time.perf_counter() - t0 < 2.0 + 0.3
    assert spent[0] < 0.1 and all(abs(s - 2.0 / 3) < 0.15 for s in spent[1:]), spent
    spent.clear()
    t0 = time.perf_counter()
    portfolio.check_properties(net, props[:3], timeout=0.5, started=t0)
    assert time.perf_counter() - t0 > 2 * 0.5 - 0.1  # per property: the limits add up
