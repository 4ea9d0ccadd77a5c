# make demo: set up .venv (if missing), install, run the main job.
# make test: same set-up, then the whole test suite.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test browser lint format bench clean pyc mutation

$(BIN)/python:
	$(PY) -m venv $(VENV)

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	@touch $(STAMP)

# The IK kernel compiled ahead of time (robots/srs_aot.py): commands then start without
# numba. Without a C compiler this only warns; the JIT kernel serves.
AOT := $(VENV)/.srs_aot
$(AOT): $(STAMP) robots/srs_kernel.py robots/srs_aot.py
	$(BIN)/python -m robots.srs_aot
	@touch $(AOT)

# The fast core's SIMD lanes (robots/lanes.c, issue 24) built for this processor: edges are
# then checked 8 states at a time. Without a C compiler this only warns; edges go state by state.
LANES_LIB := $(VENV)/.lanes
$(LANES_LIB): $(STAMP) robots/lanes.c robots/fast_lanes.py
	$(BIN)/python -m robots.fast_lanes
	@touch $(LANES_LIB)

# numba's cache of a compiled function is checked against that function's own file only: a
# kernel that calls another module's (fast_edge -> fast_kernel, lift_kernel -> fast_edge and
# dls_kernel) would keep running the old callee. When any kernel changes, every cached one goes
# (robots/jit.py) -- and all are compiled again here, on both cores (planners/warm.py: ~75 s
# cold; on first use they cost ~120 s of one core, inside whatever ran first).
KERNELS := robots/fast_kernel.py robots/fast_edge.py robots/fast_lanes.py robots/dls_kernel.py robots/srs_kernel.py robots/jit.py planners/lift_kernel.py planners/rrt_kernel.py
NUMBA_STAMP := $(VENV)/.kernels
$(NUMBA_STAMP): $(STAMP) $(AOT) $(LANES_LIB) $(KERNELS) planners/warm.py
	@find robots planners \( -name '*.nbi' -o -name '*.nbc' \) -delete
	$(BIN)/python -m planners.warm
	@touch $(NUMBA_STAMP)

# Byte-code of our own modules, written once here: where PYTHONDONTWRITEBYTECODE is set
# every command would otherwise compile them anew (~40 ms of each start-up).
pyc: $(AOT) $(NUMBA_STAMP) $(LANES_LIB)
	@$(BIN)/python -m compileall -q dsl executor planners robots

# The main job: the DLR logo task of thesis 6.3, validated, planned, executed, reported,
# with its 3-D replay page and timeline -- then once more in physics (MuJoCo: the robot sags,
# hands hold by friction), with the placement table.
demo: pyc
	$(BIN)/bimanual validate tasks/dlr_logo.task --verbose
	$(BIN)/bimanual run tasks/dlr_logo.task --seed 1 --report dlr_logo_report.json --replay dlr_logo.html --timeline dlr_logo_timeline.png
	$(BIN)/bimanual run tasks/dlr_logo.task --seed 1 --sim physics --report dlr_logo_physics_report.json --replay dlr_logo_physics.html
	@echo "open $(CURDIR)/dlr_logo.html (and dlr_logo_physics.html) in a browser to watch the runs"

# The replay test drives Debian's chromium headless; install it where it is missing and
# we may (root with apt-get). Where that fails the test says why and is skipped.
browser:
	@command -v chromium >/dev/null 2>&1 || { if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	  echo "installing chromium (Debian package) for the replay test"; \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) >/dev/null 2>&1 \
	  || echo "could not install chromium: the browser test will be skipped"; \
	else echo "chromium missing and not installable here: the browser test will be skipped"; fi; }

# pytest exits 5 when it collected no test: that is a failure, not a pass. The suite runs on
# TEST_WORKERS processes (pytest-xdist), each test file on one of them (its module fixtures,
# and the one Ray of test_campaign.py, stay in one process): on 2 cores 555 s against 865 s
# one file after another (the suite alone uses ~1.25 cores). TEST_WORKERS=0: in this process.
TEST_WORKERS ?= 2
test: pyc browser
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -n $(TEST_WORKERS) --dist loadfile; rc=$$?; if [ $$rc -eq 5 ]; then echo "pytest collected no tests" >&2; exit 1; fi; exit $$rc

# The figures quoted in the README (about an hour on 2 cores: bench thesis --runs 100 takes ~10, bench plan-task ~13 (10-40 cubes) and ~8 (one colour), bench relays ~6), its pictures and docs/THESIS.md.
bench: pyc browser
	$(BIN)/bimanual bench ik --json bench_ik.json
	$(BIN)/bimanual bench ik --robot panda_dual --json bench_ik_panda.json
	$(BIN)/bimanual bench collision --objects 100,210 --json bench_collision.json
	$(BIN)/bimanual bench planning --runs 20 --collision both --json bench_planning.json
	$(BIN)/bimanual bench tasks --seed 1 --json bench_tasks.json
	$(BIN)/bimanual bench tasks --seed 1 --robot panda_dual --json bench_tasks_panda.json
	$(BIN)/bimanual bench motion --seed 1 --json bench_motion.json
	$(BIN)/bimanual bench validate --json bench_validate.json
	$(BIN)/bimanual bench replay --json bench_replay.json --screenshot docs/dlr_logo_replay.png --timeline docs/dlr_logo_timeline.png
	$(BIN)/bimanual bench serve --json bench_serve.json --screenshot docs/serve_page.png
	$(BIN)/bimanual bench compliance --json bench_compliance.json --png docs/sag_map.png
	$(BIN)/bimanual bench physics --seed 1 --json bench_physics.json
	$(BIN)/bimanual bench campaign --json bench_campaign.json
	$(BIN)/bimanual bench thesis --runs 100 --markdown docs/THESIS.md --json bench_thesis.json
	$(BIN)/bimanual bench plan-task --json bench_plan_task.json
	$(BIN)/bimanual bench plan-task --seed 1 --scene tasks/scenes/panda/logo.yaml --min-cubes 4 --max-cubes 10 --json bench_plan_task_panda.json
	$(BIN)/bimanual bench plan-task --seed 1 --colours 1 --max-cubes 30 --json bench_plan_task_one_colour.json
	$(BIN)/bimanual bench plan-task --seed 1 --colours 1 --scene tasks/scenes/panda/logo.yaml --min-cubes 4 --max-cubes 10 --json bench_plan_task_panda_one_colour.json
	$(BIN)/bimanual bench relays --seed 1 --goals 10 --json bench_relays.json
	$(BIN)/bimanual bench relays --seed 1 --goals 10 --scene tasks/scenes/panda/logo.yaml --json bench_relays_panda.json
	$(BIN)/bimanual bench planning --runs 20 --collision fast+compiled --cases one_arm_table,obstacles_case1,obstacles_case2,obstacles_case3,obstacles_case4,shelf,cubes_14dof_transfer --json bench_planning_compiled.json
	$(BIN)/bimanual bench tasks --seed 1 --tasks dlr_logo,cubes_22 --strategies auto --repeat 3 --json bench_tasks_repeat.json
	$(BIN)/bimanual bench tasks --seed 1 --tasks dlr_logo,cubes_22 --strategies auto --repeat 3 --search compiled --json bench_tasks_compiled.json

# Mutation testing of the modules that guard users (issue 20.19; [tool.mutmut] in
# pyproject.toml says which modules and which tests). Slow, so not part of `make test`;
# mutmut comes from the package registry here, not as a dependency of the project.
# Issue 20.19: mutmut over the modules that guard users ([tool.mutmut] in pyproject.toml), then
# over the fast core's edge kernel with numba's JIT off (tests/mutation/kernel.py); each prints
# its score per module and its survivors; the target fails when a module is below 90 %.
mutation: pyc
	$(BIN)/python -m pip install --quiet 'mutmut>=3.3'
	rm -rf mutants
	$(BIN)/mutmut run --max-children 2 || true
	$(BIN)/python tests/mutation/score.py .; a=$$?; $(BIN)/python tests/mutation/kernel.py; b=$$?; test $$a -eq 0 -a $$b -eq 0

lint: $(STAMP)
	$(BIN)/ruff check . && $(BIN)/ruff format --check .

format: $(STAMP)
	$(BIN)/ruff format . && $(BIN)/ruff check --fix .

clean:
	rm -rf $(VENV) .pytest_cache build *.egg-info
