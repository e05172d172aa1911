# fikm_ros: set-up, demo and tests. Everything the project needs is installed here.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
SCENARIO ?= arm7_line_10s

export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST

.PHONY: setup native demo test test-unit lint typecheck pytest clean bags bench soak docs

setup: $(STAMP) native

$(STAMP): requirements.txt constraints.txt setup.py setup.cfg package.xml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check \
		-r requirements.txt -c constraints.txt
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	# setup.cfg puts the executables in lib/fikm_ros for `ros2 run`; link them into the venv's bin.
	for exe in $(VENV)/lib/fikm_ros/*; do ln -sf ../lib/fikm_ros/$$(basename $$exe) $(BIN)/; done
	# Debian's chromium for the browser tests (test_view_live.py): apt, as root, where missing.
	command -v chromium >/dev/null || { [ "$$(id -u)" = 0 ] && apt-get update -qq && \
		DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; } || \
		echo "make setup: chromium is missing and cannot be installed here (not root): the browser tests will fail"
	# Compile the numba kernels of the step once, into their on-disk cache (fikm_ros/warm.py).
	$(BIN)/python -m fikm_ros.warm
	touch $(STAMP)

# The cycle's Python compiled with mypyc (fikm_ros/native.py), on every make setup: again
# after its sources changed, a no-op when current.
native: $(STAMP)
	$(BIN)/fikm native build

# VIEW=1 make demo: also fikm_view, the arm live in the browser (http://127.0.0.1:8080/).
# ROBOT=panda ARM=physics make demo: the line scaled to the Panda, on the MuJoCo arm.
demo: setup
	$(BIN)/fikm demo --scenario $(SCENARIO) $(if $(ROBOT),--robot $(ROBOT)) $(if $(ARM),--arm $(ARM)) $(if $(VIEW),--view)

# The type check runs inside pytest (test/test_typecheck.py), beside the live tests.
test: setup lint pytest

# The manual in doc/ (Sphinx and MyST, as rosdoc2), warnings as errors, into build/doc.
docs: setup
	$(BIN)/python -m fikm_ros.nodes.param_doc --check
	$(BIN)/sphinx-build -q -W -b html doc build/doc

# The benchmark (issue 5): Pinocchio is a benchmark-only dependency, installed here only.
bench: setup
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -r requirements-bench.txt -c constraints.txt
	$(BIN)/fikm bench

# A 20-minute live run at 50 Hz, recorded and split every minute (not part of make test).
soak: setup
	$(BIN)/fikm soak --minutes 20

lint: setup
	$(BIN)/ruff check fikm_ros test setup.py

typecheck: setup
	$(BIN)/mypy fikm_ros

# One pass on both cores (pytest-xdist): one worker runs the live tests that judge time, one
# after another from the start (the xdist group `timed` of test/conftest.py), the other the
# unit and bag layers and the live tests that time nothing (`beside`: the quick benchmark,
# the colcon build, signals, the UR5 in the browser). A timed test never runs beside another
# timed test: two of them side by side made each other miss (a browser on one core put a
# lagging arm's tracking 13 % over its bound on the other).
# The package's bytecode first: with PYTHONDONTWRITEBYTECODE set (as on this machine), every
# node the tests start would compile the sources it imports again (0.12 s of CPU each).
pytest: setup
	$(BIN)/python -m compileall -q fikm_ros > /dev/null
	$(BIN)/python -m pytest -q -rs -n 2 --dist loadgroup test

# The unit layer only (no DDS, no bags): under a minute.
test-unit: setup
	$(BIN)/python -m pytest -q -m unit test

clean:
	rm -rf $(VENV) build install log *.egg-info .pytest_cache .mypy_cache .ruff_cache
	find fikm_ros -name "*.so" -delete; rm -f fikm_ros/_native.sha1

# The golden runs in bags/: three paper scenarios from the simulator, one live joystick session,
# one live run on a lagging, late arm (tau 0.15 s, latency 0.05 s each way), one live jog onto a
# table that the collision stage stops (arm_7dof with capsules, markers on collision_objects),
# one live run on the physics arm (MuJoCo).
GOLDEN_SIM := planar2_step planar4_curve arm7_line_5s
bags: setup
	for s in $(GOLDEN_SIM); do $(BIN)/fikm sim --scenario $$s --record bags/$$s.mcap; done
	$(BIN)/fikm demo --scenario arm7_curve --input joy --record bags/arm7_joy_session.mcap
	$(BIN)/fikm demo --scenario arm7_line_5s --arm-tau 0.15 --arm-latency 0.05 --record bags/arm7_line_5s_lag.mcap
	$(BIN)/fikm demo --scenario arm7_line_5s --arm physics --record bags/arm7_line_5s_physics.mcap
	$(BIN)/fikm report bags/arm7_line_5s.mcap -o bags/arm7_line_5s_report.png
	$(BIN)/fikm singularity --plot bags/singularity.png > /dev/null
	FIKM_SCREENSHOTS=bags $(BIN)/python -m pytest -q test/test_view_live.py -k dragging
	FIKM_GOLDEN=bags $(BIN)/python -m pytest -q -m live test/test_collision_live.py -k golden
