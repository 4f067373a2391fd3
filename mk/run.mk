# Note (commap-sim): the simulator (tools/commap-sim, mk/sim.mk) becomes the main job once it
# links, i.e. once firmware/node.cpp exists: `make run-sim` runs it then (4 robots, PM, office,
# 30 minutes into out/sim). `make run` is to switch to it (keeping the cheap world pictures)
# when it has run for real; until then it stays as below.
# `make run`: the main job until the simulator exists. Builds commap-world and commap-map and
# writes to out/ pictures of the shipped environments, the simulated signal from a default
# source in each, their statistics (out/world-info.txt), and the communication map fitted to
# 2000 simulated office readings (out/office-map.png with the default map-aware mean,
# out/office-map-constant.png with the seed's constant mean, whose std shows where the data are). `make envs` regenerates planning/envs from the
# generators (the environments test checks that the committed files equal their output).
.PHONY: run envs

RUN_OUT ?= out
# Default sources: the middle of the office's lower corridor, the middle of the cluttered field.
RUN_SOURCE_office := 40,10.5
RUN_SOURCE_cluttered := 40,15

run: $(BUILD)/.deps $(BUILD)/commap-world $(BUILD)/commap-map
	@mkdir -p $(RUN_OUT)
	@rm -f $(RUN_OUT)/world-info.txt
	@set -e; for env in office cluttered; do \
	  $(BUILD)/commap-world render --env $$env -o $(RUN_OUT)/$$env.png; \
	  src=$$(case $$env in office) echo $(RUN_SOURCE_office);; *) echo $(RUN_SOURCE_cluttered);; esac); \
	  $(BUILD)/commap-world render --env $$env --source $$src -o $(RUN_OUT)/$$env-signal.png; \
	  $(BUILD)/commap-world info --env $$env >> $(RUN_OUT)/world-info.txt; \
	  echo >> $(RUN_OUT)/world-info.txt; \
	done
	@echo "wrote $(RUN_OUT)/world-info.txt (size, free area, components, wall statistics of both environments)"
	$(BUILD)/commap-world sample --env office --pairs 2000 --robots 6 --seed 1 -o $(RUN_OUT)/office-readings.csv
	$(BUILD)/commap-map fit --data $(RUN_OUT)/office-readings.csv --env office -o $(RUN_OUT)/office.cmap
	$(BUILD)/commap-map render $(RUN_OUT)/office.cmap --env office --source $(RUN_SOURCE_office) -o $(RUN_OUT)/office-map.png
	$(BUILD)/commap-map fit --data $(RUN_OUT)/office-readings.csv --env office --mean constant -o $(RUN_OUT)/office-constant.cmap
	$(BUILD)/commap-map render $(RUN_OUT)/office-constant.cmap --env office --source $(RUN_SOURCE_office) -o $(RUN_OUT)/office-map-constant.png
	@echo "make run: the maps in $(RUN_OUT)/office.png and $(RUN_OUT)/cluttered.png, the simulated signal from"
	@echo "  ($(RUN_SOURCE_office)) in $(RUN_OUT)/office-signal.png and from ($(RUN_SOURCE_cluttered)) in $(RUN_OUT)/cluttered-signal.png,"
	@echo "  the communication map fitted to 2000 office readings, mean and std from ($(RUN_SOURCE_office)), in"
	@echo "  $(RUN_OUT)/office-map.png (map-aware mean) and $(RUN_OUT)/office-map-constant.png (constant mean)"

envs: $(BUILD)/.deps $(BUILD)/commap-world
	$(BUILD)/commap-world generate --env office -o planning/envs/office.yaml
	$(BUILD)/commap-world generate --env cluttered -o planning/envs/cluttered.yaml
