"""Build the static site: Jupyter Book (every chapter executed, warnings are errors), then the downloads.

Steps: `jupyter-book build` (the book's Sphinx extension is _ext/rotlib_book.py and its rooms: _ext/lighten.py
post-processes the pages and renders their math with MathJax under node, _ext/static_math.py), then
tools/build_notebooks.py (clean notebooks, notebooks.zip, the rotlib wheel) into the site.

Usage: python tools/build_book.py [--builder html|singlehtml] [--path-output DIR] [--no-downloads]
The site lands in DIR/_build/html (DIR defaults to the project root).
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))


def root_doc() -> str:
    """The book's start page (the root of _toc.yml), e.g. "chapters/intro"."""
    import yaml

    return str(Path(yaml.safe_load((ROOT / "_toc.yml").read_text())["root"]).with_suffix(""))


def site_dir(path_output: Path | None, builder: str = "html") -> Path:
    return (path_output or ROOT) / "_build" / builder


def cores() -> int:
    """The cores this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def jobs() -> int:
    """Sphinx's parallel jobs: one per core (ROTLIB_BOOK_JOBS overrides; 1 reads the chapters one by one)."""
    return max(1, int(os.environ.get("ROTLIB_BOOK_JOBS") or cores()))


def make_execution_cache(path_output: Path | None) -> None:
    """The chapters' execution cache (MyST-NB's jupyter-cache, DIR/_build/.jupyter_cache), made before Sphinx
    starts: with parallel jobs, two reading processes that both find it missing both make its folder, and the
    second fails (jupyter-cache's mkdir is not told that the folder may exist)."""
    from jupyter_cache import get_cache

    get_cache((path_output or ROOT) / "_build" / ".jupyter_cache").db


def jupyter_book(builder: str = "html", path_output: Path | None = None, env: dict | None = None) -> None:
    command = [sys.executable, str(ROOT / "tools" / "jupyter_book_jobs.py"), str(jobs()), "build", str(ROOT),
               "--builder", builder, "--warningiserror", "--keep-going"]
    if path_output is not None:
        command += ["--path-output", str(path_output)]
    make_execution_cache(path_output)
    env = {**os.environ, **with_rotlib_path(), **matplotlib_config(), **(env or {})}
    subprocess.run(command, check=True, cwd=ROOT, env=env)


def matplotlib_config() -> dict[str, str]:
    """MPLCONFIGDIR for the chapters' kernels: the build's own, with matplotlib's font cache already made.

    A kernel that makes the font cache logs "Matplotlib is building the font cache" to the cell's stderr (a
    warning, so a failed build on a fresh machine), and the cache in the user's home is shared with every other
    matplotlib of the same version there: one made where this matplotlib's own fonts are not listed (another
    environment, a sandbox) makes every figure's mathematics fall back to DejaVu, with a stderr line per font.
    """
    config = ROOT / "_build" / ".matplotlib"
    config.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "MPLCONFIGDIR": str(config)}
    subprocess.run([sys.executable, "-c", "import matplotlib.font_manager"], check=True, env=env)
    return {"MPLCONFIGDIR": str(config)}


def with_rotlib_path() -> dict[str, str]:
    """PYTHONPATH with this checkout first, so the chapters' kernels import its rotlib (installed or not)."""
    parts = [str(ROOT)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    return {"PYTHONPATH": os.pathsep.join(dict.fromkeys(parts))}


def build(builder: str = "html", path_output: Path | None = None, downloads: bool = True) -> Path:
    jupyter_book(builder, path_output)
    site = site_dir(path_output, builder)
    if downloads and builder == "html":
        import build_notebooks

        build_notebooks.build_site_downloads(site)
    return site


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--builder", default="html")
    parser.add_argument("--path-output", type=Path, default=None)
    parser.add_argument("--no-downloads", action="store_true", help="skip notebooks, zip and wheel")
    args = parser.parse_args(argv)
    try:
        site = build(args.builder, args.path_output, downloads=not args.no_downloads)
    except subprocess.CalledProcessError as error:
        print(f"book build failed (exit {error.returncode})", file=sys.stderr)
        return error.returncode or 1
    print(f"site: {site}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
