"""Check the paper's nets against the paper's own worked examples and text (sections 2.1-2.2).

One check per worked-example step and one per discrepancy, each run on the published
data and on the corrected data. A discrepancy check on the published data expects
``REFUTED`` (the suite is as expected when it reports the discrepancy); the same check
on the corrected data expects ``PROVED``. The expected numbers come from the
``worked_example`` records of the data files (the text's printed vectors), not from here.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from pnrd_formal.errors import PnrdException, PnrdFormalError
from pnrd_formal.paper.nets import PaperNet, load_paper_net
from pnrd_formal.petri.firing import firing_vector, next_state
from pnrd_formal.petri.marking import format_marking
from pnrd_formal.pnrd.ipnrd import Agent
from pnrd_formal.pnrd.policy import conflicts
from pnrd_formal.pnrd.tag import PnrdTag
from pnrd_formal.verify.result import CheckResult, ProofStatus

SUITE = "paper-nets"
PROVED, REFUTED = ProofStatus.PROVED, ProofStatus.REFUTED


@dataclass(frozen=True)
class _Outcome:
    verdict: ProofStatus
    reason: str
    trace: tuple[str, ...] = ()
    certificate: dict[str, Any] = field(default_factory=dict)


def _run(check: str, pn: PaperNet, method: str, expected: ProofStatus,
         body: Callable[[PaperNet], _Outcome]) -> CheckResult:
    """Run one check on one of the data files; its id names the file's model (``machined-part-corrected/...``).

    The same check runs on the published and on the corrected data, so the model's name,
    not the net family's, leads the check's name: every id is unique, and a published
    check keeps the id it always had.
    """
    t0 = time.perf_counter()
    try:
        out = body(pn)
    except PnrdFormalError as exc:  # e.g. a printed vector that does not fit the net: the data refutes the step
        out = _Outcome(REFUTED, f"{exc.kind}: {exc}")
    return CheckResult(SUITE, f"{pn.net.name}/{check}", pn.net.name, method, out.verdict, time.perf_counter() - t0,
                       expected, out.reason, out.trace, out.certificate)


def _fmt(pn: PaperNet, m: tuple[int, ...]) -> str:
    return f"{list(m)} = {format_marking(pn.net.places, m)}" if min(m, default=0) >= 0 else str(list(m))


# -- machined part (section 2.1, Fig. 2) ------------------------------------------------------------------


def _steps(pn: PaperNet) -> list[dict[str, Any]]:
    return pn.data()["worked_example"]["steps"]


def _mp_step(index: int) -> Callable[[PaperNet], _Outcome]:
    """Check one step of the worked example: the named reader reads the tag at the text's previous marking."""

    def body(pn: PaperNet) -> _Outcome:
        step = _steps(pn)[index]
        readers = pn.readers()
        reader = readers[step["reader"]]
        tag = PnrdTag("part", tuple(step["from"]))
        expected = tuple(step["result"])
        u = tuple(step["u"])
        computed = next_state(pn.net, tag.marking, u)
        trace = (f"{step['reader']} ({step['transition']}) reads the tag at {_fmt(pn, tag.marking)}",
                 f"m + A·u = {list(computed)}", f"text: {step['name']} = {list(expected)}")
        if u != firing_vector(pn.net, [step["transition"]]):
            return _Outcome(REFUTED, f"the text's u {list(u)} is not e_{step['transition']}", trace)
        try:
            new = reader.read(tag, transition=step["transition"])
            raised: PnrdException | None = None
        except PnrdException as exc:
            new, raised = tag, exc
        if computed != expected:
            bad = [f"{p}: {c} (text {e})" for p, c, e in zip(pn.net.places, computed, expected) if c != e]
            what = f"; the reader raises: {raised}" if raised else ""
            return _Outcome(REFUTED, f"{step['name']}: the data gives {list(computed)}, the text "
                                     f"{list(expected)} (differs at {', '.join(bad)}){what}", trace)
        if step["exception"] != (raised is not None):
            return _Outcome(REFUTED, f"{step['name']}: the text says exception={step['exception']}, "
                                     f"the reader {'raised' if raised else 'did not raise'}", trace)
        if raised is not None:
            if new.marking != tuple(step["from"]):
                return _Outcome(REFUTED, "after the exception the tag does not hold its old data", trace)
            return _Outcome(PROVED, f"{step['name']} = {list(computed)} as printed; the reader raises: {raised}; "
                                    f"the tag keeps {_fmt(pn, tag.marking)}", trace + (str(raised),))
        return _Outcome(PROVED, f"{step['name']} = {_fmt(pn, computed)} as printed", trace)

    return body


def _mp_walkthrough(pn: PaperNet) -> _Outcome:
    """Run the whole worked example from m0, each reader reading what the previous one stored."""
    steps = _steps(pn)
    readers = pn.readers()
    tag = PnrdTag("part", tuple(steps[0]["from"]))
    trace = [f"tag at m0 = {_fmt(pn, tag.marking)}"]
    for step in steps:
        try:
            tag = readers[step["reader"]].read(tag, transition=step["transition"])
        except PnrdException as exc:
            trace.append(f"{step['reader']} ({step['transition']}): {exc}")
            if step["exception"] and exc.marking == tuple(step["result"]):
                return _Outcome(PROVED, f"m1, m2 as printed, then the exception at {step['name']} as in the text",
                                tuple(trace))
            return _Outcome(REFUTED, f"the walk-through stops at {step['name']} with {exc}; the text has "
                                     f"{step['name']} = {list(step['result'])}" +
                            ("" if step["exception"] else " and no exception"), tuple(trace))
        trace.append(f"{step['reader']} ({step['transition']}): {step['name']} = {_fmt(pn, tag.marking)}")
        if tag.marking != tuple(step["result"]):
            return _Outcome(REFUTED, f"{step['name']} = {list(tag.marking)}, the text {list(step['result'])}",
                            tuple(trace))
        if step["exception"]:
            return _Outcome(REFUTED, f"no exception at {step['name']}, the text raises one", tuple(trace))
    return _Outcome(REFUTED, "the walk-through ended without the text's exception", tuple(trace))


def _mp_printed_column(pn: PaperNet) -> _Outcome:
    """The text prints A·e_t0 = [-1, 1, 0, 0, 0, 0, 0] in the m1 step: is it column t0 of the matrix?"""
    step = _steps(pn)[0]
    col = tuple(int(x) for x in pn.net.incidence_matrix()[:, pn.net.transition_index(step["transition"])])
    printed = tuple(step["printed_A_u"])
    if col == printed:
        return _Outcome(PROVED, f"column {step['transition']} of A is {list(col)}, as printed in the m1 step")
    return _Outcome(REFUTED, f"column {step['transition']} of A is {list(col)}, the text prints {list(printed)}")


def _mp_notation(pn: PaperNet) -> _Outcome:
    """The text writes m1 = p0 + A^t·u: read literally (A transposed), does it give the printed m1?"""
    step = _steps(pn)[0]
    a_t = np.asarray(pn.net.incidence_matrix()).T
    literal = tuple(int(x) for x in np.asarray(step["from"]) + a_t @ np.asarray(step["u"]))
    if literal == tuple(step["result"]):
        return _Outcome(PROVED, "A^t·u read literally gives the printed m1")
    return _Outcome(REFUTED, f"read literally, A^t·e_t0 = row p0 = {[int(x) for x in a_t @ np.asarray(step['u'])]} and m1 would "
                             f"be {list(literal)}, not the printed {list(step['result'])}; the text computes A·u "
                             "(places as rows), so its 'A^t' is notation, and the matrix is read places x transitions")


def _mp_one_token(pn: PaperNet) -> _Outcome:
    """Section 2.1's tag-token rule: each transition moves the tag's one token (every column of A sums to 0)."""
    sums = pn.net.incidence_matrix().sum(axis=0)
    bad = [f"{t} (sum {int(s):+d})" for t, s in zip(pn.net.transitions, sums) if s != 0]
    if bad:
        return _Outcome(REFUTED, "columns not conserving the tag's single token: " + ", ".join(bad),
                        certificate={"column_sums": [int(s) for s in sums]})
    return _Outcome(PROVED, "every column of A sums to 0: a one-token marking stays one token")


def _mp_process(pn: PaperNet) -> _Outcome:
    """Every transition is one step of the process the text describes, and every described step has one."""
    described = {(s["from"], s["to"]) for s in pn.data()["process"]}
    steps = {}
    problems = []
    for t in pn.net.transitions:
        ins, outs = pn.net.inputs(t), pn.net.outputs(t)
        if len(ins) != 1 or len(outs) != 1 or set(ins.values()) | set(outs.values()) != {1}:
            problems.append(f"{t} takes from {', '.join(ins) or 'nothing'} and puts into {', '.join(outs) or 'nothing'}")
            continue
        step = (next(iter(ins)), next(iter(outs)))
        steps[t] = step
        if step not in described:
            problems.append(f"{t} ({step[0]} -> {step[1]}) is no step of the text's process")
    missing = described - set(steps.values())
    problems += [f"no transition does the text's step {a} -> {b}" for a, b in sorted(missing)]
    if problems:
        return _Outcome(REFUTED, "; ".join(problems))
    return _Outcome(PROVED, "transitions = the text's process steps: " +
                    ", ".join(f"{t}: {a}->{b}" for t, (a, b) in steps.items()))


def _mp_no_conflict(pn: PaperNet) -> _Outcome:
    """'Although t_0 and t_6 are related to Reader1/Antenna1, ... what doesn't generate a conflict.'"""
    reader = pn.readers()["Reader1/Antenna1"]
    found = conflicts(reader)
    if found:
        return _Outcome(REFUTED, "; ".join(c.describe(pn.net) for c in found))
    return _Outcome(PROVED, f"no one-token marking lets both {' and '.join(reader.transitions)} apply")


def _mp_previous_markings(pn: PaperNet) -> _Outcome:
    """The text gives the previous markings of t0 and t6 as p1 and p6: are they the input places?"""
    text = {"t0": "p1", "t6": "p6"}  # "both have distinct previous marking (p_1 and p_6 , respectively)"
    actual = {t: tuple(pn.net.inputs(t)) for t in text}
    bad = [f"{t}: input {', '.join(actual[t])}, text {p}" for t, p in text.items() if actual[t] != (p,)]
    if bad:
        return _Outcome(REFUTED, "; ".join(bad) + ". The worked example itself reads t0 on the tag at m0 = p0, so the "
                                 "text's 'p_1' for t0 is a slip (p1 is t0's output); the no-conflict claim holds anyway")
    return _Outcome(PROVED, "t0 and t6 take from p1 and p6, as the text says")


def _corrections_listed(pn: PaperNet) -> _Outcome:
    """The corrected file differs from the published one only where its 'corrections' list says."""
    pub, cor = load_paper_net(pn.name, published=True).data(), pn.data()
    diffs = []
    for key in sorted(set(pub) | set(cor)):
        if key in ("status", "corrected_from", "corrections", "source"):
            continue
        if pub.get(key) != cor.get(key):
            diffs.append(key)
    entries = [c for c in cor.get("corrections", []) if "row" in c]
    listed = {(c["row"], c["column"]) for c in entries}
    changed = set()
    if pub["incidence"] != cor["incidence"]:
        for i, (rp, rc) in enumerate(zip(pub["incidence"], cor["incidence"])):
            for j, (a, b) in enumerate(zip(rp, rc)):
                if a != b:
                    changed.add((cor["places"][i]["id"], cor["transitions"][j]))
    wrong = [c for c in entries
             if pub["incidence"][[p["id"] for p in pub["places"]].index(c["row"])][pub["transitions"].index(c["column"])]
             != c["published"]]
    if entries:
        other = [k for k in diffs if k != "incidence"]
        if changed != listed or other or wrong:
            return _Outcome(REFUTED, f"changed entries {sorted(changed)}, listed {sorted(listed)}, other fields "
                                     f"differing {other}, wrong 'published' values {wrong}")
        return _Outcome(PROVED, "only " + ", ".join(f"A[{r}, {c}]" for r, c in sorted(listed)) + " differ, as listed")
    if not cor.get("corrections"):
        return _Outcome(REFUTED, "the corrected file lists no corrections")
    return _Outcome(PROVED, f"fields differing: {', '.join(diffs)}; corrections listed: "
                            f"{'; '.join(c['entry'] for c in cor['corrections'])}")


# -- Walker (section 2.2, Fig. 4) --------------------------------------------------------------------------


def _w_fit(pn: PaperNet) -> _Outcome:
    """The text's Walker vectors w0, A·u and w1 have one component per place of the printed 5x8 matrix."""
    step = _steps(pn)[0]
    n = len(pn.net.places)
    sizes = {k: len(step[k]) for k in ("from", "printed_A_u", "result")}
    if any(v != n for v in sizes.values()):
        return _Outcome(REFUTED, f"the matrix has {n} rows (places) but the text's w0, A·u, w1 have "
                                 f"{sizes['from']}, {sizes['printed_A_u']}, {sizes['result']} components")
    return _Outcome(PROVED, f"w0, A·u and w1 have {n} components, one per place")


def _w_printed_column(pn: PaperNet) -> _Outcome:
    """The text's A·e_t0 equals column t0 on the components it prints, and the net's other components are 0."""
    step = _steps(pn)[0]
    col = [int(x) for x in pn.net.incidence_matrix()[:, pn.net.transition_index(step["transition"])]]
    printed = step["printed_A_u"]
    k = len(printed)
    if col[:k] == printed and all(x == 0 for x in col[k:]):
        extra = f"; the net's {', '.join(pn.net.places[k:])} entry is 0" if k < len(col) else ""
        return _Outcome(PROVED, f"column t0 = {col}: the printed {printed} on {', '.join(pn.net.places[:k])}{extra}")
    return _Outcome(REFUTED, f"column t0 = {col}, the text prints {printed}")


class _Clock:
    """A deterministic clock for the checks: 1000.0, 1001.0, ..."""

    def __init__(self) -> None:
        self.t = 999.0

    def __call__(self) -> float:
        self.t += 1.0
        return self.t


def _w_read(pn: PaperNet) -> tuple[Any, Any, dict[str, Any]]:
    step = _steps(pn)[0]
    agent = Agent(step["agent"], pn.net, tuple(step["from"]))
    tag = pn.ipnrd_tags()[step["tag"]]
    return agent.read(tag, clock=_Clock()), tag, step


def _w_step(pn: PaperNet) -> _Outcome:
    """'When Tag 1 is read, then t_0 fires, w_1 = [0, 1, 0, 0]^t which means p_1, or First region.'"""
    out, _, step = _w_read(pn)
    fired = [t for t, k in zip(pn.net.transitions, out.fired) if k]
    trace = (f"agent {step['agent']} at {_fmt(pn, tuple(step['from']))} reads {step['tag']}",
             f"fires {', '.join(fired)}", f"agent now at {_fmt(pn, out.agent.marking)}")
    if fired != [step["transition"]]:
        return _Outcome(REFUTED, f"{step['tag']} fired {fired}, the text {step['transition']}", trace)
    if out.agent.marking != tuple(step["result"]):
        return _Outcome(REFUTED, f"w1 = {list(out.agent.marking)}, the text {step['result']}", trace)
    if format_marking(pn.net.places, out.agent.marking) != step["result_place"]:
        return _Outcome(REFUTED, f"w1 is not the place {step['result_place']}", trace)
    return _Outcome(PROVED, f"w1 = {_fmt(pn, out.agent.marking)} ({pn.net.place_names.get(step['result_place'], '')})",
                    trace)


def _w_history(pn: PaperNet) -> _Outcome:
    """'The Tag 1 receives additional information about the agent ID w^1, its previous marking and ... timestamp.'"""
    out, before, step = _w_read(pn)
    want = step["history"]
    if before.history or len(out.tag.history) != 1:
        return _Outcome(REFUTED, f"history before {len(before.history)}, after {len(out.tag.history)} records")
    rec = out.tag.history[0]
    if rec.agent != want["agent"] or rec.previous != tuple(want["previous"]) or rec.timestamp != 1000.0:
        return _Outcome(REFUTED, f"record {rec.to_json()}, the text: agent {want['agent']}, previous {want['previous']}")
    return _Outcome(PROVED, f"{step['tag']} holds (agent {rec.agent}, previous {list(rec.previous)}, "
                            f"timestamp {rec.timestamp} from the injected clock)")


def _w_directions(pn: PaperNet) -> _Outcome:
    """Each tag's transitions are the two directions of one trail point (columns that are each other's negative)."""
    bad = []
    a = pn.net.incidence_matrix()
    for name, ts in pn.grouped().items():
        cols = [a[:, pn.net.transition_index(t)] for t in ts]
        if len(cols) != 2 or not np.array_equal(cols[0], -cols[1]):
            bad.append(f"{name}: {', '.join(ts)}")
    if bad:
        return _Outcome(REFUTED, "tags whose transitions are not one forward/backward pair: " + "; ".join(bad))
    return _Outcome(PROVED, "each tag's two transitions are one trail point's two directions: " +
                    "; ".join(f"{n}: {', '.join(ts)}" for n, ts in pn.grouped().items()))


def check_paper_nets() -> list[CheckResult]:
    """Run every check on the published and the corrected data of both paper nets."""
    out: list[CheckResult] = []
    for published in (True, False):
        pn = load_paper_net("machined-part", published=published)
        disc = REFUTED if published else PROVED  # a discrepancy of the print, repaired by the correction
        out += [
            _run("worked-example-m1", pn, "pnrd-calculus", PROVED, _mp_step(0)),
            _run("worked-example-m2", pn, "pnrd-calculus", disc, _mp_step(1)),
            _run("worked-example-m3-exception", pn, "pnrd-calculus", PROVED, _mp_step(2)),
            _run("walk-through", pn, "pnrd-calculus", disc, _mp_walkthrough),
            _run("printed-A-e_t0", pn, "data-compare", PROVED, _mp_printed_column),
            _run("one-token-per-tag", pn, "structure", disc, _mp_one_token),
            _run("process-description", pn, "structure", disc, _mp_process),
            _run("reader1-antenna1-no-conflict", pn, "pnrd-conflicts", PROVED, _mp_no_conflict),
            # a slip of the text, not of the data: no correction repairs it, so both expect REFUTED
            _run("text-previous-markings", pn, "structure", REFUTED, _mp_previous_markings),
        ]
        if published:
            out.append(_run("notation-At", pn, "data-compare", REFUTED, _mp_notation))
        else:
            out.append(_run("corrections-as-listed", pn, "data-compare", PROVED, _corrections_listed))
        pw = load_paper_net("walker", published=published)
        out += [
            _run("vectors-fit-net", pw, "data-compare", disc, _w_fit),
            _run("printed-A-e_t0", pw, "data-compare", PROVED, _w_printed_column),
            _run("worked-example-w1", pw, "ipnrd-calculus", disc, _w_step),
            _run("worked-example-history", pw, "ipnrd-calculus", disc, _w_history),
            _run("one-token", pw, "structure", PROVED, _mp_one_token),
            _run("tag-directions", pw, "structure", PROVED, _w_directions),
        ]
        if not published:
            out.append(_run("corrections-as-listed", pw, "data-compare", PROVED, _corrections_listed))
    return out
