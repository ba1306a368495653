# wheelclimb: the two commands are `make demo` and `make test`.
SHELL := /bin/bash
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST

.PHONY: setup demo test lint bags docs clean

setup:
	@bash tools/setup.sh

# The main job: the simulated rig and the diagnostics over ROS 2, a scripted series of runs.
demo: setup
	@bash -c '. ./env.sh && python tools/demo.py'

# Every test: lint, each package's unit tests, the system tests in test/.
test: setup
	@bash -c '. ./env.sh && ruff check . && ruff format --check . && python -m pytest'

# Re-record the example runs in bags/ with the current model.
bags: setup
	@bash -c '. ./env.sh && bash tools/record_bags.sh'

# Regenerate every generated figure of the docs (study page, campaign table, README's speed).
docs: setup
	@bash -c '. ./env.sh && python tools/regenerate_docs.py'

lint: setup
	@bash -c '. ./env.sh && ruff check . && ruff format --check .'

clean:
	rm -rf build install log
