# Two commands: `make run` and `make test`. Both set everything up from nothing (a Python 3.11
# virtual environment in .venv with the pinned requirements and this package), idempotently.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.rehab_robot-setup
PYTEST_ARGS ?=

.PHONY: setup run test bench clean

setup: $(STAMP)

$(STAMP): requirements.txt setup.py setup.cfg package.xml rehab_robot_entry_points.py
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --disable-pip-version-check -q -r requirements.txt
	$(PY) -m pip install --disable-pip-version-check -q --no-deps --no-build-isolation -e .
	# setup.cfg puts executables in lib/rehab_robot (where `ros2 run` looks); link them onto PATH too.
	for f in $(VENV)/lib/rehab_robot/*; do ln -sf "../lib/rehab_robot/$$(basename $$f)" $(VENV)/bin/; done
	touch $(STAMP)

# The main job: an active-mode circle session with the default patient, on simulated hardware,
# recorded under bags/ (ROS_DOMAIN_ID from the environment, default 0).
run: setup
	$(VENV)/bin/rehab-robot session --mode active --task circle --clock lockstep --record bags

test: setup
	$(PY) -m pytest $(PYTEST_ARGS)

bench: setup
	$(VENV)/bin/rehab-robot bench ik

clean:
	rm -rf build install log .pytest_cache
