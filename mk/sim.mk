# commap-sim (tools/commap-sim): the multi-robot simulator.
#   The parts that need no linked Node (the world, the boards, the merged map and its metrics,
#   the outputs, the command line) form $(BUILD)/libcommap_sim.a, which tests/tools links, so
#   they are built and unit-tested whatever the state of the firmware.
#   The program itself (main.cpp and simulation.cpp, the lockstep loop over firmware::Node) is
#   built by the Makefile's generic tool rule only once firmware/node.cpp exists (the Makefile
#   leaves commap-sim out of TOOLS until then); from that day on simulation.o is linked into
#   tests/tools too and the in-process mission tests (tests/tools/commap_sim_mission_test.cpp)
#   are compiled in instead of skipped.
#   make run-sim   the simulator alone, as make run runs it (4 robots, PM, office, 30 minutes)
#                  into out/sim; exists once the program links (mk/run.mk).

SIM_NODE_SRCS := tools/commap-sim/main.cpp tools/commap-sim/simulation.cpp
SIM_LIB_SRCS  := $(filter-out $(SIM_NODE_SRCS),$(sort $(wildcard tools/commap-sim/*.cpp)))
SIM_LIB       := $(BUILD)/libcommap_sim.a
SIM_HAVE_NODE := $(wildcard firmware/node.cpp)

$(SIM_LIB): $(call objs,$(SIM_LIB_SRCS))
	@rm -f $@
	ar rcs $@ $^

TEST_LIBS_tools := $(if $(SIM_HAVE_NODE),$(BUILD)/obj/tools/commap-sim/simulation.o) $(SIM_LIB)
$(BUILD)/tests/test_tools: $(TEST_LIBS_tools)

ifneq ($(SIM_HAVE_NODE),)
# The mission tests are compiled in once there is a Node to link (and again when it first lands).
$(BUILD)/obj/tests/tools/commap_sim_mission_test.o: CPPFLAGS += -DCOMMAP_SIM_HAVE_NODE=1
$(BUILD)/obj/tests/tools/commap_sim_mission_test.o: firmware/node.cpp

.PHONY: run-sim
SIM_RUN_OUT ?= out/sim
run-sim: $(BUILD)/.deps $(BUILD)/commap-sim
	$(BUILD)/commap-sim --env office --robots 4 --strategy pm --minutes 30 --seed 1 --out $(SIM_RUN_OUT)
	@echo "make run-sim: pictures in $(SIM_RUN_OUT)/metrics.png (RMSE and mean std over time) and"
	@echo "  $(SIM_RUN_OUT)/map.png (the team's merged map with every robot's trajectory);"
	@echo "  $(SIM_RUN_OUT)/metrics.csv, $(SIM_RUN_OUT)/summary.json, $(SIM_RUN_OUT)/map.cmap"
endif
