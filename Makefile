# aeq_ros: `make run` (the main job) and `make test` (the tests). Both create or refresh .venv from
# the pinned requirements when they are newer than the venv.

PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.aeq_ros-installed

# Network rule: DDS discovery stays on this machine, and every make run gets a domain of its own
# (a free one, claimed by aeq_ros.rosenv, which says which) unless the caller chose one. A variable
# set but empty counts as unset: rcl reads an empty discovery range as SUBNET, and `?=` would keep
# the empty value.
ifeq ($(strip $(ROS_AUTOMATIC_DISCOVERY_RANGE)),)
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
endif
ifeq ($(strip $(ROS_DOMAIN_ID)),)
unexport ROS_DOMAIN_ID
endif

.PHONY: run test test-fast bench report clean interfaces

$(STAMP): requirements.txt setup.py setup.cfg package.xml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps -e .
	touch $@

# nav2_msgs (ComputePathToPose) and bond (Status) for the planner, built once into the venv by
# CMake from the wheels (about 30 s). Without CMake or a compiler it says what is missing and
# goes on: the planner's tests then skip, saying why, and the stamp is not written.
IFACE_STAMP := $(VENV)/.aeq_ros-interfaces
$(IFACE_STAMP): $(wildcard interfaces/*.cmake interfaces/*/* interfaces/*/*/*) | $(STAMP)
	if $(PY) scripts/build_interfaces.py; then touch $@; else test $$? -eq 2; fi

interfaces: $(IFACE_STAMP)

# bringup: the monitor, gridmap and learner nodes on scene1 with AEQ, without a launch file;
# ends by itself.
run: $(STAMP)
	$(PY) -m aeq_ros.rosenv $(VENV)/bin/bringup --scene scene1 --algorithm aeq

# Every layer (test/unit, test/node, test/system, the lint tests): CI's command. The unit
# layer's fuzzers try all their examples here (AEQ_ROS_FUZZ=full), a tenth in test-fast.
test: $(STAMP) $(IFACE_STAMP)
	AEQ_ROS_FUZZ=full $(PY) -m aeq_ros.rosenv $(PY) -m pytest -q

# The unit layer only: no processes, no ROS graph, no built interfaces (the tests that need
# them skip, saying so); seconds once the learners are compiled, which the first run after a
# change of the core does, saying so.
test-fast: $(STAMP)
	$(PY) -m pytest -q test/unit

# The figures in the README: the training kernel, then the nodes (map to plan, `make run`).
bench: $(STAMP) $(IFACE_STAMP)
	$(PY) scripts/benchmark_core.py
	$(PY) -m aeq_ros.rosenv $(PY) scripts/benchmark_nodes.py
	$(PY) -m aeq_ros.rosenv $(PY) scripts/benchmark_real_maps.py
	$(PY) -m aeq_ros.rosenv $(PY) scripts/benchmark_planner.py
	$(PY) scripts/benchmark_replanning.py

# Regenerate docs/results/ (tables, pictures, every run) from the paper's scenes and larger maps.
report: $(STAMP)
	$(VENV)/bin/report

clean:
	rm -rf $(VENV) build install log .pytest_cache
