"""iPNRD: the tag holds the firing vector and a history; the agent's reader holds A and the agent's marking.

Section 2.2: "In the iPNRD, the tag stores information about the firing vector u_k,
while the adjacent matrix A^t and the current marking M_k are associated with the RFID
Reader/Antenna", and the tag "can also hold the history composed by the agents Id,
timestamps and additional information". The Walker example: at w_0 the agent reads
Tag 1, t0 fires, the agent is now at p1 and Tag 1 records (w1, w_0, timestamp).

A tag may hold several firing vectors: "each tag has a set of transition it is related to
depending on what is the direction of the trail". The agent fires the one that applies
to its marking; several applying is a reader conflict, as in PNRD.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from pnrd_formal.errors import InputError, PnrdException
from pnrd_formal.petri.firing import firing_vector, next_state
from pnrd_formal.petri.marking import Marking, format_marking, marking_from_places
from pnrd_formal.petri.net import PetriNet
from pnrd_formal.pnrd.calculus import describe_vector
from pnrd_formal.pnrd.policy import DecisionPolicy, decide
from pnrd_formal.pnrd.reader import NoTransitionApplies, check_reader_net, negative_places
from pnrd_formal.pnrd.tag import int_vector as _ints

Clock = Callable[[], float]


@dataclass(frozen=True)
class HistoryRecord:
    """One read of an iPNRD tag: the agent, its marking before the read, the time, and what fired."""

    agent: str
    previous: Marking
    timestamp: float
    fired: tuple[int, ...] = ()
    info: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.agent, str) or not self.agent:
            raise InputError(f"agent id must be a non-empty string, got {self.agent!r}", where="history record")
        object.__setattr__(self, "previous", _ints(self.previous, "previous marking", "history record", signed=False))
        object.__setattr__(self, "fired", _ints(self.fired, "fired vector", "history record", signed=False))
        if isinstance(self.timestamp, bool) or not isinstance(self.timestamp, int | float):
            raise InputError(f"timestamp must be a number, got {self.timestamp!r}", where="history record")
        object.__setattr__(self, "info", dict(self.info))

    def to_json(self) -> dict[str, Any]:
        return {"agent": self.agent, "previous": list(self.previous), "timestamp": self.timestamp,
                "fired": list(self.fired), "info": dict(self.info)}


@dataclass(frozen=True)
class IpnrdTag:
    """A tag on the agents' route: its id, the firing vector(s) it stands for, and its read history."""

    tag_id: str
    vectors: tuple[tuple[int, ...], ...]
    history: tuple[HistoryRecord, ...] = ()

    def __post_init__(self) -> None:
        where = f"iPNRD tag {self.tag_id!r}"
        if not isinstance(self.tag_id, str) or not self.tag_id:
            raise InputError(f"tag id must be a non-empty string, got {self.tag_id!r}", where="iPNRD tag")
        vs = tuple(_ints(v, "firing vector", where, signed=False) for v in self.vectors)
        if not vs:
            raise InputError("the tag holds no firing vector", where=where)
        if len({len(v) for v in vs}) != 1:
            raise InputError("firing vectors of different lengths", where=where)
        object.__setattr__(self, "vectors", vs)
        object.__setattr__(self, "history", tuple(self.history))

    @classmethod
    def for_transitions(cls, net: PetriNet, tag_id: str, *transitions: str | Iterable[str]) -> "IpnrdTag":
        """Build a tag with one firing vector per argument: ``"t0"`` or a list of transitions fired together.

        >>> from pnrd_formal.petri.net import PetriNet
        >>> n = PetriNet.from_incidence("line", ["p0", "p1"], ["t0", "t1"], [[-1, 1], [1, -1]])
        >>> IpnrdTag.for_transitions(n, "Tag 1", "t0", "t1").vectors
        ((1, 0), (0, 1))
        """
        vs = tuple(firing_vector(net, [t] if isinstance(t, str) else list(t)) for t in transitions)
        return cls(tag_id, vs)

    @property
    def firing(self) -> tuple[int, ...]:
        """The tag's firing vector u_k, when it holds exactly one."""
        if len(self.vectors) != 1:
            raise InputError(f"tag holds {len(self.vectors)} firing vectors, not one", where=f"iPNRD tag {self.tag_id}")
        return self.vectors[0]

    def with_record(self, record: HistoryRecord) -> "IpnrdTag":
        return IpnrdTag(self.tag_id, self.vectors, self.history + (record,))

    def to_json(self) -> dict[str, Any]:
        return {"tag_id": self.tag_id, "vectors": [list(v) for v in self.vectors],
                "history": [r.to_json() for r in self.history]}


@dataclass(frozen=True)
class AgentRead:
    """The result of an agent reading a tag: the agent and the tag after the read, and what fired."""

    agent: "Agent"
    tag: IpnrdTag
    fired: tuple[int, ...]


@dataclass(frozen=True)
class Agent:
    """An active agent whose reader holds the net (``A``) and the agent's current marking.

    Reading is a pure step: :meth:`read` returns a new agent and a new tag and leaves both
    inputs as they were, so on the exception nothing has changed anywhere.
    """

    agent_id: str
    net: PetriNet
    marking: Marking
    policy: DecisionPolicy | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.agent_id, str) or not self.agent_id:
            raise InputError(f"agent id must be a non-empty string, got {self.agent_id!r}", where="agent")
        check_reader_net(self.net, f"agent {self.agent_id}")
        m = _ints(self.marking, "marking", f"agent {self.agent_id}", signed=False)
        if len(m) != len(self.net.places):
            raise InputError(f"marking has {len(m)} components, net {self.net.name} has {len(self.net.places)} places",
                             where=f"agent {self.agent_id}")
        object.__setattr__(self, "marking", m)

    @classmethod
    def at(cls, agent_id: str, net: PetriNet, places: Iterable[str] | Mapping[str, int],
           policy: DecisionPolicy | None = None) -> "Agent":
        return cls(agent_id, net, marking_from_places(net.places, places), policy)

    def read(self, tag: IpnrdTag, *, clock: Clock = time.time, info: Mapping[str, str] | None = None) -> AgentRead:
        """Read ``tag``: fire its vector on the agent's marking; record (agent, previous marking, time) on the tag.

        ``clock`` gives the timestamp (inject a fixed one in tests). A negative next marking
        raises :class:`PnrdException` with this agent as the reader.
        """
        if not isinstance(tag, IpnrdTag):
            raise InputError(f"expected an IpnrdTag, got {type(tag).__name__}", where=f"agent {self.agent_id}")
        n_t = len(self.net.transitions)
        if len(tag.vectors[0]) != n_t:
            raise InputError(f"tag {tag.tag_id} holds vectors of {len(tag.vectors[0])} components, net "
                             f"{self.net.name} has {n_t} transitions", where=f"agent {self.agent_id}")
        results = [(u, next_state(self.net, self.marking, u)) for u in tag.vectors]
        ok = [(u, m) for u, m in results if min(m, default=0) >= 0]
        if len(ok) == 1:
            u, nxt = ok[0]
        elif not ok:
            if len(results) == 1:
                u, nxt = results[0]
                raise PnrdException(self.agent_id, describe_vector(self.net, u), negative_places(self.net, nxt), nxt)
            attempts = tuple((describe_vector(self.net, u), m, negative_places(self.net, m)) for u, m in results)
            raise NoTransitionApplies(self.agent_id, attempts, f"no firing vector of {tag.tag_id} applies to the "
                                      f"agent at {format_marking(self.net.places, self.marking)}")
        else:
            names = tuple(describe_vector(self.net, u) for u, _ in ok)
            chosen = decide(self.policy, self.agent_id, self.net, self.marking, names, tag.tag_id)
            u, nxt = ok[names.index(chosen)]
        record = HistoryRecord(self.agent_id, self.marking, clock(), u, info or {})
        return AgentRead(Agent(self.agent_id, self.net, nxt, self.policy), tag.with_record(record), u)

    def describe(self) -> str:
        return f"{self.agent_id} at {format_marking(self.net.places, self.marking)}"


#: the brief's name for the agent's reader: the agent *is* its reader (it holds A and M_k)
AgentReader = Agent
