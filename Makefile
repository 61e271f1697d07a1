# Two commands on a fresh machine: `make book` and `make test`.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: book test check test-stats pdf bench mutate clean venv browser-deps node-deps

venv: $(STAMP)

$(STAMP): requirements.txt pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -r requirements.txt
	@# rotlib's distribution was named "rotlib" (PyPI's name of an unrelated package) before rotations-rotlib:
	@# an existing .venv drops that record (nothing else: an editable install's files are this checkout's)
	$(PY) -m pip uninstall --yes --quiet rotlib 2>/dev/null || true
	rm -rf rotlib.egg-info
	$(PY) -m pip install --quiet --no-deps -e .
	touch $(STAMP)

# Build the static site into _build/html (executes every chapter, warnings are errors),
# then the whole-book PDF that the start page links (_build/html/_downloads/book.pdf).
book: venv browser-deps node-deps
	$(PY) tools/build_book.py
	$(PY) tools/build_pdf.py

# Debian's Chromium (PDF printing, the tests of the browser's own settings) and its headless shell (the same
# release's engine: the browser tests' session browser); never a browser download of playwright's own.
# poppler-utils (pdftotext/pdfinfo/pdfimages for the PDF tests) and bubblewrap (the grader's sandbox).
BROWSER_DEBS := chromium chromium-headless-shell poppler-utils bubblewrap
browser-deps:
	@command -v chromium >/dev/null 2>&1 && command -v chromium-headless-shell >/dev/null 2>&1 && command -v pdftotext >/dev/null 2>&1 && command -v bwrap >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(BROWSER_DEBS) >/dev/null; \
	  else echo "the browser and PDF steps need Debian's packages: sudo apt-get install $(BROWSER_DEBS)"; fi; }

# Node.js renders the book's math at build time (tools/render_math.js); axe-core for the accessibility tests,
# exactly as pinned in package-lock.json (node_modules/ stays out of git).
NODE_STAMP := node_modules/.package-lock.json
node-deps: $(NODE_STAMP)

$(NODE_STAMP): package.json package-lock.json
	@command -v npm >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ]; then apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq npm >/dev/null; \
	  else echo "the accessibility tests need npm: sudo apt-get install npm"; exit 1; fi; }
	npm ci --ignore-scripts --no-audit --no-fund
	touch $(NODE_STAMP)

# The whole suite, on TEST_WORKERS pytest-xdist workers (one file per worker at a time: a file's module
# fixtures, such as the graded batch, are made once). The book and its PDF are built once, in the background,
# while the tests that need no site run (tests/shared_build.py). Leaves _build/test-run.json (make test-stats).
# The slowest tests are listed at the end (TEST_DURATIONS of them).
TEST_WORKERS ?= 2
TEST_DURATIONS ?= 30
test: venv browser-deps node-deps
	$(PY) -m pytest -n $(TEST_WORKERS) --dist loadfile --durations=$(TEST_DURATIONS)

# The fast tier for the edit-test loop: rotlib, the exercises and both checkers, the grader's units, typing.
# No book build, no browser, no sandboxed batch (those are marked book, browser or slow).
check: venv node-deps
	$(PY) -m pytest -n $(TEST_WORKERS) --dist loadfile -m "not book and not browser and not slow" -q

# Write the last green whole `make test` run's numbers into the README.
test-stats: venv
	$(PY) tools/test_run_stats.py

pdf: venv browser-deps
	$(PY) tools/build_pdf.py

bench: venv
	$(PY) bench/bench_rotlib.py
	$(PY) bench/bench_poses.py
	$(PY) bench/bench_fitting.py
	$(PY) bench/bench_build.py
	$(PY) bench/bench_pages.py
	$(PY) bench/bench_grade.py
	$(PY) bench/bench_explorables.py

# The mutation check of the chapters in full: every rotlib function the chapters call, broken one way at a time;
# lists every assert / verify call that no mutation fails (tools/mutate_chapters.py; `make test` runs a sample).
mutate: venv
	nice -n 5 $(PY) tools/mutate_chapters.py --json _build/mutations.json

clean:
	rm -rf _build .jupyter_cache
