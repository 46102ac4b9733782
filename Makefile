# Scale-formation CFD-DEM toolkit. Two commands do everything: `make dtb` and `make test`;
# both build what is missing first (`make setup`, cached outside the work tree).
SHELL := /bin/bash
PY    := /usr/bin/python3
# Debian's python3 (not a pyenv shim), the package importable from the repository root
CLEAN_ENV := env PATH=/usr/sbin:/usr/bin:/sbin:/bin PYTHONPATH=$(CURDIR)
# pytest options, e.g. make test PYTEST_ARGS="-k skeleton" (the 20 slowest are listed at the end: the suite must stay well under 30 min)
PYTEST_ARGS ?=
# make dtb CASE=I|II SCALE=default|large RESUME=0|1 [T_END=seconds] [NP=fluid ranks] [J=YADE threads]
#          [SET="contact.mu_r=0.1 numerics.injection_profile=flux"] (scene entries, validated)
CASE   ?= I
SCALE  ?= default
RESUME ?= 0
T_END  ?= 0
NP     ?= 1
J      ?= 1
SET    ?=
DTB_OUT = runs/dtb_case_$(CASE)_$(SCALE)

.PHONY: docs-tables test-fast setup plugin solver test dtb dtb-report dtb-calibrate ssv ssv-report bench-setup clean-runs

setup:
	@bash toolchain/setup.sh

# Fast paths after editing yade_plugin/ or coupling/ (each about a minute).
plugin:
	@bash toolchain/build_plugin.sh
solver:
	@bash toolchain/build_foam.sh

test: setup
	cd tests && $(CLEAN_ENV) $(PY) -m pytest -v -p no:cacheprovider --durations=20 $(PYTEST_ARGS)

# The edit loop's tier: every test not marked coupled (no YADE, no fluid solver; under 2 minutes)
test-fast: setup
	cd tests && $(CLEAN_ENV) $(PY) -m pytest -q -p no:cacheprovider -m "not coupled" --durations=10 $(PYTEST_ARGS)

# The run, then the report (the report alone: make dtb-report).
dtb: setup
	@test -f yade_scripts/scenes/dtb_case_$(CASE).toml || { echo "make dtb: CASE must be I or II (no yade_scripts/scenes/dtb_case_$(CASE).toml)" >&2; exit 2; }
	bin/yade -j$(J) -n -x yade_scripts/dtb.py scene=yade_scripts/scenes/dtb_case_$(CASE).toml scale=$(SCALE) \
	  out=$(DTB_OUT) resume=$(RESUME) t_end=$(T_END) n_procs=$(NP) $(SET)
	$(CLEAN_ENV) $(PY) postproc/dtb_report.py $(DTB_OUT)

dtb-report:
	$(CLEAN_ENV) $(PY) postproc/dtb_report.py $(DTB_OUT)

# make dtb-calibrate [CASE=I] [VALUES=10,30,...] [SEEDS=1,2,3]: the scene's [calibration] (resumes; a value is
# written to the scene only if its check meets the target) -> runs/dtb_calibrate_$(CASE)/report.md
VALUES ?=
SEEDS  ?=
dtb-calibrate: setup
	$(CLEAN_ENV) $(PY) yade_scripts/dtb_calibrate.py scene=yade_scripts/scenes/dtb_case_$(CASE).toml \
	  out=runs/dtb_calibrate_$(CASE) values=$(VALUES) seeds=$(SEEDS)

# make ssv SCALE=default|paper RESUME=0|1 [T_END=seconds] [NP=fluid ranks] [SET="fluid.flow_rate_unit=m3/h flow.model=realizableKE"]
SSV_OUT = runs/ssv_$(SCALE)

ssv: setup
	bin/yade -j$(J) -n -x yade_scripts/ssv.py scene=yade_scripts/scenes/ssv.toml scale=$(SCALE) \
	  out=$(SSV_OUT) resume=$(RESUME) t_end=$(T_END) n_procs=$(NP) $(SET)
	$(CLEAN_ENV) $(PY) postproc/ssv_report.py $(SSV_OUT)

ssv-report:
	$(CLEAN_ENV) $(PY) postproc/ssv_report.py $(SSV_OUT)

# The generated tables of docs/ (limits, the acceleration ladder, the tests): tests/test_docs.py fails when stale
docs-tables:
	$(CLEAN_ENV) $(PY) docs/make_tables.py

# Measures a first build from an empty cache and a plugin-only rebuild -> bench/setup_times.json
bench-setup:
	@bash bench/setup_times.sh

clean-runs:
	rm -rf runs
