# Karman — make targets. `make campaign` runs the main job, `make test` the whole suite.
SHELL := /bin/bash
PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
VEHICLE ?= vehicles/osu-karman.json

.PHONY: setup test lint format fly bench bench-opt validate-aero clean

setup: $(STAMP)

$(STAMP): pyproject.toml scripts/setup.sh
	@bash scripts/setup.sh "$(PY)" "$(VENV)"
	@touch $(STAMP)

test: setup
	@bash scripts/services.sh
	@$(BIN)/lint-imports --no-cache >/dev/null || $(BIN)/lint-imports --no-cache
	@$(BIN)/python -m pytest -q tests; rc=$$?; if [ $$rc -eq 5 ]; then echo "no tests collected"; exit 0; fi; exit $$rc

lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/lint-imports --no-cache
	$(BIN)/python scripts/import_cycles.py sim_core api worker db

format: setup
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

fly: setup
	$(BIN)/python -m sim_core fly $(VEHICLE) $(ARGS)

bench: setup
	$(BIN)/python bench/flight.py
	$(BIN)/python bench/montecarlo.py
	$(BIN)/python bench/setup_costs.py

validate-aero: setup
	$(BIN)/python scripts/validate_aero.py

bench-opt: setup
	$(BIN)/python bench/optimizers.py $(ARGS)

clean:
	rm -rf $(VENV) var/cache

# ---- the service (issue 8) --------------------------------------------------------------------
# make campaign [VEHICLE=...] [RUNS=1000] [SEED=2021] [KIND=monte_carlo|optimization] [METHOD=bayes]
#               [STOPPING=fixed|sequential|active_learning]
#               [BACKEND=embedded|redis-postgres] [KEEP=1] [REQUIRE=qualified]
.PHONY: campaign serve worker migrate bench-service

campaign: setup
	@$(if $(filter redis-postgres,$(BACKEND)),bash scripts/services.sh;) \
	VEHICLE="$(VEHICLE)" RUNS="$(RUNS)" SEED="$(SEED)" KIND="$(KIND)" STOPPING="$(STOPPING)" METHOD="$(METHOD)" \
	BACKEND="$(BACKEND)" KEEP="$(KEEP)" REQUIRE="$(REQUIRE)" \
	$(BIN)/python -m api.campaign_cli run

serve: setup
	@PORT="$(PORT)" $(BIN)/python -m api.campaign_cli serve

worker: setup
	@BEAT="$(BEAT)" CONCURRENCY="$(CONCURRENCY)" $(BIN)/python -m api.campaign_cli worker

migrate: setup
	@$(BIN)/python -m db.migrate

# make bench-service [RUNS=1000] [FULL=1: also the 4000-run campaign]
bench-service: setup
	@$(BIN)/python bench/service.py $(if $(RUNS),--runs $(RUNS)) $(if $(FULL),--full)

# ---- the dashboard (issue 9) ------------------------------------------------------------------
# make vendor [PLOTLY_VERSION=4.1.2]: re-fetch the chart library into api/static/vendor/ (npm only).
.PHONY: vendor

vendor:
	@PLOTLY_VERSION="$(PLOTLY_VERSION)" bash scripts/vendor.sh
