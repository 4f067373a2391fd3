# `make run`: the main job, the simulator (tools/commap-sim): 4 robots, PM, the office map, 30
# minutes of mission, into out/sim (metrics.csv, summary.json, map.cmap, metrics.png, map.png).
# Before it, the cheap world pictures: the shipped environments, the simulated signal from a
# default source in each and their statistics (out/world-info.txt). (The communication map
# fitted to 2000 sampled readings that make run drew before the simulator existed is
# `commap-world sample` then `commap-map fit` and `render`, tools/README.md.) `make envs`
# regenerates planning/envs from the generators (the environments test checks that the
# committed files equal their output).
.PHONY: run envs

RUN_OUT ?= out
# Default sources: the middle of the office's lower corridor, the middle of the cluttered field.
RUN_SOURCE_office := 40,10.5
RUN_SOURCE_cluttered := 40,15

run: $(BUILD)/.deps $(BUILD)/commap-world $(BUILD)/commap-sim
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
	$(BUILD)/commap-sim --env office --robots 4 --strategy pm --minutes 30 --seed 1 --out $(RUN_OUT)/sim
	@echo "make run: the simulated mission (4 robots, PM, office, 30 minutes) in $(RUN_OUT)/sim/:"
	@echo "  pictures $(RUN_OUT)/sim/metrics.png (RMSE and mean std of the team's merged map over time) and"
	@echo "  $(RUN_OUT)/sim/map.png (the merged map's mean from the team's start with every robot's trajectory);"
	@echo "  $(RUN_OUT)/sim/metrics.csv, summary.json, map.cmap; the environments in $(RUN_OUT)/office.png,"
	@echo "  $(RUN_OUT)/cluttered.png and their signal in $(RUN_OUT)/office-signal.png, $(RUN_OUT)/cluttered-signal.png"

envs: $(BUILD)/.deps $(BUILD)/commap-world
	$(BUILD)/commap-world generate --env office -o planning/envs/office.yaml
	$(BUILD)/commap-world generate --env cluttered -o planning/envs/cluttered.yaml
