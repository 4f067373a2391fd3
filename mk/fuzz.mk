# Fuzzing: every tests/fuzz/fuzz_<name>.cpp is a libFuzzer target (LLVMFuzzerTestOneInput),
# built with clang++ under AddressSanitizer and UndefinedBehaviorSanitizer into $(FUZZ_BUILD)/.
#   make fuzz         builds all targets and runs each for FUZZ_RUNS inputs (default 1,000,000)
#                     from its seed corpus tests/fuzz/corpus/<name>/; fails on the first crash
#   make fuzz-smoke   builds all targets and runs each over its seed corpus only (CI-friendly)
#   make fuzz-build   builds them only
# Options: FUZZ_RUNS=N, FUZZ_TARGETS="fuzz_a fuzz_b" (default: every target), FUZZ_BUILD=dir.
# The committed corpus is copied to $(FUZZ_BUILD)/corpus/<name>/ first, so the inputs libFuzzer
# adds never land in the tree; logs go to $(FUZZ_BUILD)/logs/, crash inputs to
# $(FUZZ_BUILD)/artifacts/. New targets are picked up by their file name alone.

FUZZ_BUILD   ?= $(BUILD)-fuzz
FUZZ_CXX     ?= clang++
FUZZ_RUNS    ?= 1000000
FUZZ_SAN     := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
FUZZ_CXXFLAGS = -std=c++20 -O1 -g $(WARN) $(FUZZ_SAN) -pthread
FUZZ_ALL     := $(basename $(notdir $(wildcard tests/fuzz/fuzz_*.cpp)))
FUZZ_TARGETS ?= $(FUZZ_ALL)
FUZZ_BINS     = $(addprefix $(FUZZ_BUILD)/,$(FUZZ_TARGETS))
fuzz_objs     = $(patsubst %.cpp,$(FUZZ_BUILD)/obj/%.o,$(1))
FUZZ_LIBS    := $(foreach l,tools $(LAYERS),$(if $(SRCS_$(l)),$(FUZZ_BUILD)/libcommap_$(l).a))

.PHONY: fuzz fuzz-smoke fuzz-build

# Layer sources: instrumented for coverage (fuzzer-no-link) but without libFuzzer's main.
$(FUZZ_BUILD)/obj/%.o: %.cpp | $(BUILD)/.deps
	@mkdir -p $(@D)
	$(FUZZ_CXX) $(CPPFLAGS) $(FUZZ_CXXFLAGS) -fsanitize=fuzzer-no-link $(PKG_CFLAGS) -c $< -o $@

define fuzz_layer_lib
$(FUZZ_BUILD)/libcommap_$(1).a: $$(call fuzz_objs,$$(SRCS_$(1)))
	@rm -f $$@
	ar rcs $$@ $$^
endef
$(foreach l,tools $(LAYERS),$(if $(SRCS_$(l)),$(eval $(call fuzz_layer_lib,$(l)))))

$(FUZZ_BUILD)/fuzz_%: $(FUZZ_BUILD)/obj/tests/fuzz/fuzz_%.o $(FUZZ_LIBS)
	$(FUZZ_CXX) $(FUZZ_SAN) -fsanitize=fuzzer -pthread -o $@ $< $(FUZZ_LIBS) $(PKG_LIBS)

# The targets' own objects are intermediate to make's pattern chain; keep them.
.SECONDARY: $(call fuzz_objs,$(wildcard tests/fuzz/fuzz_*.cpp))

fuzz-build: $(FUZZ_BINS)

# One target at a time (two cores are shared); a crash stops the loop with libFuzzer's status.
# The last lines of each log are libFuzzer's own count ("Done N runs in S second(s)").
fuzz: $(FUZZ_BINS)
	@mkdir -p $(FUZZ_BUILD)/logs $(FUZZ_BUILD)/artifacts
	@for t in $(FUZZ_TARGETS); do \
	  rm -rf $(FUZZ_BUILD)/corpus/$$t; mkdir -p $(FUZZ_BUILD)/corpus/$$t; \
	  if [ -d tests/fuzz/corpus/$${t#fuzz_} ]; then cp -R tests/fuzz/corpus/$${t#fuzz_}/. $(FUZZ_BUILD)/corpus/$$t/; fi; \
	  echo "== $$t: $(FUZZ_RUNS) runs"; \
	  $(FUZZ_BUILD)/$$t -runs=$(FUZZ_RUNS) -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
	    -artifact_prefix=$(FUZZ_BUILD)/artifacts/$$t- $(FUZZ_BUILD)/corpus/$$t \
	    > $(FUZZ_BUILD)/logs/$$t.log 2>&1; rc=$$?; \
	  grep -E '^Done [0-9]+ runs|^stat::number_of_executed_units' $(FUZZ_BUILD)/logs/$$t.log | sed "s/^/   $$t: /"; \
	  if [ $$rc -ne 0 ]; then echo "FAILED: $$t (exit $$rc); see $(FUZZ_BUILD)/logs/$$t.log"; \
	    tail -n 40 $(FUZZ_BUILD)/logs/$$t.log; exit 1; fi; \
	done; echo "fuzz: all $(words $(FUZZ_TARGETS)) targets passed $(FUZZ_RUNS) runs"

# Seed corpus only (-runs=0 executes every corpus input once and stops).
fuzz-smoke: $(FUZZ_BINS)
	@mkdir -p $(FUZZ_BUILD)/logs $(FUZZ_BUILD)/artifacts
	@for t in $(FUZZ_TARGETS); do \
	  rm -rf $(FUZZ_BUILD)/corpus/$$t; mkdir -p $(FUZZ_BUILD)/corpus/$$t; \
	  if [ -d tests/fuzz/corpus/$${t#fuzz_} ]; then cp -R tests/fuzz/corpus/$${t#fuzz_}/. $(FUZZ_BUILD)/corpus/$$t/; fi; \
	  $(FUZZ_BUILD)/$$t -runs=0 -timeout=10 -artifact_prefix=$(FUZZ_BUILD)/artifacts/$$t- \
	    $(FUZZ_BUILD)/corpus/$$t > $(FUZZ_BUILD)/logs/$$t.smoke.log 2>&1 || { \
	    echo "FAILED: $$t on its seed corpus; see $(FUZZ_BUILD)/logs/$$t.smoke.log"; \
	    tail -n 40 $(FUZZ_BUILD)/logs/$$t.smoke.log; exit 1; }; \
	  echo "ok  $$t ($$(ls $(FUZZ_BUILD)/corpus/$$t | wc -l) seed inputs)"; \
	done

-include $(shell find $(FUZZ_BUILD)/obj -name '*.d' 2>/dev/null)
