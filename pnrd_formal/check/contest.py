"""One examination of the Model Checking Contest, run as the contest runs a tool, answered in its output lines.

The contest (BenchKit) starts a tool in the instance's folder (``model.pnml`` and one XML file
per examination) with ``BK_EXAMINATION``, ``BK_TIME_CONFINEMENT`` (seconds) and
``BK_MEMORY_CONFINEMENT`` (MB), and reads from its standard output only these lines:

* ``FORMULA <id> TRUE|FALSE TECHNIQUES <techniques>`` (``<id>`` the property's, or the
  examination's name for the global properties); ``FORMULA <id> <n> TECHNIQUES ...`` for
  UpperBounds;
* ``STATE_SPACE STATES|TRANSITIONS|MAX_TOKEN_IN_PLACE|MAX_TOKEN_PER_MARKING <n> TECHNIQUES ...``;
* ``FORMULA <id> CANNOT_COMPUTE`` for a property left open, ``CANNOT_COMPUTE`` for an
  examination left open, ``DO_NOT_COMPETE`` for one the tool does not take part in (LTL,
  coloured nets).

:func:`examine` answers one examination and hands each line to ``emit`` as soon as it is
known, so a run stopped at its confinement keeps every answer given before. The process
that enforces the confinement is the CLI's (``pnrd-formal mcc``).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path

from pnrd_formal.errors import InputError

#: the examinations and how they are answered: ``formulas`` (one line per property of <name>.xml),
#: ``global`` (one line named after the examination), ``state-space``, or None (DO_NOT_COMPETE)
EXAMINATIONS: dict[str, str | None] = {
    "StateSpace": "state-space",
    "ReachabilityDeadlock": "global", "QuasiLiveness": "global", "StableMarking": "global",
    "Liveness": "global", "OneSafe": "global",
    "ReachabilityCardinality": "formulas", "ReachabilityFireability": "formulas",
    "UpperBounds": "formulas", "CTLCardinality": "formulas", "CTLFireability": "formulas",
    "LTLCardinality": None, "LTLFireability": None,
}

#: the contest's technique names of the answers that come from outside the method registry
#: (:data:`pnrd_formal.check.methods.METHODS` names the others)
TECHNIQUES = {"ctl-explicit": "EXPLICIT", "ctl-local": "EXPLICIT STATE_EQUATION", "ctl-simplify": "STATE_EQUATION",
              "structural": "TOPOLOGICAL",
              "global": "EXPLICIT"}


def techniques(method: str) -> str:
    """The contest's technique names of an answer's ``method`` (methods joined by ``,`` give the union)."""
    from pnrd_formal.check import methods

    names = (TECHNIQUES.get(m) or methods.techniques(m) for m in method.split(","))
    return " ".join(dict.fromkeys(n for group in names for n in group.split()))


def formula_line(record: dict) -> str:
    """The contest's line for one property record (``PropertyResult.to_json()``): a verdict, or UpperBounds' value;
    an answer found on a reduced net adds ``STRUCTURAL_REDUCTION``."""
    if record["verdict"] == "UNKNOWN":
        return f"FORMULA {record['id']} CANNOT_COMPUTE"
    answer = record["value"] if record["verdict"] == "VALUE" else record["verdict"]
    names = techniques(record["method"]).split()
    if record.get("evidence", {}).get("reduction"):
        names.append("STRUCTURAL_REDUCTION")
    return f"FORMULA {record['id']} {answer} TECHNIQUES {' '.join(dict.fromkeys(names))}"


def state_space_lines(record: dict) -> list[str]:
    """The contest's four StateSpace lines for a complete enumeration, else ``CANNOT_COMPUTE``."""
    if not record["complete"]:
        return ["STATE_SPACE CANNOT_COMPUTE"]
    return [f"STATE_SPACE {key} {record[field]} TECHNIQUES EXPLICIT" for key, field in (
        ("STATES", "states"), ("TRANSITIONS", "transitions"), ("MAX_TOKEN_IN_PLACE", "max_tokens_in_place"),
        ("MAX_TOKEN_PER_MARKING", "max_tokens_in_marking"))]


def is_coloured(folder: Path) -> bool:
    """Whether the contest marks the instance as a coloured net (its ``iscolored`` file says TRUE)."""
    flag = folder / "iscolored"
    try:
        return flag.is_file() and flag.read_text(encoding="utf-8", errors="replace")[:16].strip().upper() == "TRUE"
    except OSError:
        return False


def examine(folder: str | os.PathLike, examination: str, *, deadline: float, max_bytes: int,
            max_states: int | None = None, per_property: float | None = None,
            emit: Callable[[str], None] = print) -> None:
    """Answer ``examination`` on the instance in ``folder`` before ``deadline`` (``time.perf_counter`` clock).

    Each property gets ``per_property`` seconds, or by default an even share of the time left
    (what one property leaves unused goes to the next). Raises :class:`InputError` for an
    unknown examination or a missing or malformed input file.
    """
    from pnrd_formal.pnml import read_pnml

    if examination not in EXAMINATIONS:
        raise InputError(f"unknown examination {examination!r} (the contest's: {', '.join(EXAMINATIONS)})",
                         where="BK_EXAMINATION")
    started = time.perf_counter()  # reading the files and the session's set-up count against the first property
    folder = Path(folder)
    kind = EXAMINATIONS[examination]
    if kind is None or is_coloured(folder):
        emit("DO_NOT_COMPETE")
        return
    model = folder / "model.pnml"
    if kind == "formulas":
        from pnrd_formal.check.properties import read_properties

        props = read_properties(folder / f"{examination}.xml")  # the whole file checked before any work
    net = read_pnml(model)
    if kind == "state-space":
        from pnrd_formal.check.explicit import MAX_STATES, state_space

        res = state_space(net, timeout=max(0.01, deadline - time.perf_counter()),
                          max_states=max_states or MAX_STATES, max_bytes=max_bytes)
        for line in state_space_lines(res.to_json()):
            emit(line)
        return
    from pnrd_formal.check.portfolio import Session

    session = Session(net, max_states=max_states, max_bytes=max_bytes)
    if kind == "global":
        from pnrd_formal.check.global_properties import check_global

        emit(formula_line(check_global(session, examination, timeout=max(0.01, deadline - time.perf_counter()))
                          .to_json()))
        return
    from pnrd_formal.check.portfolio import check_property

    for k, prop in enumerate(props):
        left = deadline - time.perf_counter()
        if left <= 0:
            emit(f"FORMULA {prop.id} CANNOT_COMPUTE")
            continue
        share = left / (len(props) - k)
        timeout = min(share if per_property is None else per_property, left)
        if k == 0:
            timeout = max(0.01, timeout - (time.perf_counter() - started))
        emit(formula_line(check_property(session, prop, timeout=timeout, deadline=deadline).to_json()))
