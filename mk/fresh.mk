# `make fresh-check`: the README's first command on a machine without the packages, for real.
# As root: removes the -dev packages of DEB_PACKAGES, clones HEAD into a scratch folder, runs
# `make test` there once (which must install them and pass in the same run), then reinstalls
# whatever the removal took. FRESH_TARGET=run (or all) checks another first command.
FRESH_TARGET ?= test
.PHONY: fresh-check
fresh-check:
	@sh mk/fresh_check.sh $(FRESH_TARGET) $(DEB_PACKAGES)
