"""The bridge as a user runs it: export pnml --domain, export pddl --net, check --domain, check --planner;
the refusals of ADL and numeric constructs, the compilations that are standard, and bad input."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from pnrd_formal.bridge.grounding import ground
from pnrd_formal.bridge.isomorphism import check_task_net
from pnrd_formal.bridge.task_to_net import task_to_net
from pnrd_formal.cli import main
from pnrd_formal.errors import InputError
from pnrd_formal.schemas import validate

ROOT = Path(__file__).resolve().parent.parent
COMP = ROOT / "domains" / "pddl-competition"
DATA = ROOT / "tests" / "data" / "bridge"


def run(argv: list[str], capsys) -> tuple[int, str, str]:
    rc = main(argv)
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def test_export_pnml_of_a_task_then_check_answers_its_goal(tmp_path: Path, capsys) -> None:
    net = tmp_path / "g.pnml"
    rc, out, err = run(["export", "pnml", "--domain", str(COMP / "gripper" / "domain.pddl"), "--problem",
                        str(COMP / "gripper" / "prob01.pddl"), "-o", str(net), "--json"], capsys)
    assert rc == 0, err
    doc = json.loads(out)
    validate(doc)
    assert doc["files"] == [str(net), str(tmp_path / "g.xml")] and doc["task"]["one_safe"]["ok"] is True
    rc, out, err = run(["check", "--net", str(net), "--properties", str(tmp_path / "g.xml"), "--method", "explicit",
                        "--json"], capsys)
    assert rc == 0, err
    (rec,) = json.loads(out)["results"]
    assert rec["verdict"] == "TRUE" and len(rec["evidence"]["trace"]) == 11


def test_check_domain_problem_prints_a_validated_plan(capsys) -> None:
    rc, out, err = run(["check", "--domain", str(COMP / "gripper" / "domain.pddl"), "--problem",
                        str(COMP / "gripper" / "prob01.pddl"), "--json"], capsys)
    assert rc == 0, err
    doc = json.loads(out)
    validate(doc)
    assert doc["results"][0]["verdict"] == "TRUE"
    assert doc["task"]["validation"]["ok"] is True and doc["task"]["moves"] == 11 == len(doc["task"]["plan"])
    rc, out, _ = run(["check", "--domain", str(COMP / "gripper" / "domain.pddl"), "--problem",
                      str(ROOT / "domains" / "pddl-unsolvable" / "gripper-one-ball-two-rooms.pddl")], capsys)
    assert rc == 0 and " FALSE " in out and "plan (" not in out


def test_check_domain_builtin_4op_with_an_ipc_problem(capsys) -> None:
    rc, out, err = run(["export", "pnml", "--domain", "4op", "--problem",
                        str(ROOT / "domains" / "ipc2000-blocks" / "probBLOCKS-4-0.pddl"), "-o", "/dev/null"], capsys)
    assert rc == 2 and "-o" in err  # /dev/null is no file to write; checked before any work
    rc, out, err = run(["check", "--domain", "4op", "--problem",
                        str(ROOT / "domains" / "ipc2000-blocks" / "probBLOCKS-4-0.pddl")], capsys)
    assert rc == 0, err
    assert " TRUE " in out and "valid: validated" in out


def test_export_pddl_of_a_contest_net_and_planner_witnesses(tmp_path: Path, capsys) -> None:
    from pnrd_formal.bridge.planners import engine_available

    src = DATA / "Dekker-PT-010"
    rc, out, err = run(["export", "pddl", "--net", str(src / "model.pnml"), "--properties",
                        str(src / "ReachabilityFireability.xml"), "--property", "Dekker-PT-010-ReachabilityFireability-11",
                        "-o", str(tmp_path / "pddl"), "--json"], capsys)
    assert rc == 0, err
    doc = json.loads(out)
    validate(doc)
    assert doc["properties"][0]["bound"] == 1 and doc["properties"][0]["bound_source"] == "proved"
    assert (tmp_path / "pddl" / "domain.pddl").is_file() and (tmp_path / "pddl" / "problem.pddl").is_file()
    if not engine_available("fast-downward")[0]:
        pytest.skip("up_fast_downward is not installed")
    from pnrd_formal.check.properties import read_properties, write_properties

    props = tmp_path / "two.xml"  # an EF that holds and an AG that fails: both have witnesses
    keep = {"Dekker-PT-010-ReachabilityFireability-01", "Dekker-PT-010-ReachabilityFireability-14"}
    props.write_text(write_properties(p for p in read_properties(src / "ReachabilityFireability.xml")
                                      if p.id in keep))
    rc, out, err = run(["check", "--net", str(src / "model.pnml"), "--properties", str(props), "--planner",
                        "fast-downward", "--timeout", "30", "--json"], capsys)
    assert rc == 0, err
    oracle = dict(line.split()[1:3] for line in (src / "RF.out").read_text().splitlines()
                  if line.startswith("FORMULA"))
    answered = [r for r in json.loads(out)["results"] if r["verdict"] != "UNKNOWN"]
    assert answered, "the planner found no witness at all"
    for r in answered:  # every TRUE/FALSE is a replayed witness and agrees with the contest's verdict
        assert r["evidence"]["kind"] == "trace" and r["verdict"] == oracle[r["id"]], r


def test_counter_encoding_of_a_two_bounded_net_plans_replay(tmp_path: Path) -> None:
    from pnrd_formal.bridge.net_to_task import net_to_task
    from pnrd_formal.bridge.planners import engine_available, solve_pddl
    from pnrd_formal.check.certificate import check_trace
    from pnrd_formal.check.formula import Compare, IntConst, TokensCount, bind
    from pnrd_formal.petri.net import PetriNet

    net = PetriNet.from_arcs("two", ["a", "b", "c"], ["t", "u"], [("a", "t", 1), ("t", "b", 1), ("b", "u", 2),
                                                                  ("u", "c", 1)], {"a": 2})
    target = Compare("ge", TokensCount(("c",)), IntConst(1))
    nt = net_to_task(net, target, bound=2, bound_source="proved")
    assert nt.evaluated and "(c p-a n2)" in nt.problem
    with pytest.raises(InputError, match="over the bound 1"):
        net_to_task(net, target, bound=1, bound_source="given")
    if not engine_available("fast-downward-opt")[0]:
        pytest.skip("up_fast_downward is not installed")
    got, _ = solve_pddl("fast-downward-opt", nt.domain, nt.problem, timeout=60)
    assert got is not None and got[0].startswith("SOLVED")
    trace = nt.witness([(n, tuple(a)) for n, a in got[1]])
    assert trace == ["t", "t", "u"]
    assert check_trace(net, net.initial, trace, bind(target, net)) == (True, "")


# -- refusals and compilations ---------------------------------------------------------------------

HEAD = "(define (domain d) (:requirements :adl :fluents :derived-predicates) (:predicates (p) (q ?x))"
PROBLEM = "(define (problem x) (:domain d) (:objects o) (:init) (:goal (p)))"
REFUSED = {
    "conditional effect": HEAD + " (:action a :parameters () :precondition () :effect (when (p) (q o))))",
    "derived predicate": HEAD + " (:derived (p) (q o)) (:action a :parameters () :effect (q o)))",
    "numeric fluent": "(define (domain d) (:requirements :fluents) (:predicates (p)) (:functions (fuel))"
                      " (:action a :parameters () :effect (p)))",
    "numeric comparison": HEAD + " (:action a :parameters () :precondition (> (total-cost) 1) :effect (p)))",
    "numeric effect": HEAD + " (:action a :parameters () :effect (and (p) (decrease (total-cost) 1))))",
    "universal condition": HEAD + " (:action a :parameters () :precondition (forall (?x) (q ?x)) :effect (p)))",
    ":durative-action": HEAD + " (:durative-action a :parameters () :duration (= ?duration 1)"
                               " :condition () :effect (at end (p))))",
}


@pytest.mark.parametrize("construct", sorted(REFUSED))
def test_adl_and_numeric_constructs_are_refused_naming_the_construct_and_where(construct: str, tmp_path: Path,
                                                                                capsys) -> None:
    with pytest.raises(InputError, match=construct.replace("(", r"\(")) as exc:
        ground(REFUSED[construct], PROBLEM, domain_label="D.pddl")
    assert "D.pddl" in str(exc.value) and "\n" not in str(exc.value)
    d, p = tmp_path / "d.pddl", tmp_path / "p.pddl"
    d.write_text(REFUSED[construct])
    p.write_text(PROBLEM)
    rc, out, err = run(["export", "pnml", "--domain", str(d), "--problem", str(p), "-o", str(tmp_path / "n.pnml")],
                       capsys)
    assert rc == 2 and construct in err and err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "n.pnml").exists() and not (tmp_path / "n.xml").exists()


COMPILED = {
    # existential precondition -> an extra parameter (the translator's normalisation)
    "exists": ("(define (domain d) (:requirements :strips :existential-preconditions) (:predicates (p ?x) (q))"
               " (:action a :parameters () :precondition (exists (?x) (p ?x)) :effect (q)))",
               "(define (problem x) (:domain d) (:objects o1 o2) (:init (p o2)) (:goal (q)))"),
    # disjunctive precondition -> one ground action a disjunct
    "or": ("(define (domain d) (:requirements :strips :disjunctive-preconditions) (:predicates (p) (q) (r))"
           " (:action a :parameters () :precondition (or (p) (q)) :effect (and (r) (not (p))))"
           " (:action b :parameters () :precondition (r) :effect (and (q) (not (r)))))",
           "(define (problem x) (:domain d) (:init (p)) (:goal (and (q))))"),
    # universal effect -> expanded over the objects
    "forall effect": ("(define (domain d) (:requirements :strips :universal-preconditions) (:predicates (p ?x) (q))"
                      " (:action a :parameters () :precondition (q) :effect (and (not (q)) (forall (?x) (p ?x)))))",
                      "(define (problem x) (:domain d) (:objects o1 o2) (:init (q)) (:goal (p o1)))"),
}


@pytest.mark.parametrize("case", sorted(COMPILED))
def test_standard_compilations_keep_the_state_space(case: str) -> None:
    d, p = COMPILED[case]
    tn = task_to_net(ground(d, p))
    iso = check_task_net(d, p, tn)
    assert iso.holds, iso.reason
    if case == "or":
        assert {t.split("..v")[0] for t in tn.net.transitions if t.startswith("a")} == {"a", "a..d1"}


@pytest.mark.parametrize("argv, needle", [
    (["check", "--domain", "MISSING.pddl", "--problem", "x.pddl"], "MISSING.pddl"),
    (["check", "--domain", "{d}", "--problem", "{d}"], "not a valid PDDL task"),
    (["check", "--domain", "{d}"], "--problem"),
    (["check", "--problem", "{d}"], "--domain is required"),
    (["export", "pnml", "--domain", "{d}", "--problem", "{p}", "-o", "{o}", "--max-ground", "10"], "--max-ground"),
    (["export", "pnml", "--domain", "{d}", "--problem", "{p}", "-o", "{o}", "--max-nodes", "10"], "--max-nodes"),
    (["export", "pnml", "--domain", "{d}", "--problem", "{p}", "-o", "{o}", "--blocks", "3"], "--model"),
    (["export", "pddl", "--net", "{o}", "-o", "{o}"], "--properties"),
    (["check", "--net", "{n}", "--properties", "{x}", "--planner", "no-such"], "unknown planner"),
])
def test_bad_input_is_one_line_and_exit_2(argv: list[str], needle: str, tmp_path: Path, capsys) -> None:
    shutil.copy(DATA / "Dekker-PT-010" / "model.pnml", tmp_path / "n.pnml")
    shutil.copy(DATA / "Dekker-PT-010" / "ReachabilityFireability.xml", tmp_path / "x.xml")
    subs = {"{d}": str(COMP / "gripper" / "domain.pddl"), "{p}": str(COMP / "gripper" / "prob01.pddl"),
            "{o}": str(tmp_path / "o.pnml"), "{n}": str(tmp_path / "n.pnml"), "{x}": str(tmp_path / "x.xml")}
    rc, out, err = run([subs.get(a, a) for a in argv], capsys)
    assert rc == 2, (out, err)
    assert needle in err and err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "o.pnml").exists()


def test_net_without_a_bound_is_refused_with_the_reason(tmp_path: Path) -> None:
    from pnrd_formal.bridge.files import export_net_task
    from pnrd_formal.check.formula import Compare, Formula, IntConst, Quantifier, TokensCount
    from pnrd_formal.check.properties import Property, write_properties
    from pnrd_formal.petri.net import PetriNet
    from pnrd_formal.pnml import save_pnml

    grow = PetriNet.from_arcs("grow", ["a", "b"], ["t"], [("a", "t", 1), ("t", "a", 1), ("t", "b", 1)], {"a": 1})
    save_pnml(grow, tmp_path / "grow.pnml")
    prop = Property("p", Formula(Quantifier.EF, Compare("ge", TokensCount(("b",)), IntConst(3))))
    (tmp_path / "q.xml").write_text(write_properties([prop]))
    with pytest.raises(InputError, match="no token bound.*--bound K"):
        export_net_task(tmp_path / "grow.pnml", tmp_path / "q.xml", tmp_path / "out", timeout=0.5)
    assert not (tmp_path / "out").exists()
    # with a bound given, the task is written; a plan can only be a witness within it
    recs = export_net_task(tmp_path / "grow.pnml", tmp_path / "q.xml", tmp_path / "out", bound=3, timeout=0.5)
    assert recs[0]["bound_source"] == "given"


def test_a_planner_plan_that_is_no_witness_is_never_an_answer(monkeypatch) -> None:
    from pnrd_formal.bridge import answers, planners
    from pnrd_formal.check.properties import read_properties

    net = read_pnml_dekker()
    props = [p for p in read_properties(DATA / "Dekker-PT-010" / "ReachabilityFireability.xml")
             if p.id.endswith("-01")]
    monkeypatch.setattr(planners, "engine_available", lambda name: (True, ""))
    # a planner answering with a plan of one firing that does not reach the target (or is not enabled)
    first = net.transitions[0]
    fake = "fire-" + first.lower()
    monkeypatch.setattr(planners, "solve_pddl", lambda *a, **k: (("SOLVED_SATISFICING", [(fake, [])], ""), 0.1))
    (r,) = answers.plan_net_properties(net, props, "fast-downward", timeout=5)
    assert r.verdict.value == "UNKNOWN" and "does not replay" in r.reason
    monkeypatch.setattr(planners, "solve_pddl", lambda *a, **k: (("SOLVED_SATISFICING", [("no-such", [])], ""), 0.1))
    (r,) = answers.plan_net_properties(net, props, "fast-downward", timeout=5)
    assert r.verdict.value == "UNKNOWN" and "firing sequence" in r.reason
    monkeypatch.setattr(planners, "solve_pddl", lambda *a, **k: (("UNSOLVABLE_PROVEN", [], "no plan"), 0.1))
    (r,) = answers.plan_net_properties(net, props, "fast-downward-opt", timeout=5)
    assert r.verdict.value == "UNKNOWN" and "no certificate" in r.reason


def read_pnml_dekker():
    from pnrd_formal.pnml import read_pnml

    return read_pnml(DATA / "Dekker-PT-010" / "model.pnml")


def test_a_witness_that_does_not_validate_turns_the_answer_unknown(monkeypatch) -> None:
    from pnrd_formal.bridge import answers, plans

    # the validator runs in a forked child, which inherits the patch
    monkeypatch.setattr(plans, "_validate_read", lambda upp, d, p, steps: (False, "step 3 not applicable"))
    ans = answers.check_task(str(COMP / "gripper" / "domain.pddl"), str(COMP / "gripper" / "prob01.pddl"),
                             method="explicit", timeout=60)
    assert ans.result.verdict.value == "UNKNOWN" and "does not validate" in ans.result.reason
    assert ans.plan_valid is False


def test_timeout_bounds_the_validation_too(monkeypatch) -> None:
    """A validator slower than --timeout is cut at the deadline: the TRUE stays (the witness replays on the net),
    the plan is marked not validated with the reason, and the call ends within its limit."""
    import time

    from pnrd_formal.bridge import answers, plans

    def slow_read(d, p):
        time.sleep(60)
        raise AssertionError("not reached")

    monkeypatch.setattr(plans, "_read", slow_read)
    t0 = time.perf_counter()
    ans = answers.check_task(str(COMP / "gripper" / "domain.pddl"), str(COMP / "gripper" / "prob01.pddl"),
                             method="explicit", timeout=3)
    took = time.perf_counter() - t0
    assert ans.result.verdict.value == "TRUE" and ans.plan_valid is None
    assert "not validated against the domain within --timeout" in ans.validation
    assert took < 3 + 3, took  # the kernels' loading (not counted) and the child's teardown on top
