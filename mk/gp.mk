# Communication-map benchmarks beyond Google Benchmark (owned by estimation/):
#   make compare        commap's sparse GP against scikit-learn's exact GaussianProcessRegressor
#                       on 1000 and 2000 simulated readings (installs Debian's python3-sklearn;
#                       the exact fit of 2000 readings takes several minutes)
#                       (COMPARE_ARGS="--reuse-sklearn 1" reuses its cached fit for identical data)
#   make compare-numpy  on make compare's cached data and at scikit-learn's hyperparameters (run
#                       make compare first): the exact GP with the reciprocal kernel, and the
#                       sparse isotropic posterior with k-means, greedy and random inducing pairs
#   make compare-means  which prior mean (constant, path-loss, map-aware) predicts best
#   make quality        the map on the realistic test signal, every environment side by side
#                       (map-aware, no map, constant; 1000 and 5400 readings; scikit-learn's
#                       exact GP on 1000 with QUALITY_ARGS=--sklearn, on the path-loss +
#                       walls mean with --sklearn-map, the shadowing floor with --floor):
#                       estimation/README.md
# Both are benchmarks, not tests; they write their data under out/ and print markdown tables.
# Debian's own python3 is used (the one python3-sklearn installs into), pinned to core 0.
GP_PYTHON ?= /usr/bin/python3
GP_COMPARE_PACKAGES := python3 python3-sklearn
.PHONY: compare compare-numpy compare-means quality

compare: $(BUILD)/.deps $(BUILD)/commap-map $(BUILD)/commap-world
	@sh mk/deps.sh $(GP_COMPARE_PACKAGES)
	taskset -c 0 $(GP_PYTHON) tools/scripts/compare_sklearn.py --build $(BUILD) --out out/compare_sklearn $(COMPARE_ARGS)

compare-numpy: $(BUILD)/.deps
	@sh mk/deps.sh $(GP_COMPARE_PACKAGES)
	taskset -c 0 $(GP_PYTHON) tools/scripts/compare_numpy.py --out out/compare_sklearn

compare-means: $(BUILD)/.deps $(BUILD)/commap-map $(BUILD)/commap-world
	@sh mk/deps.sh python3
	taskset -c 0 $(GP_PYTHON) tools/scripts/compare_means.py --build $(BUILD) --out out/compare_means

quality: $(BUILD)/.deps $(BUILD)/commap-map $(BUILD)/commap-world
	@sh mk/deps.sh $(GP_COMPARE_PACKAGES)
	taskset -c 0 $(GP_PYTHON) tools/scripts/quality_table.py --build $(BUILD) --out out/quality $(QUALITY_ARGS)
