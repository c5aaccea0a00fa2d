# One entry point for a developer (as pydantic-core's). `make dev` is the fast edit loop: an
# unoptimised build of the extension installed in place; `make install` the release build.
PY ?= python3

.PHONY: dev install lint fmt test bench docs

dev:
	$(PY) -m maturin develop --profile dev-py

install:
	$(PY) -m pip install ".[test,plot,bench,sim]"

fmt:
	cargo fmt
	$(PY) -m ruff format python tests benches examples
	$(PY) -m ruff check --fix python tests benches examples

lint:
	cargo fmt --check
	cargo clippy --all-targets -- -D warnings
	cargo clippy --all-targets --features python -- -D warnings
	$(PY) -m ruff check python tests benches examples
	$(PY) -m ruff format --check python tests benches examples
	$(PY) -m mypy.stubtest deltaph._core --allowlist stubtest-allowlist.txt
	$(PY) -m mypy python/deltaph

test:
	cargo test
	$(PY) -m pytest -q tests

bench:
	cargo bench
	$(PY) benches/compare.py

# The documentation site (mkdocs.yml, docs/): needs `pip install ".[docs]"` and deltaph installed
# (the API reference inspects it). Warnings are errors; the site goes to site/.
docs:
	$(PY) -m mkdocs build --strict
