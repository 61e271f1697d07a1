"""The README's test-run sentence (tools/test_run_stats.py), from a run's record as tests/conftest.py writes it."""
from __future__ import annotations

import importlib.util
import json
from pathlib import Path

TOOL = Path(__file__).resolve().parents[1] / "tools" / "test_run_stats.py"
_spec = importlib.util.spec_from_file_location("rotlib_test_run_stats", TOOL)  # (its name is a test file's too)
test_run_stats = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(test_run_stats)

RECORD = {"whole_suite": True, "exit_status": 0, "counts": {"passed": 2715, "failed": 0, "skipped": 1, "error": 0},
          "seconds": 1020.7, "workers": 2, "cpus": 2, "date": "2026-12-25", "load_average_at_end": [4.27, 6.7, 10.9],
          "timeline": {"cpu": {"tests_s": 700.0, "build_s": 137.2, "machine_s": 1900.3, "available_s": 2041.4,
                                   "busy_percent": 100 * 1900.3 / 2041.4}}}


def test_the_sentence_gives_counts_time_cores_load_and_cpu_use():
    assert test_run_stats.sentence(RECORD) == (
        "2715 tests passed, 1 skipped in 17 min 01 s on 2 cores (2 pytest-xdist workers; last measured 2026-12-25, "
        "load average 4.27 at the end; the cores were busy 93 % of the time)")  # 1900.3 / 2041.4 = 93.09 %
    older = {key: value for key, value in RECORD.items() if key != "timeline"}
    assert test_run_stats.sentence(older).endswith("load average 4.27 at the end)")


def test_only_a_green_whole_run_reaches_the_readme(tmp_path, monkeypatch, capsys):
    readme = tmp_path / "README.md"
    readme.write_text("Last run: <!-- test-run -->old<!-- /test-run -->.\n")
    record = tmp_path / "test-run.json"
    monkeypatch.setattr(test_run_stats, "README", readme)
    monkeypatch.setattr(test_run_stats, "RECORD", record)
    monkeypatch.setattr(test_run_stats, "ROOT", tmp_path)
    for refused in ({**RECORD, "exit_status": 1}, {**RECORD, "whole_suite": False},
                    {**RECORD, "counts": {**RECORD["counts"], "failed": 1}}):
        record.write_text(json.dumps(refused))
        assert test_run_stats.main([]) == 1
        assert readme.read_text() == "Last run: <!-- test-run -->old<!-- /test-run -->.\n"
    record.write_text(json.dumps(RECORD))
    assert test_run_stats.main(["--check"]) == 1  # the README is not up to date yet
    assert test_run_stats.main([]) == 0
    assert readme.read_text() == f"Last run: <!-- test-run -->{test_run_stats.sentence(RECORD)}<!-- /test-run -->.\n"
    assert test_run_stats.main(["--check"]) == 0
