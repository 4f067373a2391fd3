# commap-sitl (tools/commap-sitl): the real robot binary on the bench, N `commap` processes against
# Kobuki emulators on ptys and the simulated world's signal, in real time (tools/README.md).
#   make sitl    4 robots, PM, the office, 3 minutes; outputs in out/sitl/robot-ID/ and
#                out/sitl/trajectories.png. SITL_ROBOTS, SITL_STRATEGY (pm, rm, rand), SITL_MINUTES,
#                SITL_ENV, SITL_SIGNAL (presets or key=value, space-separated), SITL_ARGS (more
#                commap-sitl flags, e.g. "--kill 1@1.5") from the environment or the command line.
# It shares commap-sim's world, mission configs and pictures: the simulator's parts are linked in.
TOOL_LIBS_commap-sitl := $(BUILD)/obj/tools/commap-sim/simulation.o $(SIM_LIB)
$(BUILD)/commap-sitl: $(TOOL_LIBS_commap-sitl)

SITL_ROBOTS   ?= 4
SITL_STRATEGY ?= pm
SITL_MINUTES  ?= 3
SITL_ENV      ?= office
SITL_SIGNAL   ?=
SITL_ARGS     ?=
SITL_OUT      ?= out/sitl

.PHONY: sitl
sitl: $(BUILD)/.deps $(BUILD)/commap $(BUILD)/commap-sitl
	$(BUILD)/commap-sitl --robots $(SITL_ROBOTS) --strategy $(SITL_STRATEGY) --minutes $(SITL_MINUTES) \
	  --env $(SITL_ENV) $(foreach s,$(SITL_SIGNAL),--signal $(s)) --out $(SITL_OUT) $(SITL_ARGS)
