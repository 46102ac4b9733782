# Scale-formation CFD-DEM toolkit. Two commands do everything: `make dtb` and `make test`;
# both build what is missing first (`make setup`, cached outside the work tree).
SHELL := /bin/bash
PY    := /usr/bin/python3
CLEAN_ENV := env PATH=/usr/sbin:/usr/bin:/sbin:/bin
# pytest options, e.g. make test PYTEST_ARGS="-k skeleton"
PYTEST_ARGS ?=

.PHONY: setup plugin solver test dtb ssv bench-setup clean-runs

setup:
	@bash toolchain/setup.sh

# Fast paths after editing yade_plugin/ or coupling/ (each about a minute).
plugin:
	@bash toolchain/build_plugin.sh
solver:
	@bash toolchain/build_foam.sh

test: setup
	cd tests && $(CLEAN_ENV) $(PY) -m pytest -v -p no:cacheprovider $(PYTEST_ARGS)

dtb: setup
	@echo "make dtb: the DTB study arrives with issue 5; the toolchain is ready (bin/yade)." >&2; exit 2

ssv: setup
	@echo "make ssv: the SSV study is not implemented yet." >&2; exit 2

# Measures a first build from an empty cache and a plugin-only rebuild -> bench/setup_times.json
bench-setup:
	@bash bench/setup_times.sh

clean-runs:
	rm -rf runs
