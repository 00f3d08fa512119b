"""``pnrd-formal check`` and ``export properties``: rows, JSON records, MCC lines, folders, bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from check_helpers import write_mutex

from pnrd_formal.model_properties import expected
from pnrd_formal.check.properties import read_properties
from pnrd_formal.cli import main
from pnrd_formal.paths import project_root
from tests.test_check_properties import MALFORMED

PROPS = """<?xml version="1.0"?>
<property-set xmlns="http://mcc.lip6.fr/">
<property><id>both</id><formula><exists-path><finally><conjunction>
<integer-ge><tokens-count><place>cs1</place></tokens-count><integer-constant>1</integer-constant></integer-ge>
<integer-ge><tokens-count><place>cs2</place></tokens-count><integer-constant>1</integer-constant></integer-ge>
</conjunction></finally></exists-path></formula></property>
<property><id>enter2</id><formula><exists-path><finally><is-fireable><transition>x2</transition></is-fireable>
</finally></exists-path></formula></property>
<property><id>live</id><formula><all-paths><globally><negation><deadlock/></negation></globally></all-paths>
</formula></property>
<property><id>ctl</id><formula><exists-path><finally><all-paths><globally><true/></globally></all-paths></finally>
</exists-path></formula></property>
</property-set>
"""


@pytest.fixture()
def mutex(tmp_path):
    return write_mutex(tmp_path, PROPS)


def test_json_records(mutex, capsys):
    assert main(["check", "--net", str(mutex / "model.pnml"), "--properties", str(mutex / "props.xml"),
                 "--json"]) == 0
    recs = json.loads(capsys.readouterr().out)["results"]
    assert [set(r) for r in recs] == [{"id", "verdict", "method", "seconds", "evidence", "reason"}] * 4
    assert [(r["id"], r["verdict"]) for r in recs] == [("both", "FALSE"), ("enter2", "TRUE"), ("live", "TRUE"),
                                                       ("ctl", "TRUE")]
    assert recs[1]["evidence"]["trace"] == ["e2"]
    # the CTL property, E F A G true, folds to true by its own constants (no proof needed)
    assert recs[3]["method"] == "ctl-simplify" and "fold it to true" in recs[3]["evidence"]["summary"]
    assert main(["check", "--net", str(mutex / "model.pnml"), "--properties", str(mutex / "props.xml"),
                 "--json", "--method", "explicit"]) == 0
    recs = json.loads(capsys.readouterr().out)["results"]
    assert recs[3]["method"] == "ctl-explicit" and "complete graph of 3 markings" in recs[3]["evidence"]["summary"]


def test_mcc_lines(mutex, capsys):
    assert main(["check", "--net", str(mutex / "model.pnml"), "--properties", str(mutex / "props.xml"),
                 "--format", "mcc", "--method", "explicit"]) == 0
    assert capsys.readouterr().out.splitlines() == [
        "FORMULA both FALSE TECHNIQUES EXPLICIT", "FORMULA enter2 TRUE TECHNIQUES EXPLICIT",
        "FORMULA live TRUE TECHNIQUES EXPLICIT", "FORMULA ctl TRUE TECHNIQUES EXPLICIT"]
    # a walk shows reachability only: "both" (never reachable) and "live" (an AG that holds) stay open
    assert main(["check", "--net", str(mutex / "model.pnml"), "--properties", str(mutex / "props.xml"),
                 "--format", "mcc", "--method", "walk", "--timeout", "1"]) == 0
    assert capsys.readouterr().out.splitlines() == [
        "FORMULA both CANNOT_COMPUTE", "FORMULA enter2 TRUE TECHNIQUES RANDOM_WALK",
        "FORMULA live CANNOT_COMPUTE", "FORMULA ctl CANNOT_COMPUTE"]


def test_state_space(mutex, capsys):
    assert main(["check", "--net", str(mutex / "model.pnml"), "--state-space", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)["state_space"]
    assert (data["complete"], data["states"], data["transitions"], data["max_tokens_in_place"],
            data["max_tokens_in_marking"]) == (True, 3, 4, 1, 3)
    assert main(["check", "--net", str(mutex / "model.pnml"), "--state-space", "--format", "mcc"]) == 0
    assert "STATE_SPACE STATES 3 TECHNIQUES EXPLICIT" in capsys.readouterr().out
    assert main(["check", "--net", str(mutex / "model.pnml"), "--state-space", "--max-states", "2"]) == 0
    out = capsys.readouterr().out
    assert "not completed" in out and "at least 1 state(s)" in out


def test_an_incomplete_state_space_claims_no_figure(mutex, capsys):
    """Stopped before the 3 markings: the four figures are unknown (null), the lower bounds are what was stored."""
    from pnrd_formal.schemas import validate

    assert main(["check", "--net", str(mutex / "model.pnml"), "--state-space", "--max-states", "2", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    validate(doc)
    data = doc["state_space"]
    assert data["complete"] is False
    assert [data[k] for k in ("states", "transitions", "max_tokens_in_place", "max_tokens_in_marking")] == [None] * 4
    lb = data["lower_bounds"]
    assert 1 <= lb["states"] < 3 and 0 <= lb["transitions"] < 4 and lb["max_tokens_in_place"] == 1
    assert 1 <= lb["max_tokens_in_marking"] <= 3  # the complete space has 3: a bound, never more


def _models_folder(root: Path, mutex: Path) -> Path:
    """The contest's layout: models a and b (the mutex net and its properties), c with a broken net."""
    for name in ("a", "b"):
        (root / name).mkdir()
        (root / name / "model.pnml").write_bytes((mutex / "model.pnml").read_bytes())
        (root / name / "ReachabilityCardinality.xml").write_text(PROPS)
    (root / "c").mkdir()
    (root / "c" / "model.pnml").write_text("<pnml>")
    (root / "c" / "x.xml").write_text(PROPS)
    return root


def test_folder_mode(mutex, tmp_path_factory, capsys):
    root = _models_folder(tmp_path_factory.mktemp("models"), mutex)
    assert main(["check", "--folder", str(root), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert [m["model"] for m in data["models"]] == ["a", "b", "c"]
    assert data["models"][2]["error"] and "\n" not in data["models"][2]["error"]
    assert len(data["results"]) == 8 and {r["model"] for r in data["results"]} == {"a", "b"}


def test_folder_mode_on_a_dask_cluster_gives_the_local_rows(mutex, tmp_path_factory, capsys):
    """``--scheduler``: the same models and verdicts as the local run, through a real (local) Dask cluster."""
    distributed = pytest.importorskip("distributed")
    root = _models_folder(tmp_path_factory.mktemp("dask-models"), mutex)

    def rows(data):
        return sorted((r["model"], r["id"], r["verdict"], r["method"]) for r in data["results"])

    assert main(["check", "--folder", str(root), "--json"]) == 0
    local = json.loads(capsys.readouterr().out)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, host="127.0.0.1", dashboard_address=None,
                                  processes=True) as cluster:
        assert main(["check", "--folder", str(root), "--json", "--scheduler", cluster.scheduler_address]) == 0
    dask = json.loads(capsys.readouterr().out)
    assert [m["model"] for m in dask["models"]] == ["a", "b", "c"] and dask["models"][2]["error"]
    assert rows(dask) == rows(local) and len(rows(dask)) == 8


def test_unreachable_scheduler_is_one_line(mutex, tmp_path_factory, capsys):
    pytest.importorskip("distributed")
    root = tmp_path_factory.mktemp("dask-none")
    (root / "a").mkdir()
    (root / "a" / "model.pnml").write_bytes((mutex / "model.pnml").read_bytes())
    (root / "a" / "p.xml").write_text(PROPS)
    code, out, err = _main(capsys, "check", "--folder", str(root), "--scheduler", "tcp://127.0.0.1:9")
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1 and "scheduler" in err


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pnrd_formal", *args], capture_output=True, text=True, timeout=120,
                          cwd=project_root())


def _main(capsys, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_bad_input_in_a_real_process_is_one_line(mutex):
    (mutex / "bad.xml").write_text(MALFORMED["one-operand"])
    r = _cli("check", "--net", str(mutex / "model.pnml"), "--properties", str(mutex / "bad.xml"))
    assert r.returncode == 2 and r.stdout == "" and len(r.stderr.strip().splitlines()) == 1
    assert "Traceback" not in r.stderr and "<integer-le> needs 2 operands" in r.stderr


@pytest.mark.parametrize("name", ["not-xml", "dtd", "no-id", "one-operand", "not-an-integer", "deep",
                                  "control-char-id", "duplicate-id"])
def test_malformed_property_file_exit_2(mutex, name, capsys):
    f = mutex / "bad.xml"
    data = MALFORMED[name]
    f.write_bytes(data if isinstance(data, bytes) else data.encode())
    code, out, err = _main(capsys, "check", "--net", str(mutex / "model.pnml"), "--properties", str(f))
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


@pytest.mark.parametrize("args", [
    ["--properties", "{d}/props.xml"],                                  # no --net
    ["--net", "{d}/model.pnml"],                                        # no --properties
    ["--net", "{d}/model.pnml", "--properties", "{d}/missing.xml"],
    ["--net", "{d}/model.pnml", "--properties", "{d}"],                 # a folder
    ["--net", "{d}/model.pnml", "--properties", "{d}/unknown.xml"],     # unknown place
    ["--net", "{d}/model.pnml", "--properties", "{d}/props.xml", "--timeout", "-1"],
    ["--net", "{d}/model.pnml", "--properties", "{d}/props.xml", "--method", "magic"],
    ["--folder", "{d}/props.xml"],
])
def test_bad_arguments_exit_2(mutex, args, capsys):
    (mutex / "unknown.xml").write_text(PROPS.replace("<place>cs2</place>", "<place>nowhere</place>"))
    code, out, err = _main(capsys, "check", *[a.format(d=mutex) for a in args])
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


MODELS = sorted(p for p in (project_root() / "domains" / "properties").iterdir() if p.is_dir())


def test_domain_files_are_what_export_writes(tmp_path):
    """The shipped property files are the output of ``export properties`` (kept in sync)."""
    assert MODELS
    for folder in MODELS:
        model, _, blocks = folder.name.rpartition("-")
        out = tmp_path / f"{folder.name}.xml"
        assert main(["export", "properties", "--model", model, "--blocks", blocks, "-o", str(out)]) == 0
        assert out.read_text() == (folder / "ReachabilityCardinality.xml").read_text()


def test_domain_models_answered_as_expected(capsys):
    """Every shipped property is answered, with the verdict its description expects."""
    for folder in MODELS:
        want = {p.id: expected(p) for p in read_properties(folder / "ReachabilityCardinality.xml")}
        assert main(["check", "--net", str(folder / "model.pnml"), "--properties",
                     str(folder / "ReachabilityCardinality.xml"), "--json"]) == 0
        got = {r["id"]: r["verdict"] for r in json.loads(capsys.readouterr().out)["results"]}
        assert got == want


def test_export_properties_refuses_unknown_model(tmp_path, capsys):
    assert _main(capsys, "export", "properties", "--model", "walker", "-o", str(tmp_path / "x.xml"))[0] == 2
    assert not (tmp_path / "x.xml").exists()


def test_project_root_has_the_domain_folder():
    assert Path(project_root(), "domains", "properties").is_dir()
