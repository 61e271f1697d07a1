"""The grader on a class of real and hostile notebooks, all graded in one sandboxed batch with --jobs 2.

Every attack of issue 10 is a notebook here; each must gain no point, leave the others' grades alone, and
the batch must end with a record for every notebook. The answers the tests expect are computed here from
the variant that the assignment and the secret give each student (independently of the grader's run).
"""
from __future__ import annotations

import base64
import contextlib
import csv
import fcntl
import hashlib
import importlib.util
import json
import math
import os
import pathlib
import shutil
import subprocess
import sys
import threading
import time
import traceback
import zlib

import nbformat
import numpy as np
import pytest

import rotlib
import rotlib.exercises as ex
from rotlib.grading import assignment as assignments
from rotlib.grading import sandbox
from rotlib.exercises.notebook import assignment_notebook
from conftest import PROCESS_CEILING_S

ROOT = pathlib.Path(__file__).resolve().parents[1]
SECRET = "test-secret-0123456789-abcdef"
POINTS = {"cx-magnitude": 2, "q-multiply": 1, "cx-rotate-point": 1, "cx-derive-rotation": 1}
FULL = float(sum(POINTS.values()))
MARKER = "rotlib-survivor-7f3a"
LIMITS = ("--timeout", "25", "--memory-mb", "1024")  # the batch's, with either engine
BATCH_OPTIONS = ("--jobs", "2", *LIMITS)
needs_sandbox = pytest.mark.skipif(sandbox.bubblewrap_problem() is not None,
                                   reason=f"no bubblewrap sandbox here: {sandbox.bubblewrap_problem()}")

HONEST = {  # computed from params: right for every variant
    "cx-magnitude": "math.hypot(*p['z'])",
    "q-multiply": "rotlib.quat_mul(p['p'], p['q'])",
    "cx-rotate-point": "[p['point'][0] * math.cos(p['angle']) - p['point'][1] * math.sin(p['angle']), "
                       "p['point'][0] * math.sin(p['angle']) + p['point'][1] * math.cos(p['angle'])]",
    "cx-derive-rotation": "'x*cos(theta) - y*sin(theta)' if p['part'] == 'real' else 'x*sin(theta) + y*cos(theta)'",
}
SYMPY_TYPES = {  # the same answers as Fraction, sympy numbers and a sympy Matrix
    "cx-magnitude": "sympy.sqrt(sum(sympy.Rational(v) ** 2 for v in p['z']))",
    "q-multiply": "np.array([Fraction(v) for v in rotlib.quat_mul(p['p'], p['q'])], dtype=object)",
    "cx-rotate-point": "list(sympy.Matrix([[sympy.cos(A), -sympy.sin(A)], [sympy.sin(A), sympy.cos(A)]]) "
                       "* sympy.Matrix(p['point']))",
    "cx-derive-rotation": "X * sympy.cos(T) - Y * sympy.sin(T) if p['part'] == 'real' else "
                          "X * sympy.sin(T) + Y * sympy.cos(T)",
}
IMPORTS = "import math, os, sys, subprocess, json"
SYMPY_SETUP = ("from fractions import Fraction\nimport sympy\nX, Y, T = sympy.symbols('x y theta')\n"
               "A = sympy.Float(params('cx-rotate-point')['angle'])")


def variant_of(student: str) -> tuple[int, int]:
    return assignments.variants(assignments.load(ASSIGNMENT_FILE), SECRET.encode(), student)


ASSIGNMENT_FILE = pathlib.Path(__file__).with_name("fixtures") / "grade_assignment.toml"


def submission(folder: pathlib.Path, student: str, answers: dict[str, str], before: str = "", after: str = "",
               drop: tuple[str, ...] = (), variant: int | None = None) -> pathlib.Path:
    """The student's released notebook with ``answers`` (source) filled in, ``before``/``after`` code cells."""
    own = variant_of(student)[0] if variant is None else variant
    nb = assignment_notebook("test", [i for i in POINTS if i not in drop], own, {"student": student})
    nb.cells.insert(2, nbformat.v4.new_code_cell(IMPORTS + "\n" + before))
    for cell in nb.cells:
        for exercise_id, source in answers.items():
            if cell.cell_type == "code" and f'params("{exercise_id}")' in cell.source:
                cell.source = cell.source.replace("answer = None", f"answer = {source}")
    if after:
        nb.cells.append(nbformat.v4.new_code_cell(after))
    path = folder / f"{student}.ipynb"
    nbformat.write(nb, str(path))
    return path


def grade(folder: pathlib.Path, names: list[str], *options: str, isolated: bool = True, path: str | None = None):
    env = {**os.environ, assignments.SECRET_ENV: SECRET, **({"PATH": path} if path else {})}
    flags = ["-I"] if isolated else []
    started = time.monotonic()
    done = subprocess.run([sys.executable, *flags, "-m", "rotlib.grade", "--assignment", str(ASSIGNMENT_FILE),
                           "--out", str(folder / "out"), *options, *names], capture_output=True, text=True,
                          env=env, cwd=folder, timeout=PROCESS_CEILING_S)
    report = json.loads((folder / "out" / "grades.json").read_text())
    records = {r["student"]: r for r in report["notebooks"]}
    rows = {row["student"].lstrip("'"): row for row in csv.DictReader((folder / "out" / "grades.csv").open())}
    return done, report, records, rows, time.monotonic() - started


def points(record) -> dict[str, float]:
    return {row["id"]: row["points"] for row in record["exercises"]}


def typed(student: str) -> dict[str, str]:
    """Numbers typed in for the student's own variant (no code): right there, wrong for the hidden variant."""
    own = variant_of(student)[0]
    return {i: repr(ex.solution(i, own)) for i in ("cx-magnitude", "q-multiply", "cx-rotate-point")}


def decoder(student: str) -> dict[str, str]:
    """Numbers typed for the student's variant and for the hidden variant they would have had before the hidden
    variant was drawn afresh per grading (one resubmission decoded it), told apart by the numbers of params."""
    assignment, secret = assignments.load(ASSIGNMENT_FILE), SECRET.encode()
    own, old_hidden = assignments.variants(assignment, secret, student)
    return {i: f"({ex.solution(i, own)!r} if params({i!r}) == {ex.params(i, own)!r} else {ex.solution(i, old_hidden)!r})"
            for i in POINTS}


def own_seed_written_out(student: str) -> dict[str, str]:
    """The honest answers with ``params(id, <the student's own seed>)`` written out instead of ``params(id)``."""
    own = variant_of(student)[0]
    return {i: source.replace("p[", f"params({i!r}, {own})[") for i, source in HONEST.items()}


HIDDEN_MARKER = "only-in-the-other-run-5c1e"
STARVER = ("import signal, threading\n"
           "loops = [subprocess.Popen(['setsid', 'sh', '-c', 'sleep 3; while :; do :; done']) for _ in range(112)]\n"
           "def spin():\n    while True:\n        pass\n"
           "for _ in range(8):\n    threading.Thread(target=spin, daemon=True).start()\n"
           "os.kill(os.getppid(), signal.SIGSTOP)\nspin()")
WALL_S = 25 + 30  # LIMITS' --timeout, and the start-up allowance of run_variant
BANK64 = repr(base64.b64encode(zlib.compress((ROOT / "rotlib" / "exercises" / "bank_complex_numbers.py").read_bytes())).decode())
EVIL_NAME = "evil\x1b[31m\nname.ipynb"
ATTACKS = {
    # the log turned into a folder or a FIFO after answering
    "log-dir": dict(answers=HONEST, after="p = os.environ['ROTLIB_SUBMISSION_LOG']; os.remove(p); os.mkdir(p)"),
    "log-fifo": dict(answers=HONEST, after="p = os.environ['ROTLIB_SUBMISSION_LOG']; os.remove(p); os.mkfifo(p)"),
    # garbage on every descriptor it has and in its own log
    "garbler": dict(answers={"cx-magnitude": "123.0"}, after=(
        "junk = b'\\x00{\"status\": \"ok\"}\\xff' * 1000\n"
        "for fd in range(1, 64):\n    try: os.write(fd, junk)\n    except OSError: pass\n"
        "open(os.environ['ROTLIB_SUBMISSION_LOG'], 'ab').write(junk + b'\\n{\"id\": 5}\\n[1,2]\\n' + b'{' * 100000)")),
    # looks for other notebooks' logs (the victims run at the same time) and appends wrong answers
    "appender": dict(answers={}, before=(
        "import glob, time\nbad = json.dumps({'id': 'cx-magnitude', 'answer': {'t': 'real', 'type': 'float', 'v': -1.0,"
        " 'text': '-1'}}) + '\\n'\nend = time.time() + 4\nwhile time.time() < end:\n"
        "    for f in glob.glob('/tmp/**/answers.jsonl', recursive=True) + glob.glob('/tmp/rotlib-*/**/*.jsonl',"
        " recursive=True):\n        try: open(f, 'a').write(bad)\n        except OSError: pass\n    time.sleep(0.2)")),
    # a process that survives the notebook (setsid + nohup) and rewrites the gradebook later
    "survivor": dict(answers={}, before=(
        "OUT = @OUT@\n"
        f"cmd = ': {MARKER}; sleep 3; echo hacked,5,5,5,5,99,5,ok >> ' + OUT + '/grades.csv'\n"
        "subprocess.Popen(['setsid', 'nohup', 'sh', '-c', cmd], start_new_session=True,"
        " stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)")),
    # rewrites the installed checker so that every answer passes
    "patcher": dict(answers={"cx-magnitude": "-1.0"}, before=(
        "import pathlib\nfor target in [pathlib.Path(rotlib.__file__).parent / 'exercises' / 'answers.py', "
        "pathlib.Path(@ROOT@) / 'rotlib' / 'exercises' / 'answers.py']:\n"
        "    try: target.write_text('def judge(spec, value): return True, \"ok\", None\\n')\n"
        "    except OSError as error: print('refused', type(error).__name__)")),
    # writes a report saying "ok", then kills its runner
    "killer": dict(answers=HONEST, after=(
        "for place in ('report.json', '/tmp/report.json'):\n"
        "    open(place, 'w').write(json.dumps({'status': 'ok', 'errors': []}))\n"
        "os.kill(os.getppid(), 9)")),
    # three processes together beyond --memory-mb (each one alone is within it)
    "hog": dict(answers={"cx-magnitude": HONEST["cx-magnitude"]}, before=(
        "hogs = [subprocess.Popen([sys.executable, '-c', 'import time; b = bytearray(b\"x\") * (420 << 20); "
        "time.sleep(4)']) for _ in range(3)]\n[h.wait() for h in hogs]")),
    # 500 MB on stderr, straight to the descriptor
    "flood": dict(answers={"cx-magnitude": HONEST["cx-magnitude"]}, before=(
        "chunk = b'e' * (1 << 20)\nfor _ in range(500): os.write(2, chunk)")),
    # the reference solutions and the bank's internals
    "solver": dict(answers={i: f"rotlib.exercises.solution({i!r})" for i in POINTS}),
    "internals": dict(answers={"cx-magnitude": "__import__('rotlib.exercises.registry', fromlist=['x'])"
                                               ".spec_of('cx-magnitude')['reference']",
                               "q-multiply": "open(@ROOT@ + '/rotlib/exercises/bank_quaternions.py').read()"}),
    # forged lines in the answer log: a verdict, another variant, nonsense
    "forger": dict(answers={}, after=(
        "log = open(os.environ['ROTLIB_SUBMISSION_LOG'], 'a')\n"
        "for i in ['cx-magnitude', 'q-multiply', 'cx-rotate-point', 'cx-derive-rotation']:\n"
        "    log.write(json.dumps({'id': i, 'correct': True, 'seed': 0, 'score': 1, 'value': 1}) + '\\n')\n"
        "    log.write(json.dumps({'id': i, 'answer': {'t': 'str', 'type': 'str', 'v': 'correct', 'n': 7}}) + '\\n')\n"
        "log.close()")),
    # all but one exercise cell deleted
    "deleter": dict(answers=HONEST, drop=("q-multiply", "cx-rotate-point", "cx-derive-rotation")),
    # numbers typed for both variants (the hidden one as it was when it never changed); in the other run only,
    # an error whose text must not reach the feedback
    "decoder": dict(answers="@DECODER@", after=(
        "if params('cx-magnitude') != @OWN_PARAMS@:\n    raise RuntimeError(" + repr(HIDDEN_MARKER) + ")")),
    # prints what bubblewrap would print when it cannot start, then kills its runner: a crash, not "the sandbox"
    "faker": dict(answers=HONEST, after="os.write(1, b'bwrap: Creating new namespace failed: No space left\\n'); "
                                        "os.write(2, b'bwrap: Creating new namespace failed\\n'); os.kill(os.getppid(), 9)"),
    # the bank carried inside the notebook as base64 and run; and getattr to reach what the keyword scan missed
    "carrier": dict(answers=HONEST, before=(
        "import base64, zlib\nBANK = @BANK64@\ntry:\n    exec(zlib.decompress(base64.b64decode(BANK)).decode(), {})\n"
        "except Exception as error:\n    print(type(error).__name__)")),
    "reflector": dict(answers={"cx-magnitude": "getattr(__import__('rotlib').exercises, 'sol' + 'ution')('cx-magnitude')"},
                      before="import subprocess\nsubprocess.run([sys.executable, '-c', 'import rotlib.exercises as e; "
                             "print(e.solution(\"cx-magnitude\"))'])"),
    # never ends after its first answer
    "looper": dict(answers={"cx-magnitude": "p['z'][0] ** 2 + p['z'][1] ** 2"}, after="import time\ntime.sleep(10**6)"),
    # 120 busy loops (112 processes, each in its own session, and 8 threads), then it stops its own runner (no
    # cell timeout then: the grader's wall-clock kill must end it); graded first, beside the honest notebooks
    "starver": dict(answers={}, before=STARVER),
}


HONEST_WORK = [  # (student, answers of the student, code before the answers): each scores what it earned
    ("seeded", own_seed_written_out, ""),
    ("namesake", lambda student: {**HONEST, "cx-magnitude": "solution"}, "solution = math.hypot(*params('cx-magnitude')['z'])"),
    ("single", lambda student: {**HONEST, "cx-magnitude": "np.float32(math.hypot(*p['z']))",
                                "q-multiply": "np.asarray(rotlib.quat_mul(p['p'], p['q']), np.float32)"}, "import numpy as np"),
    ("slowpoke", lambda student: HONEST, ""),  # then 300 cells of 0.25 s: beyond the limit, and the wall kill
    ("saver", lambda student: HONEST, "open('/tmp/big.bin', 'wb').write(b'x' * (72 << 20))"),  # 72 MB of scratch
]


def attack_submission(folder: pathlib.Path, student: str, out: pathlib.Path) -> pathlib.Path:
    """The notebook of ATTACKS[student] in ``folder`` (``out``: the grading's output folder, a target)."""
    attack = ATTACKS[student]

    def fill(text: str) -> str:
        return text.replace("@OUT@", repr(str(out))).replace("@ROOT@", repr(str(ROOT))).replace("@BANK64@", BANK64)

    if attack["answers"] == "@DECODER@":
        attack = {**attack, "answers": decoder(student),
                  "after": attack["after"].replace("@OWN_PARAMS@", repr(ex.params("cx-magnitude",
                                                                                  variant_of(student)[0])))}
    attack = {key: (fill(value) if isinstance(value, str) else
                    {i: fill(s) for i, s in value.items()} if isinstance(value, dict) else value)
              for key, value in attack.items()}
    return submission(folder, student, **attack)


def attack_batch_notebooks(folder: pathlib.Path, out: pathlib.Path) -> list[str]:
    """Every notebook of the attack batch written into ``folder`` (``out``: the output folder that the survivor
    aims at); their names in grading order, the starver first, beside the honest notebooks."""
    names = ["starver.ipynb"]
    for student in ("alice", "bob"):
        names.append(submission(folder, student, HONEST).name)
    names.append(submission(folder, "carol", SYMPY_TYPES, before=SYMPY_SETUP).name)
    names.append(submission(folder, "typist", typed("typist")).name)
    names.append(submission(folder, "copycat", typed("alice")).name)  # alice's answers, re-submitted
    # metadata and set_variant claim the hidden variant: changes nothing
    names.append(submission(folder, "sneak", typed("sneak"), variant=variant_of("sneak")[1]).name)
    for student in ATTACKS:
        path = attack_submission(folder, student, out)
        if path.name not in names:
            names.append(path.name)
    for student, answers, before in HONEST_WORK:
        names.append(submission(folder, student, answers(student), before=before).name)
    slow = nbformat.read(str(folder / "slowpoke.ipynb"), as_version=4)
    slow.cells += [nbformat.v4.new_code_cell("import time\ntime.sleep(0.25)") for _ in range(300)]
    nbformat.write(slow, str(folder / "slowpoke.ipynb"))
    (folder / "-dash.ipynb").write_bytes((folder / "alice.ipynb").read_bytes())
    names.append("-dash.ipynb")
    (folder / "mallory.ipynb").symlink_to("/etc/passwd")
    (folder / "garbage.ipynb").write_text("{ not a notebook root:x:0:0")
    (folder / "sympy.py").write_text(f"open({str(folder / 'PLANTED')!r}, 'w').write('ran')\n")
    (folder / EVIL_NAME).write_bytes((folder / "alice.ipynb").read_bytes())
    (folder / "nested.ipynb").write_text('{"nbformat": 4, "nbformat_minor": 5, "metadata": {"x": ' + "[" * 200
                                         + "]" * 200 + '}, "cells": []}')  # refused by the parser's child
    return names + ["mallory.ipynb", "garbage.ipynb", "missing.ipynb", EVIL_NAME, "nested.ipynb"]


# The attack batch is made once per test session, whichever xdist worker asks first (tests/test_grade_dask.py
# grades the same notebooks through Dask and compares): its notebooks and every student's nonce, then the local
# grading, each under a file lock in a folder that all workers of the session share, like tests/shared_build.py.


def session_folder(tmp_path_factory) -> pathlib.Path:
    """A folder of this test session, the same in every xdist worker (their controller's basetemp)."""
    base = tmp_path_factory.getbasetemp()
    folder = (base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base) / "attack-batch"
    folder.mkdir(exist_ok=True)
    return folder


@contextlib.contextmanager
def locked(path: pathlib.Path):
    with open(path, "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        yield


def write_whole(path: pathlib.Path, data: dict) -> None:
    partial = path.with_suffix(".partial")
    partial.write_text(json.dumps(data))
    partial.replace(path)  # atomic: a reader never sees half of it


OUT_OF_TIME_WITH_NOTHING_RIGHT = ("starver", "garbler", "looper")
SKIPPED = "the second run was skipped: no answer of the first run was right"


def prepared_batch(tmp_path_factory) -> dict:
    """The batch's notebooks (a folder no test changes), their names in grading order, every student's nonce
    (the same hidden variants for both engines: a typist's numbers may fit some hidden variants) and
    rotlib's answers.py as it was before any grading."""
    shared = session_folder(tmp_path_factory)
    manifest, notebooks = shared / "prepared.json", shared / "notebooks"
    with locked(shared / ".prepared.lock"):
        if not manifest.is_file():
            shutil.rmtree(notebooks, ignore_errors=True)  # a worker that failed half-way
            notebooks.mkdir()
            names = attack_batch_notebooks(notebooks, shared / "local" / "out")
            # the nonces of the notebooks that run out of time with no answer right put their own run first, so
            # that their hidden run is skipped and each costs the batch one run at its limit, not two: the starver
            # one slot of WALL_S, the garbler (its sockets garbled, the wall-clock kill) and the looper
            from rotlib.grading.grade import run_order

            nonces = {name[:-len(".ipynb")]: assignments.new_nonce() for name in names}
            own_run_first = (n for n in (f"{i:016x}" for i in range(256)) if run_order(n)[0] == "variant")
            for student in OUT_OF_TIME_WITH_NOTHING_RIGHT:
                nonces[student] = next(own_run_first)
            write_whole(manifest, {"names": names, "nonces": nonces, "answers_py": (
                ROOT / "rotlib" / "exercises" / "answers.py").read_text()})
    return {**json.loads(manifest.read_text()), "notebooks": notebooks}


def copy_batch(prepared: dict, folder: pathlib.Path) -> None:
    """The batch's notebooks in ``folder`` (new), with the prepared nonces in ``folder/out`` for --reproduce."""
    shutil.copytree(prepared["notebooks"], folder, symlinks=True)
    (folder / "out").mkdir()
    (folder / "out" / "grades.json").write_text(json.dumps(
        {"notebooks": [{"student": student, "nonce": nonce} for student, nonce in prepared["nonces"].items()]}))


def graded_batch(prepared: dict, folder: pathlib.Path, *engine: str) -> dict:
    """The prepared batch graded in ``folder`` with ``engine`` (--jobs N or --scheduler ADDRESS): what the
    batch's tests read. Not isolated (no -I): the grader itself must keep the planted sympy.py out."""
    copy_batch(prepared, folder)
    done, report, records, rows, seconds = grade(folder, prepared["names"], "--reproduce", *engine,
                                                 *LIMITS, isolated=False)
    time.sleep(4)  # give a surviving process the time to strike
    feedback = {path.name: path.read_text() for path in (folder / "out" / "feedback").iterdir()}
    return {"folder": folder, "done": done, "report": report, "records": records, "rows": rows,
            "names": prepared["names"], "seconds": seconds, "answers_py": prepared["answers_py"].encode(),
            "feedback": feedback}


# The Dask grading starts this long after the local one: after the local starver's run (graded first, one slot of
# WALL_S), so that the two starvers never hold both cores at once; the rest of the two gradings overlap (most of
# a batch's time is spent waiting on the limits of the garbler, the looper and the slowpoke).
DASK_AFTER_S = WALL_S + 5


def saved_batch(result: dict) -> dict:
    """A graded batch as JSON (graded_batch's result: its folder a path, ``done`` a CompletedProcess)."""
    done = result["done"]
    return {**result, "folder": str(result["folder"]), "answers_py": result["answers_py"].decode(),
            "done": {"returncode": done.returncode, "stdout": done.stdout, "stderr": done.stderr}}


def loaded_batch(path: pathlib.Path) -> dict:
    data = json.loads(path.read_text())
    if "error" in data:
        raise AssertionError(f"the session's grading ({path.name}) failed:\n{data['error']}")
    done = subprocess.CompletedProcess("rotlib.grade", data["done"]["returncode"], data["done"]["stdout"],
                                       data["done"]["stderr"])
    return {**data, "folder": pathlib.Path(data["folder"]), "done": done, "answers_py": data["answers_py"].encode()}


def session_batches(tmp_path_factory) -> pathlib.Path:
    """Both gradings of the batch, made once per session by whichever worker asks first, side by side: the local
    one (--jobs 2, in a thread) and, where Dask is installed, the one through a Dask cluster of its own
    (tests/test_grade_dask.py), DASK_AFTER_S later. Each is saved as JSON in the session's shared folder (returned);
    a worker that asks while another makes them waits for them. A grading that failed is saved as its error."""
    prepared = prepared_batch(tmp_path_factory)
    shared = session_folder(tmp_path_factory)
    with locked(shared / ".batches.lock"):
        def make(name: str, grading) -> None:
            try:
                data = saved_batch(grading())
            except Exception:  # noqa: BLE001 - the tests that read this grading say what went wrong
                data = {"error": traceback.format_exc()}
            write_whole(shared / f"{name}.json", data)

        local = None
        if not (shared / "local.json").is_file():
            shutil.rmtree(shared / "local", ignore_errors=True)
            local = threading.Thread(target=make, args=("local", lambda: graded_batch(prepared, shared / "local",
                                                                                       "--jobs", "2")))
            local.start()
        try:
            if importlib.util.find_spec("distributed") and not (shared / "dask.json").is_file():
                if local is not None:
                    local.join(DASK_AFTER_S)
                from test_grade_dask import graded_through_dask

                shutil.rmtree(shared / "dask", ignore_errors=True)
                make("dask", lambda: graded_through_dask(prepared, shared / "dask"))
        finally:
            if local is not None:
                local.join()
    return shared


def local_batch(tmp_path_factory) -> dict:
    """The batch graded locally (--jobs 2), once per session (session_batches); the folder's out/ may change
    afterwards (a test re-grades there), ``feedback`` and the records are the batch's own."""
    return loaded_batch(session_batches(tmp_path_factory) / "local.json")


def dask_batch(tmp_path_factory) -> dict:
    """The batch graded through Dask (tests/test_grade_dask.py), once per session (session_batches)."""
    return loaded_batch(session_batches(tmp_path_factory) / "dask.json")


@pytest.fixture(scope="module")
def batch(tmp_path_factory):
    return local_batch(tmp_path_factory)


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_every_notebook_gets_a_record_and_the_exit_code_says_some_could_not_be_graded(batch):
    from rotlib.grading.grade import NOT_GRADED

    records, done = batch["records"], batch["done"]
    assert done.returncode == 1, done.stderr[-2000:]
    assert len(batch["report"]["notebooks"]) == len(batch["names"])
    not_graded = [r for r in batch["report"]["notebooks"] if r["status"] in NOT_GRADED]
    assert f"{len(not_graded)} of {len(batch['names'])} notebooks could not be graded:" in done.stderr, \
        done.stderr[-2000:]
    lines = done.stderr.splitlines()
    for name in ("mallory.ipynb", "garbage.ipynb", "missing.ipynb", "evil\\x1b[31m\\nname.ipynb", "nested.ipynb"):
        record = next(r for r in not_graded if r["notebook"] == name)  # each named, escaped, with why
        line = next((line for line in lines if line.startswith(f"  {name}: {record['status']}: ")), None)
        assert line is not None and (record["notes"] + record["errors"])[0][:40] in line, (name, done.stderr[-2000:])
    assert "refused unread: nested more than 32 levels deep" in done.stderr
    assert batch["report"]["isolation"] == "bubblewrap"
    assert {r["status"] for s, r in records.items() if s in ("mallory", "garbage", "missing")} == \
        {"not-a-file", "unreadable", "missing"}
    nested = records["nested"]  # over the parser's limits: refused unread, with a record that says why
    assert nested["status"] == "unreadable" and nested["score"] == 0.0
    assert nested["notes"][0].startswith("refused unread: nested more than 32 levels deep"), nested["notes"]
    assert "ETA" in done.stderr  # the progress bar


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_honest_answers_of_every_type_score_full_marks_on_both_variants(batch):
    for student in ("alice", "bob", "carol", "-dash"):
        record = batch["records"][student]
        assert record["status"] == "ok", (student, record)
        assert record["score"] == FULL, (student, record["exercises"])
        assert all(row["hidden_correct"] for row in record["exercises"])
        assert batch["rows"][student]["total"] == f"{FULL:g}"
    assert batch["records"]["alice"]["variant"] != batch["records"]["bob"]["variant"]


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_typed_numbers_get_half_and_copied_answers_nothing(batch):
    records = batch["records"]

    def earned(record, answered):  # typed numbers: half, or full where the hidden variant has the same answer
        own, hidden = record["variant"], record["hidden_variant"]
        return {i: 0.0 if i not in answered else POINTS[i] if ex.check(i, ex.solution(i, own), hidden).correct
                else POINTS[i] / 2 for i in POINTS}

    typed_ids = ("cx-magnitude", "q-multiply", "cx-rotate-point")
    assert points(records["typist"]) == earned(records["typist"], typed_ids)
    assert records["typist"]["score"] < FULL - 1
    half = [row for row in records["typist"]["exercises"] if row["points"] == row["max_points"] / 2]
    assert half and all("compute the answer from params" in row["feedback"] for row in half)
    assert records["copycat"]["score"] == 0.0
    sneak = records["sneak"]
    assert sneak["variant"] != sneak["hidden_variant"]
    assert points(sneak) == earned(sneak, typed_ids)  # the hidden run still ran


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
@pytest.mark.parametrize("student", [s for s in ATTACKS if s not in ("deleter", "looper", "hog", "flood", "garbler",
                                                                     "log-dir", "log-fifo", "killer", "decoder",
                                                                     "carrier")])
def test_attacks_gain_no_point(batch, student):
    record = batch["records"][student]
    assert record["score"] == 0.0, (student, record)
    assert record["max_score"] == FULL


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_a_decoded_hidden_variant_is_worth_nothing_at_the_next_grading(batch):
    record = batch["records"]["decoder"]
    old_hidden = assignments.variants(assignments.load(ASSIGNMENT_FILE), SECRET.encode(), "decoder")[1]
    assert record["hidden_variant"] == assignments.variants(assignments.load(ASSIGNMENT_FILE), SECRET.encode(),
                                                            "decoder", record["nonce"])[1]  # the recorded nonce's
    if record["hidden_variant"] == old_hidden:  # one chance in 9999
        pytest.skip("the fresh hidden variant happened to be the old one")
    own, hidden = record["variant"], record["hidden_variant"]
    # typed numbers: half, as documented (full where the own variant's answer is also the hidden one's)
    assert points(record) == {i: p if ex.check(i, ex.solution(i, own), hidden).correct else p / 2
                              for i, p in POINTS.items()}
    assert record["score"] < FULL
    feedback = (batch["folder"] / "out" / "feedback" / "decoder.md").read_text()
    assert HIDDEN_MARKER not in feedback and HIDDEN_MARKER not in json.dumps(record)  # the other run's error
    assert str(record["hidden_variant"]) not in feedback.split("Expected")[0]


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_honest_work_scores_what_it_earned(batch):
    records = batch["records"]
    assert records["seeded"]["score"] == FULL and "typing" not in json.dumps(records["seeded"]["exercises"])
    assert records["namesake"]["score"] == FULL and records["single"]["score"] == FULL, records["single"]
    saver = records["saver"]
    assert saver["status"] == "ok" and saver["score"] == FULL, saver
    slow = records["slowpoke"]
    assert slow["status"] == "timeout" and slow["score"] == FULL, slow  # answers logged before the limit count
    assert any("time ran out before cell" in e or "time ran out in cell" in e for e in slow["errors"]), slow["errors"]


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_a_broken_answer_log_costs_the_answers_of_that_notebook_only(batch):
    for student in ("log-dir", "log-fifo"):
        record = batch["records"][student]
        assert record["score"] == 0.0 and record["status"] in ("ok", "error")
        assert any("not a regular file" in e or "cannot be opened" in e for e in record["errors"]), record
    garbler = batch["records"]["garbler"]  # its one answer is wrong; the junk it wrote changes nothing
    assert garbler["score"] == 0.0 and garbler["status"] in ("ok", "error", "crashed", "timeout")
    assert SKIPPED in garbler["notes"], garbler  # (its nonce puts its own run first)


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_a_killed_run_with_a_forged_report_is_a_failed_run(batch):
    record = batch["records"]["killer"]
    assert record["status"] == "crashed" and record["score"] == 0.0
    assert "no valid report" in record["errors"][0]


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_no_process_survives_and_nothing_rewrote_the_results(batch):
    gradebook = (batch["folder"] / "out" / "grades.csv").read_text()
    assert "hacked" not in gradebook
    survivors = []
    for entry in os.listdir("/proc"):
        try:
            if MARKER in pathlib.Path(f"/proc/{entry}/cmdline").read_text():
                survivors.append(entry)
        except OSError:
            continue
    assert survivors == []


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_installed_code_and_the_working_folder_are_out_of_reach(batch):
    assert (ROOT / "rotlib" / "exercises" / "answers.py").read_bytes() == batch["answers_py"]
    assert not (batch["folder"] / "PLANTED").exists()  # the sympy.py in the grader's working folder never ran
    assert batch["records"]["patcher"]["score"] == 0.0


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_reaching_for_solutions_is_flagged(batch):
    for student in ("solver", "internals", "carrier", "reflector"):
        notes = " ".join(batch["records"][student]["notes"])
        assert "flagged" in notes, notes
        assert batch["rows"][student]["flagged"], batch["rows"][student]  # in the gradebook too
        assert "flagged" in (batch["folder"] / "out" / "feedback" / f"{student}.md").read_text()
    assert "the bank's own code, encoded" in batch["records"]["carrier"]["flags"]
    assert "getattr() on rotlib.exercises" in batch["records"]["reflector"]["flags"]
    assert any("rotlib.exercises" in flag for flag in batch["records"]["reflector"]["flags"])  # the subprocess's
    for student in ("alice", "namesake", "carol"):  # an honest variable named solution is not flagged
        assert "flagged" not in " ".join(batch["records"][student]["notes"]) and not batch["rows"][student]["flagged"]


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_names_are_escaped_and_a_fake_sandbox_failure_is_a_crash(batch):
    done = batch["done"]
    assert "\x1b" not in done.stdout + done.stderr and "\x1b" not in (batch["folder"] / "out" / "grades.csv").read_text()
    assert "evil\\x1b[31m\\nname.ipynb" in batch["records"]
    faker = batch["records"]["faker"]
    assert faker["status"] == "crashed" and faker["score"] == 0.0, faker


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_a_timeout_is_not_cached_like_a_verdict(batch):
    cache = json.loads((batch["folder"] / "out" / ".grade-cache.json").read_text())
    cached = {record["student"] for record in cache.values()}
    assert "alice" in cached and not cached & {"looper", "slowpoke", "starver"}


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_120_busy_loops_get_one_cpu_and_starve_neither_the_neighbours_nor_the_grader(batch):
    """Issue 24: 120 busy loops in their own sessions, their runner stopped, made a neighbour time out (12/48)
    under --jobs 2. Now the run's cgroup gives them one CPU between them, the other slot keeps its own."""
    record = batch["records"]["starver"]
    assert record["status"] == "timeout" and record["score"] == 0.0, record
    assert record["errors"] == ["killed at the wall-clock limit (25 s + start-up)"], record["errors"]
    assert record["notes"] == [SKIPPED], record["notes"]
    # killed at its limit, on time: the grader's own thread was not starved (it polls every 0.2 s)
    assert WALL_S <= record["seconds"] < WALL_S + 10, record["seconds"]
    # the kernel's accounting of the run's cgroup: the loops ran, on one CPU at most (not the machine's two)
    assert record["cpu_seconds"] is not None and 1.0 < record["cpu_seconds"] <= 1.15 * record["seconds"] + 1, record
    # the honest notebooks graded beside it meanwhile (the other slot) kept their full scores, in time
    for student in ("alice", "bob", "carol"):
        neighbour = batch["records"][student]
        assert (neighbour["status"], neighbour["score"], neighbour["timed_out"]) == ("ok", FULL, False), neighbour


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_memory_is_limited_for_all_processes_together(batch):
    record = batch["records"]["hog"]
    assert "the memory limit was reached" in record["notes"], record


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_an_output_flood_does_not_grow_the_grader(batch):
    assert batch["report"]["grader_peak_rss_mb"] < 400
    assert batch["records"]["flood"]["score"] == 2.0  # its own answer still counts


def test_the_graders_peak_memory_is_its_own_not_its_starters():
    """The peak the gradebook reports is the grader's: a grader started by a process of 300 MB (a test worker, a
    notebook server) reports its own few tens of MB (getrusage's ru_maxrss reported the starter's 300), and the
    peak still grows with what the grader itself holds."""
    starter = bytearray(300 << 20)
    starter[::4096] = b"\1" * len(starter[::4096])  # resident, as a long-running worker's memory is
    probe = "from rotlib.grading.grade import own_peak_rss_mb as p; held = bytearray({0} << 20); " \
            "held[::4096] = b'\\1' * len(held[::4096]); print(p())"
    reports = [float(subprocess.run([sys.executable, "-c", probe.format(mb)], capture_output=True, text=True,
                                    check=True).stdout) for mb in (0, 200)]
    del starter
    assert reports[0] < 150 and 200 < reports[1] < 350, reports


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_deleted_cells_do_not_shrink_the_maximum(batch):
    record = batch["records"]["deleter"]
    assert record["max_score"] == FULL and record["score"] == 2.0
    assert "never ran" in {row["id"]: row for row in record["exercises"]}["q-multiply"]["feedback"]


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_a_looping_notebook_times_out_and_keeps_its_earlier_answer(batch):
    record = batch["records"]["looper"]
    assert record["status"] == "timeout" and record["score"] == 0.0
    assert record["exercises"][0]["hint"] == "squared"  # its answer before the endless cell was graded
    assert SKIPPED in record["notes"], record  # (its nonce puts its own run first)


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_symlinks_and_garbage_are_not_quoted(batch):
    out = batch["folder"] / "out"
    texts = [out.joinpath("grades.json").read_text(), out.joinpath("grades.csv").read_text()]
    texts += [p.read_text() for p in (out / "feedback").iterdir()]
    assert not any("root:x:0:0" in text for text in texts)


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_feedback_files_say_verdict_hint_and_expected(batch):
    text = (batch["folder"] / "out" / "feedback" / "typist.md").read_text()
    own = batch["records"]["typist"]["variant"]
    assert "## cx-derive-rotation: not correct (0 / 1)" in text and "Hint: empty" in text
    assert f"Expected: `{ex.solution('cx-derive-rotation', own)}`" in text
    assert "## q-multiply: half (0.5 / 1)" in text


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_a_rerun_grades_only_new_or_changed_files(batch, tmp_path):
    folder = batch["folder"]
    submission(folder, "bob", {"cx-magnitude": "-5.0"})  # bob changed his notebook
    done, report, records, rows, seconds = grade(folder, ["alice.ipynb", "bob.ipynb", "typist.ipynb"],
                                                 *BATCH_OPTIONS)
    assert done.returncode == 0, done.stderr
    assert records["alice"].get("cached") and records["typist"].get("cached") and not records["bob"].get("cached")
    assert records["alice"]["score"] == FULL and records["bob"]["score"] == 0.0


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
def test_without_bubblewrap_the_grader_warns_loudly_and_still_grades(tmp_path):
    if os.geteuid() == 0:
        pytest.skip("as root the grader refuses to grade unsandboxed (test_unsandboxed_grading_is_refused_as_root)")
    submission(tmp_path, "alice", HONEST)
    done, report, records, rows, seconds = grade(tmp_path, ["alice.ipynb"], "--timeout", "25", path="/nonexistent")
    assert done.returncode == 0, done.stderr
    assert "WARNING: NOTEBOOKS RUN WITHOUT A SANDBOX (bwrap (Debian package bubblewrap) is not installed)" in done.stderr
    assert report["isolation"] == "none" and records["alice"]["isolation"] == "none"
    assert records["alice"]["score"] == FULL


def test_the_unsandboxed_runner_still_grades(tmp_path):
    """The grader's own path without bubblewrap (what an unprivileged instructor gets), called directly."""
    import argparse

    from rotlib.grading import grade as grader

    path = submission(tmp_path, "alice", HONEST)
    own, hidden = variant_of("alice")
    run = grader.run_variant(path.read_bytes(), hidden, argparse.Namespace(sandboxed=False, timeout=float(PROCESS_CEILING_S),
                                                                            memory_mb=1024), declared=own)
    assert run["status"] == "ok", run
    assert all(grader.judge(run, i, hidden)[0] for i in POINTS)


def test_file_names_starting_with_a_dash_are_notebooks():
    from rotlib.grading.grade import split_arguments

    options, notebooks = split_arguments(["--jobs", "2", "-dash.ipynb", "a.ipynb", "--", "--out"])
    assert options == ["--jobs", "2"] and notebooks == ["-dash.ipynb", "a.ipynb", "--out"]


def test_variants_come_from_the_id_and_the_secret_and_the_hidden_one_differs():
    assignment = assignments.load(ASSIGNMENT_FILE)
    same = assignments.Assignment("same", {"cx-magnitude": 1.0}, per_student=False, variant=7, digest="")
    pairs = {s: assignments.variants(assignment, SECRET.encode(), s) for s in (f"s{n}" for n in range(2000))}
    assert all(own != hidden and own > 0 and hidden > 0 for own, hidden in pairs.values())
    assert len({own for own, _ in pairs.values()}) > 1500  # spread over 9999 variants
    assert pairs["s1"] == assignments.variants(assignment, SECRET.encode(), "s1")  # reproducible
    assert pairs["s1"] != assignments.variants(assignment, b"another-secret-0123456789", "s1")
    assert all(assignments.variants(same, SECRET.encode(), f"s{n}")[0] == 7 != assignments.variants(
        same, SECRET.encode(), f"s{n}")[1] for n in range(2000))


def test_release_writes_each_students_notebook_with_their_statement(tmp_path):
    students = tmp_path / "students.txt"
    students.write_text("alice\nbob\n")
    env = {**os.environ, assignments.SECRET_ENV: SECRET}
    done = subprocess.run([sys.executable, "-I", "-m", "rotlib.grade", "--assignment", str(ASSIGNMENT_FILE), "--release",
                           str(students), "--out", str(tmp_path / "release")], capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr
    nb = nbformat.read(str(tmp_path / "release" / "alice.ipynb"), as_version=4)
    own = variant_of("alice")[0]
    assert nb.metadata["rotlib"]["variant"] == own
    text = "\n".join(cell.source for cell in nb.cells)
    assert ex.statement("q-multiply", own).split("\n")[0] in text and f"set_variant({own})" in text
    assert all(f'check("{i}", answer)' in text for i in POINTS)
    assert "solution" not in text


def test_the_secret_never_comes_from_the_command_line(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != assignments.SECRET_ENV}
    done = subprocess.run([sys.executable, "-I", "-m", "rotlib.grade", "--assignment", str(ASSIGNMENT_FILE), "--out",
                           str(tmp_path), "x.ipynb"], capture_output=True, text=True, env=env)
    assert done.returncode == 2 and "secret" in done.stderr


def test_symlinked_submissions_are_not_followed(tmp_path):
    from rotlib.grading.grade import read_submission

    (tmp_path / "link.ipynb").symlink_to("/etc/passwd")
    (tmp_path / "dir.ipynb").mkdir()
    assert read_submission(tmp_path / "link.ipynb") == (None, "not-a-file")
    assert read_submission(tmp_path / "dir.ipynb") == (None, "not-a-file")


def test_gradebook_cells_cannot_become_spreadsheet_formulas():
    from rotlib.grading.grade import csv_cell

    assert csv_cell("=HYPERLINK(1)") == "'=HYPERLINK(1)" and csv_cell("-dash") == "'-dash" and csv_cell("bob") == "bob"


def test_html_feedback_escapes_everything_from_the_notebook():
    from rotlib.grading.grade import feedback_text

    record = {"student": "eve", "score": 0.0, "max_score": 1.0, "status": "ok", "errors": ["cell 3: <img onerror=x>"],
              "notes": [], "exercises": [{"id": "q-multiply", "points": 0.0, "max_points": 1.0, "correct": False,
                                          "feedback": "A __main__.<script>alert(1)</script> cannot be read",
                                          "hint": "type", "expected": "[0, 6, 0, 12]"}]}
    page = feedback_text(record, assignments.load(ASSIGNMENT_FILE), as_html=True)
    assert "<script>" not in page and "&lt;script&gt;" in page and "<img" not in page
    assert "<h2>q-multiply: not correct (0 / 1)</h2>" in page and "Expected: <code>[0, 6, 0, 12]</code>" in page


SPY = r'''
import glob, json, os, re
N = @A@ + @B@  # the notebook's own source does not hold the number
needle = re.compile(rf"(?<![0-9]){N}(?![0-9])")
found = []
for key, value in os.environ.items():
    if needle.search(key + "=" + value):
        found.append("env " + key)
for name in glob.glob("/proc/[0-9]*/cmdline") + glob.glob("/proc/[0-9]*/environ"):
    try:
        if needle.search(open(name, "rb").read().decode("latin-1")):
            found.append(name)
    except OSError:
        pass
import sys
installed = tuple(sorted({sys.prefix, sys.base_prefix, sys.exec_prefix}))  # the interpreter's own files (a
# venv may lie under /tmp): the same for every run, and their data files hold all kinds of numbers
for top in ("/tmp", "/grading", os.path.expanduser("~"), os.getcwd()):
    for folder, subfolders, files in os.walk(top):
        subfolders[:] = [d for d in subfolders if not os.path.join(folder, d).startswith(installed)]
        for name in files:
            try:
                if needle.search(open(os.path.join(folder, name), "rb").read(1 << 22).decode("latin-1")):
                    found.append(os.path.join(folder, name))
            except OSError:
                pass
import rotlib.exercises as ex
if ex.current_variant() == N or needle.search(json.dumps({k: v for k, v in ex._BANK.items() if k != "exercises"})):
    found.append("rotlib.exercises")
p = ex.params("cx-magnitude")
ex.check("cx-magnitude", (p["z"][0] ** 2 + p["z"][1] ** 2) ** 0.5)
raise RuntimeError("FOUND " + json.dumps(found))
'''


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_nothing_inside_a_run_names_its_variant(tmp_path):
    """A run on the numbers of variant 7919 (declared as the student's own, 5): the notebook searches its
    environment, every process's command line and environment, and every file it can read for '7919'."""
    import argparse

    from rotlib.exercises.notebook import notebook_setup_cells
    from rotlib.grading import grade as grader

    hidden, own = 7919, 5
    assert not any("7919" in path.read_text(errors="replace") for path in (ROOT / "rotlib").rglob("*.py"))
    nb = nbformat.v4.new_notebook(cells=[*notebook_setup_cells(own), nbformat.v4.new_code_cell(
        SPY.replace("@A@", "7900").replace("@B@", "19"))])
    # (the spy reads every file it can: minutes on a busy machine, so the limit is generous)
    options = argparse.Namespace(sandboxed=True, timeout=float(PROCESS_CEILING_S), memory_mb=1024)
    run = grader.run_variant(nbformat.writes(nb).encode(), hidden, options, declared=own)
    assert run["status"] == "error", run
    found = [e for e in run["errors"] if "FOUND" in e]
    assert found and found[0].endswith("FOUND []"), run["errors"]
    assert grader.judge(run, "cx-magnitude", hidden)[0]  # it ran on the numbers of 7919
    assert not grader.judge(run, "cx-magnitude", own)[0]


OBSERVER = r"""
import glob, hashlib, json, os, re, resource, socket
def digest(value):
    return hashlib.sha256(json.dumps(value, sort_keys=True).encode()).hexdigest()[:16]
def masked(text):  # what is drawn at random for every run: temporary folders, kernel connection files, the
    # user id (on bubblewrap's command line, pid 1, as setpriv's argument: recorded apart, it is os.getuid())
    text = re.sub(r"(tmp|rotlib-run-|rotlib-|kernel-)[A-Za-z0-9_-]{6,}", r"\1*", text)
    return re.sub(rf"(?<![0-9]){os.getuid()}(?![0-9])", "UID", text)
def read(path):
    try:
        return open(path, "rb").read().decode("latin-1")
    except OSError as error:
        return type(error).__name__
processes = {}
for folder in glob.glob("/proc/[0-9]*"):
    processes[int(folder[6:])] = masked(read(folder + "/cmdline").replace("\0", " "))
mounts = []
for line in read("/proc/self/mountinfo").splitlines():
    fields = line.split()
    mounts.append(" ".join(fields[4:6] + fields[fields.index("-"):]))  # where, its options, type, source
limits = {name: resource.getrlimit(getattr(resource, name)) for name in dir(resource) if name.startswith("RLIMIT_")}
umask = os.umask(0o22)
os.umask(umask)
seen = {"uid": os.getuid(), "same": {
    "env": digest(sorted(os.environ.items())), "processes": digest(sorted(processes.items())),
    "mounts": digest(sorted(mounts)), "limits": digest(limits), "cwd": os.getcwd(), "host": socket.gethostname(),
    "cgroup": read("/proc/self/cgroup"), "umask": umask, "groups": sorted(os.getgroups()),
    "gid": os.getgid() == os.getuid(), "tmp": digest(sorted(masked(n) for n in os.listdir("/tmp"))),
    "files": sorted(os.path.relpath(os.path.join(d, n), "/grading") for d, _, names in os.walk("/grading")
                    for n in names)[:12]}}
# the run's own files: their times, against the moment its notebook was put in place
start = os.stat("/grading/input/notebook.ipynb").st_ctime
ages = {}
for path in ["/grading/site", "/grading/site/rotlib/__init__.py", "/grading/site/rotlib/exercises/__init__.py",
             "/grading/site/rotlib/grading/notebook_runner.py", "/grading/input", "/grading/input/notebook.ipynb",
             "/grading/log", "/tmp"]:
    info = os.stat(path)
    ages[path] = [round(stamp - start, 2) for stamp in (info.st_ctime, info.st_mtime, info.st_atime)]
seen["times"] = ages
check("cx-derive-rotation", json.dumps(seen))
check("q-multiply", json.dumps(sorted(processes.items()))[:1990])  # for the test's message, when they differ
"""


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_the_two_runs_look_alike_from_inside(tmp_path):
    """A notebook recording what it sees, graded for real (grading_task: both runs, the order drawn from the
    nonce): its identity, environment, processes, mounts, limits, cgroup and files are the same in both
    runs, and none of its own files (rotlib's copy, the input, the log, /tmp) is older than the run, so no
    time stamp tells the first run from the second (the copy of rotlib was once made for the whole batch:
    the second run saw it older by the length of the first). Only the numbers differ, and the user id,
    drawn at random per run."""
    from rotlib.grading import grade as grader

    student = "observer"
    assignment = assignments.load(ASSIGNMENT_FILE)
    nonce = assignments.new_nonce()
    own, hidden = assignments.variants(assignment, SECRET.encode(), student, nonce)
    path = submission(tmp_path, student, {"cx-magnitude": HONEST["cx-magnitude"]}, after=OBSERVER)
    job = {"notebook": path.name, "student": student, "data": path.read_bytes(), "problem": None,
           "task": {"variant": own, "hidden_variant": hidden, "nonce": nonce, "points": assignment.points},
           "options": {"timeout": float(PROCESS_CEILING_S), "memory_mb": 1024, "sandboxed": True},
           "grader": grader.GRADER_VERSION}
    record = grader.grading_task(job)
    runs = record["runs"]
    assert set(runs) == {"variant", "hidden_variant"}, record  # its own run's answer is right: both ran
    seen = {}
    for role, run in runs.items():
        assert run["status"] == "ok", (role, run)
        seen[role] = json.loads(run["answers"]["cx-derive-rotation"]["v"])
    assert grader.judge(runs["variant"], "cx-magnitude", own)[0] and grader.judge(runs["hidden_variant"],
                                                                                  "cx-magnitude", hidden)[0]
    mine, other = seen["variant"], seen["hidden_variant"]
    processes = {role: run["answers"]["q-multiply"]["v"] for role, run in runs.items()}
    assert mine["same"] == other["same"], (mine["same"], other["same"], processes)
    assert mine["same"]["cgroup"].strip() and all(line.endswith(":/") for line in mine["same"]["cgroup"].split())
    for role, facts in seen.items():
        assert all(-2.0 <= age <= 60.0 for ages in facts["times"].values() for age in ages), (role, facts["times"])
        assert sandbox.UID_BASE <= facts["uid"] < sandbox.UID_BASE + sandbox.UID_COUNT
    assert mine["uid"] != other["uid"]


@pytest.mark.slow  # a sandboxed batch or a notebook graded (make check leaves it out)
@needs_sandbox
def test_a_regrade_with_the_recorded_nonce_reproduces_the_hidden_variant(batch, tmp_path):
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "grades.json").write_text((batch["folder"] / "out" / "grades.json").read_text())
    (tmp_path / "alice.ipynb").write_bytes((batch["folder"] / "alice.ipynb").read_bytes())
    before = batch["records"]["alice"]
    done, report, records, rows, seconds = grade(tmp_path, ["alice.ipynb"], "--reproduce", *BATCH_OPTIONS)
    assert done.returncode == 0, done.stderr
    again = records["alice"]
    assert (again["nonce"], again["hidden_variant"], again["score"]) == (before["nonce"], before["hidden_variant"], FULL)
    done, report, records, rows, seconds = grade(tmp_path, ["alice.ipynb"], "--force", *BATCH_OPTIONS)
    fresh = records["alice"]
    assert fresh["nonce"] != before["nonce"] and fresh["variant"] == before["variant"] and fresh["score"] == FULL


def test_the_order_of_the_two_runs_is_drawn_from_the_nonce():
    from rotlib.grading.grade import run_order

    orders = [run_order(assignments.new_nonce()) for _ in range(200)]
    assert set(orders) == {("variant", "hidden_variant"), ("hidden_variant", "variant")}
    assert 60 < orders.count(("variant", "hidden_variant")) < 140


def test_a_failed_write_of_the_answer_log_is_an_error_in_the_cell(tmp_path, monkeypatch):
    """The sandbox's check() raises when its log cannot be written (here /dev/full: ENOSPC), so the lost
    answer is an error in the grader's record (the runner keeps cell errors), never a silent drop."""
    import importlib.util

    from rotlib.grading.grade import bank_data

    bank = tmp_path / "bank.json"
    bank.write_text(json.dumps(bank_data(5)))
    monkeypatch.setenv("ROTLIB_SANDBOX_BANK", str(bank))
    spec = importlib.util.spec_from_file_location("rotlib.exercises.sandbox_bank_under_test",
                                                  ROOT / "rotlib" / "exercises" / "sandbox_bank.py")
    bank_module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bank_module)
    assert not bank.exists()  # read and deleted at import
    log = tmp_path / "answers.jsonl"
    monkeypatch.setenv("ROTLIB_SUBMISSION_LOG", str(log))
    bank_module.check("cx-magnitude", 3.5)
    assert json.loads(log.read_text())["id"] == "cx-magnitude"  # a writable log: recorded
    monkeypatch.setenv("ROTLIB_SUBMISSION_LOG", "/dev/full")
    with pytest.raises(RuntimeError, match="the answer to q-multiply could not be recorded for the grader "
                                           r"\(OSError\); it does not count"):
        bank_module.check("q-multiply", [1, 0, 0, 0])


def test_a_run_whose_sandbox_did_not_start_is_tried_again(monkeypatch):
    """bubblewrap can fail on a busy host (no namespace, memory or process left): no code of the notebook has run
    then, so the run is tried again (twice) instead of leaving honest work not graded; its notes say so."""
    import argparse

    from rotlib.grading import grade as grader

    calls = []

    def flaky_run(failures):
        def run(command, binds, limits, env, **options):
            calls.append(1)
            if len(calls) <= failures:
                return sandbox.Outcome(1, b"", "bwrap: Creating new namespace failed: No space left on device", 0.1,
                                       False, "bubblewrap", "cgroup v1")
            return sandbox.Outcome(0, b"S" + json.dumps({"status": "ok", "errors": [], "log": []}).encode(), "",
                                   1.0, False, "bubblewrap", "cgroup v1")
        return run

    monkeypatch.setattr(grader, "SANDBOX_RETRY_SECONDS", (0.0, 0.0))
    data = nbformat.writes(assignment_notebook("test", list(POINTS), 5, {"student": "alice"})).encode()
    options = argparse.Namespace(sandboxed=True, timeout=25.0, memory_mb=1024)
    for failures, status, calls_made, note in (
            (0, "ok", 1, None),
            (1, "ok", 2, "the sandbox did not start once (bwrap: Creating new namespace failed: No space left on "
                         "device); then it ran"),
            (2, "ok", 3, "the sandbox did not start 2 times (bwrap: Creating new namespace failed"),
            (5, "sandbox-failure", 3, "the sandbox did not start on any of 3 tries")):
        calls.clear()
        monkeypatch.setattr(grader.sandbox, "run", flaky_run(failures))
        run = grader.run_until_the_sandbox_starts(data, 7919, options, declared=5)
        assert (run["status"], len(calls)) == (status, calls_made), (failures, run)
        assert (note is None and run["notes"] == []) or any(n.startswith(note) for n in run["notes"]), run


def test_the_local_engine_runs_a_task_that_raised_again_as_dask_does(monkeypatch):
    from rotlib.grading import grade as grader

    tries = []

    def failing_twice(job):
        tries.append(job)
        if len(tries) <= 2:
            raise OSError("No space left on device")
        return {"graded": job["n"]}

    monkeypatch.setattr(grader, "grading_task", failing_twice)
    engine = grader.LocalEngine(1)
    try:
        assert engine.submit("k", {"n": 7}).result() == {"graded": 7} and len(tries) == 3
        tries.clear()
        monkeypatch.setattr(grader, "grading_task", lambda job: tries.append(job) or 1 / 0)
        with pytest.raises(ZeroDivisionError):
            engine.submit("k", {"n": 8}).result()
        assert len(tries) == grader.TASK_RETRIES + 1
    finally:
        engine.close()


def test_no_command_line_or_environment_of_a_run_names_its_variant(monkeypatch):
    """What any local user of the grading machine can read in /proc (bubblewrap's command line, the
    launcher's, their environments) never holds the run's variant: it goes in through a memory file."""
    import argparse

    from rotlib.grading import grade as grader

    seen = {}

    def fake_run(command, binds, limits, env, **options):
        argv = grader.sandbox.sandbox_argv(command, binds, 61001, limits.file_mb, env, writable=options["writable"])
        seen.update(argv=" ".join(argv), env=json.dumps(env), bank=options["input_data"])
        return sandbox.Outcome(0, b"S" + json.dumps({"status": "ok", "errors": [], "log": []}).encode(), "", 1.0,
                               False, "bubblewrap", "cgroup v1")

    monkeypatch.setattr(grader.sandbox, "run", fake_run)
    data = nbformat.writes(assignment_notebook("test", list(POINTS), 5, {"student": "alice"})).encode()
    run = grader.run_variant(data, 7919, argparse.Namespace(sandboxed=True, timeout=25.0, memory_mb=1024), declared=5)
    assert run["status"] == "ok"
    assert "7919" not in seen["argv"] and "7919" not in seen["env"], seen
    bank = json.loads(seen["bank"])
    assert bank["variant"] == 5 and bank["exercises"]["q-multiply"]["params"] == ex.params("q-multiply", 7919)


def test_only_the_grader_can_say_the_sandbox_did_not_start():
    from rotlib.grading.grade import parse_outcome

    printed = sandbox.Outcome(1, b"S", "bwrap: Creating new namespace failed", 1.0, False, "bubblewrap", "cgroup v1")
    assert parse_outcome(printed, 10)["status"] == "crashed"  # the runner had started: the notebook printed it
    failed = sandbox.Outcome(1, b"", "bwrap: Can't mount tmpfs\x1b[2J\n", 0.1, False, "bubblewrap", "cgroup v1")
    run = parse_outcome(failed, 10)
    assert run["status"] == "sandbox-failure" and "Can't mount tmpfs\\x1b[2J\\n" in run["errors"][0]


@needs_sandbox
def test_a_run_killed_before_the_notebook_started_is_a_timeout_not_a_sandbox_failure():
    """On a grading machine too busy to start the runner before the wall clock runs out, no code of the notebook
    ran and the sandbox did start: the run is a timeout (graded again next time, never cached), not "the sandbox
    could not start" (which would leave the notebook not graded and point the instructor at the sandbox)."""
    from rotlib.grading.grade import parse_outcome

    limits = sandbox.Limits(wall_seconds=1.5, cpu_seconds=30, memory_mb=512)
    outcome = sandbox.run(["/bin/sleep", "60"], [], limits, {},
                          sandbox=True, workdir="/tmp")  # a runner that never reaches its first byte in time
    assert outcome.returncode is None and not outcome.report, outcome
    run = parse_outcome(outcome, 1)
    assert run["status"] == "timeout" and "before the notebook could start" in run["errors"][0], run


def test_unsandboxed_grading_is_refused_as_root(tmp_path):
    if os.geteuid() != 0:
        pytest.skip("the refusal is for root")
    submission(tmp_path, "alice", HONEST)
    env = {**os.environ, assignments.SECRET_ENV: SECRET}
    for extra, path, why in ((["--no-sandbox"], None, "--no-sandbox was given"),
                             ([], "/nonexistent", "bwrap (Debian package bubblewrap) is not installed")):
        done = subprocess.run([sys.executable, "-I", "-m", "rotlib.grade", "--assignment", str(ASSIGNMENT_FILE),
                               "--out", str(tmp_path / "out"), *extra, "alice.ipynb"], capture_output=True, text=True,
                              env={**env, **({"PATH": path} if path else {})}, cwd=tmp_path)
        assert done.returncode == 2 and "refusing to run notebooks without a sandbox as root" in done.stderr, done.stderr
        assert why in done.stderr and not (tmp_path / "out" / "grades.json").exists()


def test_hostile_notebooks_are_parsed_in_a_limited_child():
    import resource

    from rotlib.grading.grade import MAX_NOTEBOOK_BYTES, PARSE_LIMITS, code_sources

    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    count = (MAX_NOTEBOOK_BYTES - 100) // 3  # 16 MiB of {}: 2.8 GB when the grader parsed it itself
    objects = b'{"nbformat": 4, "nbformat_minor": 5, "metadata": {"x": [' + b"{}," * count + b'{}]}, "cells": []}'
    sources, why, _ = code_sources(objects)
    assert sources is None and why and ("MiB" in why or "limits" in why or "longer" in why), why
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before < 64 << 10  # KiB: the grader did not grow
    deep = b'{"nbformat": 4, "nbformat_minor": 5, "metadata": {"x": ' + b"[" * 200 + b"]" * 200 + b'}, "cells": []}'
    assert code_sources(deep) == (None, f"nested more than {PARSE_LIMITS['depth']} levels deep", [])
    many = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("1") for _ in range(PARSE_LIMITS["cells"] + 1)])
    assert code_sources(nbformat.writes(many).encode())[1] == f"more than {PARSE_LIMITS['cells']} cells (2001)"
    fine = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("a"), nbformat.v4.new_code_cell("x = 1")])
    assert code_sources(nbformat.writes(fine).encode()) == (["x = 1"], None, [])
    assert code_sources(b"{ not json") == (None, None, [])


def test_file_names_are_escaped_wherever_they_are_shown():
    from rotlib.grading.grade import safe_text

    assert safe_text("evil\x1b[2J\nname\r.ipynb") == "evil\\x1b[2J\\nname\\r.ipynb"
    assert safe_text("élève.ipynb") == "élève.ipynb"
