"""Read and write property files in the Model Checking Contest's XML (``property-set`` of ``property``).

Reachability properties are EF/AG over a state formula (:class:`~pnrd_formal.check.formula.Formula`);
UpperBounds properties are a ``place-bound`` (:class:`~pnrd_formal.check.formula.UpperBound`).
The MCC publishes its formulas as ``<property-set xmlns="http://mcc.lip6.fr/">`` with one
``<property>`` (``<id>``, ``<description>``, ``<formula>``) each; TAPAAL and other tools write
the same elements in their own namespace or none, so elements are matched by local name.

Two kinds of trouble are kept apart:

* a **malformed** file (not XML, a DTD, a missing ``<id>``, ``<integer-le>`` with one operand, a
  constant that is not an integer, a duplicate id) is an :class:`InputError` naming the element;
* a **well-formed property outside the supported subset** (LTL's ``next``...) is read as :class:`Property`
  with ``formula=None`` and the reason in ``unsupported``; the checker answers it UNKNOWN with that reason, never a guess.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from dataclasses import dataclass
from xml.sax.saxutils import escape

from pnrd_formal import xmlio
from pnrd_formal.check.ctl_formula import Ctl, parse as parse_ctl
from pnrd_formal.check.formula import Formula, Quantifier, UpperBound
from pnrd_formal.check.formula_xml import (
    Unsupported, elements, ids, leaf_text, local, no_text, operands, state_formula, write_state, xml_text,
)
from pnrd_formal.errors import InputError
from pnrd_formal.limits import FORMULA_MAX_DEPTH, FORMULA_MAX_DIGITS, PROPERTY_FILE_MAX_BYTES

#: the MCC's namespace, written by :func:`write_properties`
MCC_NAMESPACE = "http://mcc.lip6.fr/"
# the reader recurses, so the nesting is bounded (limits.FORMULA_MAX_DEPTH)
MAX_BYTES, MAX_DEPTH, MAX_DIGITS = PROPERTY_FILE_MAX_BYTES, FORMULA_MAX_DEPTH, FORMULA_MAX_DIGITS


@dataclass(frozen=True)
class Property:
    """One ``<property>``: its id, description and formula (``None`` with the reason when unsupported)."""

    id: str
    formula: Formula | UpperBound | None
    description: str = ""
    unsupported: str = ""
    #: a CTL formula (:mod:`pnrd_formal.check.ctl_formula`) when the formula nests path quantifiers beyond EF / AG
    ctl: Ctl | None = None


def _formula(el: ET.Element, where: str) -> Formula | UpperBound:
    (top,) = operands(el, where, at_least=1, exactly=1)
    name = local(top.tag)
    if name == "place-bound":  # UpperBounds: the formula is the integer expression itself
        return UpperBound(ids(top, "place", where))
    pairs = {("exists-path", "finally"): Quantifier.EF, ("all-paths", "globally"): Quantifier.AG}
    if name in ("exists-path", "all-paths"):
        (inner,) = operands(top, where, at_least=1, exactly=1)
        key = (name, local(inner.tag))
        if key not in pairs:
            raise Unsupported(f"<{name}><{local(inner.tag)}> is outside the supported subset (only EF and AG)")
        (body,) = operands(inner, where, at_least=1, exactly=1)
        return Formula(pairs[key], state_formula(body, where, 2))
    raise Unsupported(f"top-level <{name}> is outside the supported subset (only exists-path/finally and "
                       "all-paths/globally)")


def _other_logic(ident: str, desc: str, formula: ET.Element, where: str, why: str) -> Property:
    """A formula beyond EF / AG: CTL when it reads as CTL, else unsupported with the reason."""
    try:
        tree = parse_ctl(formula, where)
    except Unsupported:
        return Property(ident, None, desc, unsupported=why)
    return Property(ident, None, desc, unsupported=why, ctl=tree)


def read_properties(source: str | bytes | os.PathLike, *, max_bytes: int = MAX_BYTES) -> tuple[Property, ...]:
    """Read a ``property-set`` from a path, or from XML text/bytes given directly."""
    root, label = xmlio.read(source, what="property", max_bytes=max_bytes)
    if local(root.tag) != "property-set":
        raise InputError(f"root element is <{local(root.tag)}>, expected <property-set>", where=label)
    no_text(root, label)
    out: list[Property] = []
    seen: set[str] = set()
    for n, el in enumerate(elements(root), 1):
        where = f"{label}: property {n}"
        if local(el.tag) != "property":
            raise InputError(f"<property-set> holds <{local(el.tag)}>; only <property> elements", where=where)
        no_text(el, where)
        fields: dict[str, ET.Element] = {}
        for k in elements(el):
            key = local(k.tag)
            if key in fields:
                raise InputError(f"<property> has two <{key}> elements", where=where)
            fields[key] = k
        if "id" not in fields:
            raise InputError("<property> has no <id>", where=where)
        ident = leaf_text(fields["id"], where)
        bad = next((c for c in ident if ord(c) < 32), None)
        if bad is not None:  # not echoed: one line means one line, whatever the file holds
            raise InputError(f"<id> holds a control character (U+{ord(bad):04X})", where=where)
        where = f"{label}: property {ident!r}"
        if ident in seen:
            raise InputError("duplicate property id", where=where)
        seen.add(ident)
        desc_el = fields.get("description")
        desc = ""
        if desc_el is not None:
            if elements(desc_el):
                raise InputError("<description> must hold text, not elements", where=where)
            desc = (desc_el.text or "").strip()
        if "formula" not in fields:
            raise InputError("<property> has no <formula>", where=where)
        try:
            out.append(Property(ident, _formula(fields["formula"], where), desc))
        except Unsupported as exc:
            out.append(_other_logic(ident, desc, fields["formula"], where, str(exc)))
    return tuple(out)


# -- writing ------------------------------------------------------------------------------

def write_properties(properties: Iterable[Property]) -> str:
    """Write properties as an MCC ``property-set`` (namespace :data:`MCC_NAMESPACE`)."""
    lines = ['<?xml version="1.0" encoding="utf-8"?>', f'<property-set xmlns="{MCC_NAMESPACE}">']
    seen: set[str] = set()
    for p in properties:
        if p.formula is None:
            raise InputError(f"property {p.id!r} has no supported formula to write ({p.unsupported})")
        if p.id in seen:
            raise InputError(f"duplicate property id {p.id!r}")
        seen.add(p.id)
        lines += ["  <property>", f"    <id>{xml_text(p.id, 'property id')}</id>"]
        if p.description:
            if any(ord(c) < 32 and c not in "\t" for c in p.description) or p.description != p.description.strip():
                raise InputError(f"description of {p.id!r} cannot be written (padded or a control character)")
            lines.append(f"    <description>{escape(p.description)}</description>")
        if isinstance(p.formula, UpperBound):
            lines += ["    <formula>", "      <place-bound>",
                      *(f"        <place>{xml_text(q, 'place id')}</place>" for q in p.formula.places),
                      "      </place-bound>", "    </formula>", "  </property>"]
            continue
        outer, inner = (("exists-path", "finally") if p.formula.quantifier == Quantifier.EF
                        else ("all-paths", "globally"))
        lines += ["    <formula>", f"      <{outer}>", f"        <{inner}>", *write_state(p.formula.body, " " * 10),
                  f"        </{inner}>", f"      </{outer}>", "    </formula>", "  </property>"]
    lines.append("</property-set>")
    return "\n".join(lines) + "\n"
