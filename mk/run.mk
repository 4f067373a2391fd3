# `make run`: the main job until the simulator exists. Builds commap-world and writes to out/
# pictures of the shipped environments, the simulated signal from a default source in each, and
# their statistics (out/world-info.txt). `make envs` regenerates planning/envs from the
# generators (the environments test checks that the committed files equal their output).
.PHONY: run envs

RUN_OUT ?= out
# Default sources: the middle of the office's lower corridor, the middle of the cluttered field.
RUN_SOURCE_office := 40,10.5
RUN_SOURCE_cluttered := 40,15

run: $(BUILD)/.deps $(BUILD)/commap-world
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
	@echo "make run: the maps in $(RUN_OUT)/office.png and $(RUN_OUT)/cluttered.png, the simulated signal from"
	@echo "  ($(RUN_SOURCE_office)) in $(RUN_OUT)/office-signal.png and from ($(RUN_SOURCE_cluttered)) in $(RUN_OUT)/cluttered-signal.png"

envs: $(BUILD)/.deps $(BUILD)/commap-world
	$(BUILD)/commap-world generate --env office -o planning/envs/office.yaml
	$(BUILD)/commap-world generate --env cluttered -o planning/envs/cluttered.yaml
