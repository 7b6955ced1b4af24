# Set-up is automatic: every target that needs the package installs it first.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
SCENARIO ?= headwind5
SWEEP ?= wind-resolution
ARGS ?=
# one pytest-xdist worker per core
TEST_WORKERS ?= auto

export OPENBLAS_NUM_THREADS ?= 1
export OMP_NUM_THREADS ?= 1
export MKL_NUM_THREADS ?= 1

.PHONY: install run test smoke sweep bench report lateral attribution attribution-cameras docs mutate clean

$(STAMP): pyproject.toml setup.py
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

run: $(STAMP)
	$(VENV)/bin/harness run scenarios/$(SCENARIO).yaml $(ARGS)

smoke: $(STAMP)
	$(VENV)/bin/harness run scenarios/smoke.yaml $(ARGS)

test: $(STAMP)
	$(PY) -m pytest -q -n $(TEST_WORKERS) $(ARGS)

sweep: $(STAMP)
	$(VENV)/bin/harness sweep scenarios/sweeps/$(SWEEP).yaml $(ARGS)

bench: $(STAMP)
	$(PY) -m pip install --quiet -e '.[test,bench]'
	$(PY) scripts/bench.py $(ARGS)
	$(PY) scripts/bench_env.py
	$(PY) scripts/realtime_load.py

report: $(STAMP)
	$(PY) scripts/make_report.py $(ARGS)
	$(PY) scripts/readme_results.py
	$(MAKE) lateral
	$(MAKE) attribution-cameras

# the lateral axis's studies (docs/lateral.md): the vision bounds' containment over banked,
# yawed and offset poses (with and without the horizon), headwind5 in strong turbulence with and
# without it, the true-state reference of both axes, and the crosswind scenario's point at nine
# crosswinds on the camera alone, with and without the horizon (about 15 minutes on 2 cores)
lateral: $(STAMP)
	$(PY) scripts/lateral_soundness.py --poses 20000 --out results/vision/lateral-soundness.json
	$(PY) scripts/lateral_soundness.py --poses 20000 --horizon --out results/vision/lateral-soundness-horizon.json
	$(PY) scripts/lateral_flare_soundness.py --poses 8000 --seed 20250601 --max-roll-deg 5 --max-yaw-deg 20 --hfov-deg 32 50 \
	    --out results/vision/lateral-flare-soundness.json
	$(PY) scripts/lateral_flare_roll_soundness.py --poses 3000 --seed 20250620 --out results/vision/flare-roll-soundness.json
	$(PY) scripts/horizon_soundness.py --poses 20000 --seed 20251225 --out results/vision/horizon-soundness.json
	$(PY) scripts/turbulence_horizon.py --workers 2 --out results/lateral/turbulence-horizon.json
	$(PY) scripts/lateral_reference.py --out results/lateral/reference-crosswind.json
	$(PY) scripts/reference_flight.py plan scenarios/sweeps/envelope-crosswind.yaml --set lateral.kind=vision \
	    --out results/lateral/reference-envelope-crosswind.csv
	rm -rf results/lateral/crosswind-family
	$(VENV)/bin/harness sweep scenarios/sweeps/crosswind-family.yaml --workers 2 --quiet --out results/lateral/crosswind-family
	rm -rf results/lateral/crosswind-family-no-horizon
	$(VENV)/bin/harness sweep scenarios/sweeps/crosswind-family.yaml --workers 2 --quiet --set camera.horizon=false \
	    --out results/lateral/crosswind-family-no-horizon

# which part of the landing lands the aircraft: every estimator x controller variant on the
# same points and seeds (16 arms of 60 runs: hours on 2 cores; ARGS="--arms ..." for some)
attribution: $(STAMP) attribution-cameras
	$(PY) scripts/attribution.py --workers 2 $(ARGS)

# two cameras: the four estimators with the shipped controller on the same points and seeds at
# 160x120 (60 points to 1,000 m, then 100 fresh ones to 500 m, and those 100 again at 640x480)
# and at 640x480 (100 more fresh points to 500 m); about 2 hours on 2 cores; then the docs' table
ATTRIBUTION_ESTIMATORS = quantized/shipped basic/shipped prior/shipped oracle/shipped
ATTRIBUTION_OUT = results/attribution
attribution-cameras: $(STAMP)
	rm -rf $(ATTRIBUTION_OUT)/160x120-to-1000m $(ATTRIBUTION_OUT)/160x120-to-500m \
	    $(ATTRIBUTION_OUT)/160x120-to-500m-flown-at-640x480 $(ATTRIBUTION_OUT)/640x480-to-500m
	$(PY) scripts/attribution.py --workers 2 --sweep scenarios/sweeps/attribution-coarse.yaml \
	    --out $(ATTRIBUTION_OUT)/160x120-to-1000m --arms $(ATTRIBUTION_ESTIMATORS)
	$(PY) scripts/attribution.py --workers 2 --sweep scenarios/sweeps/attribution-coarse-near.yaml \
	    --out $(ATTRIBUTION_OUT)/160x120-to-500m --arms $(ATTRIBUTION_ESTIMATORS) quantized/no-kalman basic/no-kalman
	$(PY) scripts/paired.py $(ATTRIBUTION_OUT)/160x120-to-500m/arms/quantized/no-kalman \
	    $(ATTRIBUTION_OUT)/160x120-to-500m/arms/basic/no-kalman --labels quantized basic \
	    --out $(ATTRIBUTION_OUT)/160x120-to-500m/no-kalman-quantized-vs-basic.md
	$(PY) scripts/attribution.py --workers 2 --sweep scenarios/sweeps/attribution-coarse-near.yaml \
	    --out $(ATTRIBUTION_OUT)/160x120-to-500m-flown-at-640x480 --arms $(ATTRIBUTION_ESTIMATORS) \
	    --set camera.width_px=640 --set camera.height_px=480 --where camera.width_px=160 --where camera.height_px=120
	$(PY) scripts/attribution.py --workers 2 --sweep scenarios/sweeps/attribution-near.yaml \
	    --out $(ATTRIBUTION_OUT)/640x480-to-500m --arms $(ATTRIBUTION_ESTIMATORS)
	$(PY) scripts/readme_results.py

# the documentation site, warnings as errors (mkdocs.yml: strict), into build/site/
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict

# Mutation testing (mutmut 3, configured in pyproject.toml [tool.mutmut]; outside
# `make test`). Default: the fixed sample of tests/MUTANTS.md, from a fresh
# ./mutants (about 30 min on 2 cores); MUTATE_ARGS=--all runs every mutant
# (hours), MUTATE_ARGS="harness.control.qp:1" one module.
MUTATE_ARGS ?=
mutate: $(STAMP)
	$(PY) -m pip install --quiet -e '.[test,mutate]'
	$(PY) scripts/mutate_sample.py --fresh $(MUTATE_ARGS)

clean:
	rm -rf $(VENV) build *.egg-info mutants
