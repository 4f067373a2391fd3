# commap: top-level build. `make` builds everything into $(BUILD)/, `make test` runs every test,
# `make run` runs the main job. Sources are found by layout, so adding a file needs no edit here:
#   <layer>/**/*.cpp          -> $(BUILD)/libcommap_<layer>.a   (planning estimation hal firmware)
#   tools/<name>/*.cpp        -> $(BUILD)/<name>                (one command-line program each)
#   tests/<module>/*.cpp      -> $(BUILD)/tests/test_<module>   (GoogleTest, run by `make test`)
#   tools/bench/bench_*.cpp   -> $(BUILD)/bench/bench_*         (Google Benchmark, `make bench`)
#   tests/fuzz/fuzz_*.cpp     -> $(BUILD)-fuzz/fuzz_*            (libFuzzer, `make fuzz`)

BUILD    ?= build
ifeq ($(origin CXX),default)
CXX := g++
endif
OPT      ?= -O2
SAN      ?=
WARN     := -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Wformat=2 -Werror
# Eigen, FCL and friends are included as system headers so their warnings stay theirs. The
# flags are read when a recipe runs (not when the Makefile is parsed): the packages may only
# have been installed by the deps step of this same run.
PKGS     := eigen3 fcl ccd libpng yaml-cpp zlib libsodium
PKG_CFLAGS = $(filter-out -std=%,$(shell pkg-config --cflags $(PKGS) 2>/dev/null | sed 's/-I/-isystem /g'))
PKG_LIBS   = $(shell pkg-config --libs $(PKGS) 2>/dev/null)
CPPFLAGS := -I. -MMD -MP
CXXFLAGS := -std=c++20 $(OPT) -g $(WARN) $(SAN) -pthread
LDFLAGS  := $(SAN) -pthread

MAKEFLAGS += --no-builtin-rules
# Use both cores unless told otherwise.
ifeq ($(filter -j%,$(MAKEFLAGS)),)
MAKEFLAGS += -j$(shell nproc 2>/dev/null || echo 2)
endif
.DEFAULT_GOAL := all
.PHONY: all test run asan bench fuzz deps clean install-robot

# ---- Debian packages the build needs; installed with apt-get when missing -------------------
DEB_PACKAGES := g++ clang make pkg-config libeigen3-dev libfcl-dev libccd-dev libgtest-dev \
                libbenchmark-dev libpng-dev libyaml-cpp-dev libcli11-dev \
                libtomlplusplus-dev libclang-rt-14-dev zlib1g-dev libsodium-dev util-linux \
                glpk-utils parallel python3-scipy nlohmann-json3-dev
# nlohmann-json3-dev: the tools' JSON (tools/lib/json.hpp; header-only, in /usr/include, so no
# pkg-config entry in PKGS). glpk-utils: the tests solve the seed's MILP with glpsol to check the min-max assignment (no
# binary links it); parallel runs experiment grids; python3-scipy checks the experiment ANOVA.
deps: $(BUILD)/.deps
# Re-checked when the package list (this Makefile) changes; installed packages are skipped at once.
$(BUILD)/.deps: mk/deps.sh Makefile
	@mkdir -p $(BUILD)
	@sh mk/deps.sh $(DEB_PACKAGES)
	@touch $@

# ---- the layers (each depends only on those below it) ----------------------------------------
LAYERS   := firmware hal estimation planning
objs      = $(patsubst %.cpp,$(BUILD)/obj/%.o,$(1))
$(foreach l,$(LAYERS),$(eval SRCS_$(l) := $(filter-out %/main.cpp,$(shell find $(l) -name '*.cpp' 2>/dev/null | sort))))
LAYER_LIBS := $(foreach l,$(LAYERS),$(if $(SRCS_$(l)),$(BUILD)/libcommap_$(l).a))
# What only the tools share (drawing, CSV, JSON, command-line conventions): tools/lib/, linked
# before the layers into every program, test and fuzz target.
SRCS_tools := $(sort $(wildcard tools/lib/*.cpp))
TOOL_LIB   := $(if $(SRCS_tools),$(BUILD)/libcommap_tools.a)

define layer_lib
$(BUILD)/libcommap_$(1).a: $$(call objs,$$(SRCS_$(1)))
	@rm -f $$@
	ar rcs $$@ $$^
endef
$(foreach l,$(LAYERS),$(if $(SRCS_$(l)),$(eval $(call layer_lib,$(l)))))
$(if $(SRCS_tools),$(eval $(call layer_lib,tools)))

$(BUILD)/obj/%.o: %.cpp | $(BUILD)/.deps
	@mkdir -p $(@D)
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) $(PKG_CFLAGS) -c $< -o $@

# ---- programs, tests, benchmarks -------------------------------------------------------------
TOOLS   := $(filter-out bench scripts lib,$(notdir $(patsubst %/,%,$(dir $(wildcard tools/*/*.cpp)))))
TOOLS   := $(sort $(TOOLS))
TEST_MODULES := $(sort $(filter-out support fuzz,$(notdir $(patsubst %/,%,$(dir $(wildcard tests/*/*.cpp))))))
BENCHES := $(basename $(notdir $(wildcard tools/bench/bench_*.cpp)))
TEST_SUPPORT := $(wildcard tests/support/*.cpp)

# TOOL_LIBS_<name> (set in mk/*.mk): archives one program links besides the layers, e.g.
# mk/sitl.mk's commap-sim parts for commap-sitl.
define tool_rule
$(BUILD)/$(1): $$(call objs,$$(wildcard tools/$(1)/*.cpp)) $(TOOL_LIB) $(LAYER_LIBS)
	$(CXX) $(LDFLAGS) -o $$@ $$(call objs,$$(wildcard tools/$(1)/*.cpp)) $$(TOOL_LIBS_$(1)) $(TOOL_LIB) $(LAYER_LIBS) $$(PKG_LIBS)
endef
$(foreach t,$(TOOLS),$(eval $(call tool_rule,$(t))))

# TEST_LIBS_<module> (set in mk/*.mk): archives one test binary links besides the layers, e.g.
# mk/sim.mk's libcommap_sim.a for tests/tools.
define test_rule
$(BUILD)/tests/test_$(1): $$(call objs,$$(wildcard tests/$(1)/*.cpp) $(TEST_SUPPORT)) $(TOOL_LIB) $(LAYER_LIBS)
	@mkdir -p $$(@D)
	$(CXX) $(LDFLAGS) -o $$@ $$(call objs,$$(wildcard tests/$(1)/*.cpp) $(TEST_SUPPORT)) $$(TEST_LIBS_$(1)) $(TOOL_LIB) $(LAYER_LIBS) $$(PKG_LIBS) -lgtest_main -lgtest
endef
$(foreach t,$(TEST_MODULES),$(eval $(call test_rule,$(t))))

define bench_rule
$(BUILD)/bench/$(1): $$(call objs,tools/bench/$(1).cpp) $(LAYER_LIBS)
	@mkdir -p $$(@D)
	$(CXX) $(LDFLAGS) -o $$@ $$(call objs,tools/bench/$(1).cpp) $(TOOL_LIB) $(LAYER_LIBS) $$(PKG_LIBS) -lbenchmark
endef
$(foreach b,$(BENCHES),$(eval $(call bench_rule,$(b))))

ALL_TOOLS   := $(addprefix $(BUILD)/,$(TOOLS))
ALL_TESTS   := $(addprefix $(BUILD)/tests/test_,$(TEST_MODULES))
ALL_BENCHES := $(addprefix $(BUILD)/bench/,$(BENCHES))

all: $(BUILD)/.deps $(ALL_TOOLS) $(ALL_TESTS) $(ALL_BENCHES)

# Every test binary runs, even after a failure; the last line counts them.
test: $(BUILD)/.deps $(ALL_TOOLS) $(ALL_TESTS)
	@sh mk/run_tests.sh $(ALL_TESTS)

# Benchmarks run pinned to one core (the targets are stated for one core of a 2-core machine).
bench: $(BUILD)/.deps $(ALL_BENCHES)
	@for b in $(ALL_BENCHES); do echo "== $$b"; taskset -c 0 $$b || exit 1; done

# The tests again under AddressSanitizer and UndefinedBehaviorSanitizer, in a build of their own.
# -O2, as the tested build: the sanitizers check the code that ships.
asan:
	$(MAKE) BUILD=build-asan OPT=-O2 \
	  SAN="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" test

clean:
	rm -rf build build-asan build-fuzz build-clang out

-include mk/*.mk
-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)
