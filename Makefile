# suspension_ros: two commands do all the set-up (see README): `make demo`, `make test`.
# Every target keeps DDS on this machine; the test fixtures also pick a random ROS_DOMAIN_ID.
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
# The stamp changes whenever what gets installed changes, so a second run installs nothing.
STAMP := $(VENV)/.installed-$(shell cat requirements.txt constraints.txt setup.py | cksum | cut -d' ' -f1)
DEMO_DIR ?= out/demo

.PHONY: venv test demo clean constraints

venv: $(STAMP)

$(STAMP): requirements.txt constraints.txt setup.py
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -r requirements.txt -c constraints.txt
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	@rm -f $(VENV)/.installed-*
	@touch $@

test: venv
	$(BIN)/python -m pytest -q test

demo: venv
	$(BIN)/python -m suspension_ros.cli.demo --scenario config/quarter_car_bump.yaml --out $(DEMO_DIR)

constraints: venv
	(echo "# Every package of a working .venv, pinned (pip freeze); regenerate with 'make constraints'."; \
	 $(BIN)/python -m pip freeze --exclude-editable | grep -vi '^suspension') > constraints.txt

clean:
	rm -rf $(VENV) build install log out *.egg-info
