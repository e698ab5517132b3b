# agile_cell: the two commands of the README.
#   make demo [TRIAL=config/trials/default.yaml] [OUT=output] [GUI=1] [ARGS='name:=value ...']
#   make test
SHELL := /bin/bash
ROOT  := $(abspath $(dir $(lastword $(MAKEFILE_LIST))))
TRIAL ?= config/trials/default.yaml
OUT   ?= output
GUI   ?= 0
ARGS  ?=
ENV   := source $(ROOT)/setup.bash &&

.PHONY: demo test bootstrap unit rostest clean

bootstrap:
	@$(ROOT)/scripts/bootstrap.sh

demo: bootstrap
	@$(ENV) $(ROOT)/scripts/run_demo.sh "$(TRIAL)" "$(OUT)" "$(GUI)" true 1.0 $(ARGS)

test: bootstrap
	@$(ENV) $(ROOT)/scripts/run_tests.sh

unit: bootstrap
	@$(ENV) cd $(ROOT) && python -m pytest -q test/unit

rostest: bootstrap
	@$(ENV) $(ROOT)/scripts/run_tests.sh --rostest-only

clean:
	rm -rf "$$($(ROOT)/scripts/workspace_path.sh)" $(ROOT)/output $(ROOT)/test-results
