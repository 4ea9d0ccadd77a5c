# make demo: set up .venv (if missing), install, run the main job.
# make test: same set-up, then the whole test suite.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint format bench clean

$(BIN)/python:
	$(PY) -m venv $(VENV)

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	@touch $(STAMP)

# The main job: the DLR logo task of thesis 6.3, validated, planned, executed, reported.
demo: $(STAMP)
	$(BIN)/bimanual validate tasks/dlr_logo.task --verbose
	$(BIN)/bimanual run tasks/dlr_logo.task --seed 1 --report dlr_logo_report.json

# pytest exits 5 when it collected no test: that is a failure, not a pass.
test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/python -m pytest; rc=$$?; if [ $$rc -eq 5 ]; then echo "pytest collected no tests" >&2; exit 1; fi; exit $$rc

# The figures quoted in the README (about 10 minutes on 2 cores).
bench: $(STAMP)
	$(BIN)/bimanual bench ik --json bench_ik.json
	$(BIN)/bimanual bench collision --json bench_collision.json
	$(BIN)/bimanual bench planning --runs 20 --json bench_planning.json
	$(BIN)/bimanual bench tasks --seed 1 --json bench_tasks.json

lint: $(STAMP)
	$(BIN)/ruff check . && $(BIN)/ruff format --check .

format: $(STAMP)
	$(BIN)/ruff format . && $(BIN)/ruff check --fix .

clean:
	rm -rf $(VENV) .pytest_cache build *.egg-info
