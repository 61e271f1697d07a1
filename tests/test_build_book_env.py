"""The chapters' kernels get a matplotlib of their own: its font cache made before the build, by this
environment's matplotlib, whatever the user's home holds (tools/build_book.py)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import build_book  # noqa: E402

FIND_STIX = ("import matplotlib.font_manager as fm, sys; "
             "print(fm.findfont(fm.FontProperties(family='STIXGeneral'), fallback_to_default=False))")


def test_a_poisoned_font_cache_in_home_does_not_reach_the_chapters(tmp_path):
    # a cache of this matplotlib's version that lists only the system's fonts, as one made in another environment
    home = tmp_path / "home"
    (home / ".cache" / "matplotlib").mkdir(parents=True)
    import matplotlib

    made = subprocess.run([sys.executable, "-c", "import matplotlib.font_manager"], capture_output=True, text=True,
                          env={**os.environ, "HOME": str(home), "MPLCONFIGDIR": str(home / ".cache" / "matplotlib")})
    assert made.returncode == 0, made.stderr
    cache = next((home / ".cache" / "matplotlib").glob("fontlist-*.json"))
    listed = json.loads(cache.read_text())
    # (matplotlib's own fonts are listed relative to its data folder, the system's by absolute path)
    listed["ttflist"] = [f for f in listed["ttflist"] if os.path.isabs(f["fname"])]
    cache.write_text(json.dumps(listed))
    poisoned = {**os.environ, "HOME": str(home), "MPLCONFIGDIR": str(home / ".cache" / "matplotlib")}
    without = subprocess.run([sys.executable, "-c", FIND_STIX], capture_output=True, text=True, env=poisoned)
    assert without.returncode != 0, "the poisoned cache should hide matplotlib's own STIX fonts"

    with_build_config = {**poisoned, **build_book.matplotlib_config()}
    found = subprocess.run([sys.executable, "-c", FIND_STIX], capture_output=True, text=True, env=with_build_config)
    assert found.returncode == 0 and "STIXGeneral" in found.stdout, found.stderr
    assert Path(found.stdout.strip()).is_relative_to(Path(matplotlib.get_data_path()))
    assert found.stderr == "", found.stderr  # nothing a notebook cell would record as stderr


def test_the_book_build_hands_the_kernels_that_config(monkeypatch):
    seen = {}
    monkeypatch.setattr(build_book, "make_execution_cache", lambda path_output: None)
    monkeypatch.setattr(build_book.subprocess, "run",
                        lambda command, **kw: seen.setdefault(" ".join(command[:2]), kw.get("env")) or None)
    build_book.jupyter_book("html")
    jupyter = next(env for command, env in seen.items() if command.endswith("tools/jupyter_book_jobs.py"))
    assert jupyter["MPLCONFIGDIR"] == str(ROOT / "_build" / ".matplotlib")
