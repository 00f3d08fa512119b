"""Benchmark of ``pnrd-formal mcc`` on the Model Checking Contest 2021 instances, scored against the consensus.

Every (instance, examination) runs as the contest runs a tool: a fresh process of
``pnrd-formal mcc`` started in the instance's folder with ``BK_EXAMINATION``, ``BK_INPUT``,
``BK_TIME_CONFINEMENT`` and ``BK_MEMORY_CONFINEMENT`` set. The lines it prints are read as they
come, each stamped with its arrival time, and the whole process tree's memory is sampled every
0.05 s: physical (``child.tree_pss``: the pages a forked solver child shares with the worker count
once), which the memory target is judged by, and RSS (those pages twice), recorded beside. Each answer is compared with the contest's consensus
(``oracle/<instance>-<EX>.out``; a ``?`` there is no consensus: neither right nor wrong).

Per examination: answered (right + wrong), wrong, unknown, excluded (no consensus), the median
and 90th percentile of the time per answer (from the previous line, the first one from the
end of the command's start-up, which it logs on stderr), the start-up itself, the peak memory, and the targets of issue 22 (0 wrong;
ReachabilityDeadlock and the global properties >= 90 % answered, CTL >= 70 %, every answer
within its limit + 2 s, memory within ``--max-memory`` + 10 %). Per model: the structural
reductions' size (places and transitions removed, ``check/reductions.py``, no property kept
visible: what the net allows at most).

    python3 experiments/mcc_benchmark.py [--examinations RD,QL,...] [--instances GLOB,...]
        [--timeout 5] [--time-limit 60] [--max-memory 2048] [--mcc DIR]

``--timeout`` is the limit of one property (the examination's time limit is then that times the
number of properties plus a start-up allowance, unless ``--time-limit`` is given); the global
properties and StateSpace get ``--time-limit`` (default: ``--timeout`` x 4). The archives of
``--mcc`` (default ``../shared/mcc2021``) are unpacked once into ``/tmp/pnrd-mcc2021``. Writes
``experiments/results/mcc-benchmark-DATE.json`` and ``.md`` with the machine and its load
(before, during and after: the machine may be shared).
"""

from __future__ import annotations

import argparse
import datetime as dt
import fnmatch
import json
import os
import select
import statistics
import subprocess
import sys
import tarfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
RESULTS = ROOT / "experiments" / "results"

#: the contest's examinations and the suffix of their oracle files
SHORT = {"ReachabilityDeadlock": "RD", "QuasiLiveness": "QL", "StableMarking": "SM", "Liveness": "L",
         "OneSafe": "OS", "StateSpace": "SS", "ReachabilityCardinality": "RC", "ReachabilityFireability": "RF",
         "UpperBounds": "UB", "CTLCardinality": "CTLC", "CTLFireability": "CTLF"}
GLOBAL = ("ReachabilityDeadlock", "QuasiLiveness", "StableMarking", "Liveness", "OneSafe")
#: share of the answers with a consensus that must be answered (issue 22)
TARGETS = {**{e: 0.9 for e in GLOBAL}, "CTLCardinality": 0.7, "CTLFireability": 0.7,
           "ReachabilityCardinality": 0.97, "ReachabilityFireability": 0.97, "UpperBounds": 0.9}
STARTUP_S = 5.0  # added to a formula examination's time limit: two interpreters, numba's cache


def unpack(mcc: Path, dest: Path, names: list[str]) -> None:
    dest.mkdir(parents=True, exist_ok=True)
    for name in names:
        if not (dest / name / "model.pnml").is_file():
            with tarfile.open(mcc / "models" / f"{name}.tgz") as tar:
                tar.extractall(dest, filter="data")


def oracle(mcc: Path, name: str, exam: str) -> dict[str, str]:
    """The consensus: formula id (or STATE_SPACE key) -> answer."""
    path = mcc / "oracle" / f"{name}-{SHORT[exam]}.out"
    out: dict[str, str] = {}
    if not path.is_file():
        return out
    for line in path.read_text().splitlines():
        p = line.split()
        if len(p) >= 3 and p[0] == "FORMULA":
            out[p[1]] = p[2]
        elif len(p) >= 3 and p[0] == "STATE_SPACE":
            out[p[1]] = p[2]
    return out


def run_one(folder: Path, exam: str, *, time_limit: float, max_memory: int, timeout: float | None) -> dict:
    """Run ``pnrd-formal mcc`` once; return its lines with arrival times, wall time, peak memory, status."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("BK_")}
    env.update({"BK_EXAMINATION": exam, "BK_INPUT": folder.name, "BK_TIME_CONFINEMENT": repr(time_limit),
                "BK_MEMORY_CONFINEMENT": str(max_memory), "BK_TOOL": "pnrd-formal"})
    cmd = [sys.executable, "-m", "pnrd_formal", "mcc"] + (["--timeout", repr(timeout)] if timeout else [])
    from pnrd_formal.child import tree_pss, tree_rss

    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, cwd=folder, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    lines: list[tuple[float, str]] = []
    peak = peak_pss = 0
    buf = b""
    fd = proc.stdout.fileno()
    while True:
        ready, _, _ = select.select([fd], [], [], 0.05)
        if ready:
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                break
            buf += chunk
            *done, buf = buf.split(b"\n")
            now = time.monotonic() - t0
            lines += [(now, raw.decode("utf-8", "replace").strip()) for raw in done if raw.strip()]
        peak = max(peak, tree_rss(proc.pid))
        peak_pss = max(peak_pss, tree_pss(proc.pid))
        if time.monotonic() - t0 > time_limit + 60:  # the command holds its own limit; this only guards the bench
            proc.kill()
            break
    err = proc.stderr.read().decode("utf-8", "replace")
    code = proc.wait()
    # the command's closing log line says when its start-up (two interpreters, numba's cache) was over
    startup = None
    for line in err.splitlines():
        if line.startswith("pnrd-formal mcc:") and "ready after " in line:
            startup = float(line.split("ready after ")[1].split(" s")[0])
    return {"lines": lines, "seconds": time.monotonic() - t0, "peak_bytes": peak, "peak_pss_bytes": peak_pss,
            "status": code,
            "stderr": err.strip()[-300:], "startup_s": startup}


def answer_gaps(times: list[float], startup: float) -> dict[float, float]:
    """The time each answer took: from the previous line or from the end of the start-up, whichever is later.

    An answer that arrives before the start-up's end (the parent answers some examinations
    structurally while the child still loads) is timed from the previous line (or the start),
    so no time is negative.
    """
    out = {}
    prev = 0.0
    for w in times:
        out[w] = w - (max(prev, startup) if w >= startup else prev)
        prev = w
    return out


def rescore(path: Path) -> None:
    """Recompute the answers' times and the summary of a recorded run (the same arrivals and verdicts)."""
    doc = json.loads(path.read_text())
    for r in doc["runs"]:
        arrived = sorted(a["arrived_s"] for a in r["answers"] if a["arrived_s"] is not None)
        gaps = answer_gaps(arrived, r.get("startup_s") or 0.0)
        for a in r["answers"]:
            gap = gaps.get(a["arrived_s"]) if a["arrived_s"] is not None else None
            a["seconds"] = gap
            a["within_limit"] = gap is None or gap <= r["per_answer_limit_s"] + 2.0
    exams = doc["settings"]["examinations"]
    doc["summary"] = [summarise(e, [r for r in doc["runs"] if r["examination"] == e], doc["settings"]["max_memory"])
                      for e in exams if any(r["examination"] == e for r in doc["runs"])]
    path.write_text(json.dumps(doc, indent=1) + "\n")
    write_md(path.with_suffix(".md"), doc)
    print(f"rescored {path} and its .md")


def score(exam: str, run: dict, want: dict[str, str], per_answer_limit: float) -> list[dict]:
    """One record per expected answer: verdict, right/wrong/unknown/excluded, time since the previous line."""
    got: dict[str, tuple[float, str]] = {}
    for when, line in run["lines"]:
        p = line.split()
        if exam == "StateSpace" and len(p) >= 3 and p[0] == "STATE_SPACE" and p[1] != "CANNOT_COMPUTE":
            got[p[1]] = (when, p[2])
        elif len(p) >= 3 and p[0] == "FORMULA":
            got[p[1]] = (when, "UNKNOWN" if p[2] == "CANNOT_COMPUTE" else p[2])
    gaps = answer_gaps(sorted(w for w, _ in got.values()), run.get("startup_s") or 0.0)
    out = []
    for key, expected in want.items():
        when, answer = got.get(key, (None, "UNKNOWN"))
        if answer == "UNKNOWN":
            outcome = "unknown"
        elif expected == "?":
            outcome = "excluded"
        else:
            outcome = "right" if answer == expected else "wrong"
        gap = gaps.get(when) if when is not None else None
        out.append({"id": key, "answer": answer, "expected": expected, "outcome": outcome, "arrived_s": when,
                    "seconds": gap, "within_limit": gap is None or gap <= per_answer_limit + 2.0})
    return out


def reductions(folder: Path) -> dict | None:
    """The structural reductions' size on the net with nothing kept visible (in this process)."""
    try:
        from pnrd_formal.check.reductions import reduce_net
        from pnrd_formal.pnml import read_pnml

        net = read_pnml(folder / "model.pnml")
        t0 = time.perf_counter()
        red = reduce_net(net, deadline=time.perf_counter() + 10)
        places, transitions = red.removed
        return {"places": len(net.places), "transitions": len(net.transitions), "places_removed": places,
                "transitions_removed": transitions, "seconds": round(time.perf_counter() - t0, 3)}
    except Exception as exc:  # noqa: BLE001 - a benchmark row, not a verdict: record and go on
        return {"error": f"{type(exc).__name__}: {exc}"}


def pct(values: list[float], q: float) -> float | None:
    if not values:
        return None
    v = sorted(values)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))]


def summarise(exam: str, rows: list[dict], max_memory: int) -> dict:
    answers = [a for r in rows for a in r["answers"]]
    right = sum(a["outcome"] == "right" for a in answers)
    wrong = sum(a["outcome"] == "wrong" for a in answers)
    unknown = [a for a in answers if a["outcome"] == "unknown"]
    excluded = sum(a["outcome"] == "excluded" for a in answers)
    with_consensus = right + wrong + sum(a["expected"] != "?" for a in unknown)
    times = [a["seconds"] for a in answers if a["seconds"] is not None and a["outcome"] != "unknown"]
    peaks = [r.get("peak_pss_bytes", r["peak_bytes"]) for r in rows]  # physical: a forked child's shared pages once
    rss_peaks = [r["peak_bytes"] for r in rows]
    late = sum(not a["within_limit"] for a in answers)
    over = sum(p > 1.1 * (max_memory << 20) for p in peaks)
    share = (right + wrong) / with_consensus if with_consensus else None
    return {"examination": exam, "instances": len(rows), "answers": len(answers), "right": right, "wrong": wrong,
            "unknown": len(unknown), "excluded": excluded, "with_consensus": with_consensus, "answered_share": share,
            "target": TARGETS.get(exam), "median_s": pct(times, 0.5), "p90_s": pct(times, 0.9),
            "peak_mib_max": max(peaks) / 2**20 if peaks else None,
            "peak_rss_mib_max": max(rss_peaks) / 2**20 if rss_peaks else None, "late_answers": late,
            "over_memory_runs": over,
            "startup_median_s": pct([r["startup_s"] for r in rows if r.get("startup_s") is not None], 0.5),
            "errors": sum(r["status"] not in (0,) for r in rows)}


def _num(v: float | None, fmt: str) -> str:
    return "-" if v is None else fmt.format(v)


def write_md(path: Path, doc: dict) -> None:
    s = doc["settings"]
    lines = [f"# pnrd-formal mcc on the Model Checking Contest 2021 instances ({doc['date']})", "",
             f"Machine: {doc['machine']['cpu']}, {doc['machine']['cores']} cores, {doc['machine']['ram_gib']} GiB; "
             f"load average before {doc['load_before']}, after {doc['load_after']} "
             + ("(the benchmark alone on the machine)." if max(doc["load_before"][0], doc["load_after"][0]) < 2.5
                else "(shared machine: figures of a loaded run)."), "",
             f"Settings: {s['timeout']} s a property, {s['time_limit']} s a global/StateSpace run, "
             + (f"{s['formula_time_limit']} s a whole formula examination (shared by its properties), "
                if s.get("formula_time_limit") else "")
             + f"--max-memory {s['max_memory']} MiB, {s['instances']} instance(s), in fresh processes of "
             "`pnrd-formal mcc` with the contest's BK_* variables.", "",
             "| examination | instances | answered / with consensus | wrong | unknown | no consensus | median s "
             "| p90 s | start-up s | peak MiB | peak RSS MiB | late (> limit + 2 s) | over memory + 10 % | target met |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for e in doc["summary"]:
        share = e["answered_share"]
        target = e["target"]
        met = ("yes" if e["wrong"] == 0 and e["late_answers"] == 0 and e["over_memory_runs"] == 0 and
               (target is None or (share is not None and share >= target)) else "no")
        lines.append(f"| {e['examination']} | {e['instances']} | {e['right'] + e['wrong']} / {e['with_consensus']} "
                     f"({_num(share, '{:.0%}')}) | {e['wrong']} | {e['unknown']} | {e['excluded']} | "
                     f"{_num(e['median_s'], '{:.2f}')} | {_num(e['p90_s'], '{:.2f}')} | "
                     f"{_num(e['startup_median_s'], '{:.2f}')} | "
                     f"{_num(e['peak_mib_max'], '{:.0f}')} | {_num(e.get('peak_rss_mib_max'), '{:.0f}')} | "
                     f"{e['late_answers']} | {e['over_memory_runs']} | {met}"
                     + (f" (target {target:.0%})" if target else "") + " |")
    wrongs = [(r["instance"], r["examination"], a) for r in doc["runs"] for a in r["answers"] if a["outcome"] == "wrong"]
    lines += ["", f"Wrong answers: {len(wrongs)}."]
    for inst, exam, a in wrongs:
        lines.append(f"- {inst} {exam} {a['id']}: answered {a['answer']}, consensus {a['expected']}")
    red = [(k, v) for k, v in doc["reductions"].items() if v and "error" not in v]
    if red:
        lines += ["", "## Structural reductions (nothing kept visible)", "",
                  "| model | places | removed | transitions | removed | seconds |", "| --- | --- | --- | --- | --- | --- |"]
        for k, v in sorted(red):
            lines.append(f"| {k} | {v['places']} | {v['places_removed']} | {v['transitions']} | "
                         f"{v['transitions_removed']} | {v['seconds']} |")
    path.write_text("\n".join(lines) + "\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mcc", type=Path, default=ROOT.parent / "shared" / "mcc2021")
    ap.add_argument("--examinations", default=",".join(SHORT), help="names or short names, comma separated")
    ap.add_argument("--instances", default="*", help="glob patterns of instance names, comma separated")
    ap.add_argument("--timeout", type=float, default=5.0, help="seconds a property")
    ap.add_argument("--time-limit", type=float, default=None, help="seconds a global or StateSpace run")
    ap.add_argument("--max-memory", type=int, default=2048, help="MiB (BK_MEMORY_CONFINEMENT)")
    ap.add_argument("--unpack", type=Path, default=Path("/tmp/pnrd-mcc2021"))
    ap.add_argument("--no-reductions", action="store_true")
    ap.add_argument("--stem", default=None, help="result file name stem (default mcc-benchmark-DATE)")
    ap.add_argument("--rescore", type=Path, default=None, metavar="JSON",
                    help="recompute the times and summary of a recorded run, and rewrite its .md")
    args = ap.parse_args()
    if args.rescore:
        return rescore(args.rescore)
    from pnrd_formal.experiments.machine import free_stem, machine_info

    by_short = {v: k for k, v in SHORT.items()}
    exams = [by_short.get(e.strip(), e.strip()) for e in args.examinations.split(",") if e.strip()]
    bad = [e for e in exams if e not in SHORT]
    if bad:
        raise SystemExit(f"unknown examination(s): {', '.join(bad)}")
    names = sorted(p.name.removesuffix(".tgz") for p in (args.mcc / "models").glob("*.tgz"))
    pats = args.instances.split(",")
    names = [n for n in names if any(fnmatch.fnmatch(n, p) for p in pats)]
    unpack(args.mcc, args.unpack, names)
    global_limit = args.time_limit or 4 * args.timeout
    load_before = os.getloadavg()
    runs = []
    for name in names:
        folder = args.unpack / name
        for exam in exams:
            want = oracle(args.mcc, name, exam)
            if not want:
                continue
            if exam in GLOBAL or exam == "StateSpace":
                limit, per = global_limit, global_limit
                timeout = None
            else:
                per = args.timeout
                limit = args.time_limit or per * len(want) + STARTUP_S
                timeout = per
            run = run_one(folder, exam, time_limit=limit, max_memory=args.max_memory, timeout=timeout)
            answers = score(exam, run, want, per if exam not in GLOBAL and exam != "StateSpace" else limit)
            rec = {"instance": name, "examination": exam, "time_limit_s": limit, "per_answer_limit_s": per,
                   "seconds": round(run["seconds"], 3), "startup_s": run["startup_s"], "peak_bytes": run["peak_bytes"],
                   "peak_pss_bytes": run["peak_pss_bytes"],
                   "status": run["status"],
                   "stderr": run["stderr"], "load": os.getloadavg(), "answers": answers}
            runs.append(rec)
            n_ok = sum(a["outcome"] in ("right", "excluded") for a in answers)
            n_bad = sum(a["outcome"] == "wrong" for a in answers)
            print(f"{name} {SHORT[exam]}: {n_ok}/{len(answers)} answered, {n_bad} wrong, {run['seconds']:.1f} s, "
                  f"{run['peak_pss_bytes'] / 2**20:.0f} MiB ({run['peak_bytes'] / 2**20:.0f} MiB RSS)"
                  + (f", status {run['status']}: {run['stderr'][-120:]}"
                                                            if run["status"] else ""), flush=True)
    summary = [summarise(e, [r for r in runs if r["examination"] == e], args.max_memory) for e in exams
               if any(r["examination"] == e for r in runs)]
    red = {} if args.no_reductions else {n: reductions(args.unpack / n) for n in names}
    doc = {"date": dt.date.today().isoformat(), "machine": machine_info(), "load_before": load_before,
           "load_after": os.getloadavg(),
           "settings": {"timeout": args.timeout, "time_limit": global_limit, "formula_time_limit": args.time_limit,
                        "max_memory": args.max_memory,
                        "instances": len(names), "examinations": exams, "patterns": pats},
           "summary": summary, "reductions": red, "runs": runs}
    RESULTS.mkdir(parents=True, exist_ok=True)
    stem = args.stem or free_stem(RESULTS, "mcc-benchmark", doc["date"])
    (RESULTS / f"{stem}.json").write_text(json.dumps(doc, indent=1) + "\n")
    write_md(RESULTS / f"{stem}.md", doc)
    for e in summary:
        print(json.dumps({k: e[k] for k in ("examination", "right", "wrong", "unknown", "excluded", "answered_share",
                                            "median_s", "p90_s", "peak_mib_max", "late_answers")}))
    print(f"wrote {RESULTS / stem}.md and .json")


if __name__ == "__main__":
    main()
