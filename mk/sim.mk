# commap-sim (tools/commap-sim): the multi-robot simulator.
#   Its parts (the world, the boards, the merged map and its metrics, the outputs, the command
#   line, and the lockstep loop over firmware::Node in simulation.cpp) are linked into
#   tests/tools as well as into the program, which the Makefile's generic tool rule builds.
#   make run-sim   the simulator alone, as make run runs it (4 robots, PM, office, 30 minutes)
#                  into out/sim (mk/run.mk).

SIM_NODE_SRCS := tools/commap-sim/main.cpp tools/commap-sim/simulation.cpp
SIM_LIB_SRCS  := $(filter-out $(SIM_NODE_SRCS),$(sort $(wildcard tools/commap-sim/*.cpp)))
SIM_LIB       := $(BUILD)/libcommap_sim.a

$(SIM_LIB): $(call objs,$(SIM_LIB_SRCS))
	@rm -f $@
	ar rcs $@ $^

TEST_LIBS_tools := $(BUILD)/obj/tools/commap-sim/simulation.o $(SIM_LIB)
$(BUILD)/tests/test_tools: $(TEST_LIBS_tools)

.PHONY: run-sim
SIM_RUN_OUT ?= out/sim
run-sim: $(BUILD)/.deps $(BUILD)/commap-sim
	$(BUILD)/commap-sim --env office --robots 4 --strategy pm --minutes 30 --seed 1 --out $(SIM_RUN_OUT)
	@echo "make run-sim: pictures in $(SIM_RUN_OUT)/metrics.png (RMSE and mean std over time) and"
	@echo "  $(SIM_RUN_OUT)/map.png (the team's merged map with every robot's trajectory);"
	@echo "  $(SIM_RUN_OUT)/metrics.csv, $(SIM_RUN_OUT)/summary.json, $(SIM_RUN_OUT)/map.cmap"
