"""``pnrd-formal mcc`` run as the contest runs a tool: BK_* variables, the instance folder as working folder,
only the contest's lines on stdout, the confinement held by the parent process."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pnrd_formal.schemas import validate
from tests.test_check_ctl import DATA

ROOT = Path(__file__).resolve().parent.parent
INSTANCE = "DoubleExponent-PT-001"


def run_mcc(folder: Path, examination: str | None, *args: str, env: dict | None = None, limit: float = 60):
    """Run the command as the contest would (in the instance folder, BK_* set); return (status, stdout, stderr, s)."""
    full = {k: v for k, v in os.environ.items() if not k.startswith("BK_")}
    full.update({"BK_TIME_CONFINEMENT": str(limit), "BK_MEMORY_CONFINEMENT": "2048", "BK_INPUT": INSTANCE,
                 "BK_TOOL": "pnrd-formal"})
    if examination:
        full["BK_EXAMINATION"] = examination
    full.update(env or {})
    t0 = time.monotonic()
    p = subprocess.run([sys.executable, "-m", "pnrd_formal", "mcc", *args], cwd=folder, env=full,
                       capture_output=True, text=True, timeout=limit + 30)
    return p.returncode, p.stdout, p.stderr, time.monotonic() - t0


@pytest.fixture()
def instance(tmp_path: Path) -> Path:
    folder = tmp_path / INSTANCE
    shutil.copytree(DATA / INSTANCE, folder)
    return folder


def expected(short: str) -> list[str]:
    """The oracle's lines without their TECHNIQUES."""
    lines = (DATA / "oracle" / f"{INSTANCE}-{short}.out").read_text().splitlines()
    return [" ".join(line.split()[:-2]) if "TECHNIQUES" in line else line for line in lines if line.startswith(("FORMULA",
                                                                                                             "STATE"))]


def answers(out: str) -> list[str]:
    return [line.split(" TECHNIQUES ")[0] for line in out.splitlines()]


@pytest.mark.parametrize("examination, short", [
    ("ReachabilityDeadlock", "RD"), ("Liveness", "L"), ("StateSpace", "SS"), ("CTLFireability", "CTLF"),
    ("ReachabilityCardinality", "RC"),
])
def test_each_examination_prints_the_contests_answers(instance, examination, short):
    """One of each kind (a global property, StateSpace, formulas); the others' answers are tested in-process."""
    code, out, err, _ = run_mcc(instance, examination)
    assert code == 0, err
    assert answers(out) == expected(short)
    assert all(" TECHNIQUES " in line for line in out.splitlines())


def test_examinations_it_does_not_take_part_in(instance):
    code, out, _, _ = run_mcc(instance, "LTLFireability")
    assert (code, out) == (0, "DO_NOT_COMPETE\n")
    (instance / "iscolored").write_text("TRUE\n")
    code, out, _, _ = run_mcc(instance, "ReachabilityDeadlock")
    assert (code, out) == (0, "DO_NOT_COMPETE\n")


def test_flags_win_over_the_environment(instance, tmp_path):
    code, out, err, _ = run_mcc(tmp_path, "StateSpace", "--examination", "OneSafe", "--input", str(instance))
    assert code == 0, err
    assert answers(out) == expected("OS")


def test_the_time_limit_stops_the_run(instance):
    """A limit shorter than the start-up: stopped by the parent, CANNOT_COMPUTE, nothing after the limit."""
    code, out, err, secs = run_mcc(instance, "CTLFireability", "--time-limit", "0.8", "--json")
    doc = json.loads(out)
    validate(doc)
    assert code == 0 and doc["stopped"] == "time limit (0.8 s)" and doc["lines"][-1] == "CANNOT_COMPUTE"
    # its own clock, from its process start: the stop comes at the limit (loose: the machine may be loaded)
    assert doc["seconds"] < 0.8 + 5


def test_the_memory_limit_stops_the_run(instance):
    code, out, _, _ = run_mcc(instance, "StateSpace", "--max-memory", "40", "--json")
    doc = json.loads(out)
    assert code == 0 and doc["stopped"] == "memory limit (40 MiB)" and doc["lines"] == ["CANNOT_COMPUTE"]


def test_a_per_property_limit_and_json(instance):
    code, out, err, _ = run_mcc(instance, "CTLCardinality", "--timeout", "5", "--json")
    assert code == 0, err
    doc = json.loads(out)
    validate(doc)
    assert doc["stopped"] is None and len(doc["lines"]) == 16
    assert doc["peak_memory_bytes"] > 0


@pytest.mark.parametrize("env, args, message", [
    ({}, ("--examination", "Everything"), "unknown examination 'Everything'"),
    ({"BK_TIME_CONFINEMENT": "soon"}, (), "BK_TIME_CONFINEMENT: 'soon' is not a number of seconds"),
    ({"BK_MEMORY_CONFINEMENT": "-5"}, (), "BK_MEMORY_CONFINEMENT: -5 MB is not in"),
])
def test_bad_settings_are_one_line_and_status_2(instance, env, args, message):
    code, out, err, _ = run_mcc(instance, "OneSafe", *args, env=env)
    assert code == 2 and out == "" and message in err and len(err.splitlines()) == 1


def test_bad_input_files_are_one_line_and_status_2(instance, tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    code, out, err, _ = run_mcc(empty, "OneSafe")
    assert code == 2 and out == "" and "no model.pnml" in err and len(err.splitlines()) == 1
    code, out, err, _ = run_mcc(empty, None)
    assert code == 2 and "no examination" in err
    (instance / "CTLCardinality.xml").write_text("<property-set><property>")
    code, out, err, _ = run_mcc(instance, "CTLCardinality")
    assert code == 2 and out == "" and "not well-formed" in err and len(err.splitlines()) == 1


def test_the_confinement_counts_a_forked_childs_shared_pages_once():
    """A process holding 200 MiB forks a child that writes nothing: the RSS sum counts the pages twice, the physical
    figure that the confinement decides by once."""
    from pnrd_formal.child import tree_pss, tree_rss

    code = ("import os, sys, time, numpy as np\n"
            "a = np.ones(200 << 17)\n"  # 200 MiB of float64, every page written
            "if os.fork() == 0:\n    time.sleep(30)\n    os._exit(0)\n"
            "print('ready', flush=True)\ntime.sleep(30)\n")
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, start_new_session=True)
    try:
        assert proc.stdout.readline().strip() == b"ready"
        time.sleep(0.2)
        rss, pss = tree_rss(proc.pid), tree_pss(proc.pid)
        assert rss > 390 << 20, rss
        assert 200 << 20 < pss < 280 << 20, pss
    finally:
        os.killpg(proc.pid, 9)
        proc.wait()
