# The robot binary: $(BUILD)/commap from firmware/main.cpp (the layer libraries leave every
# */main.cpp out), linked with the layers; built by `make` and by `make test` (the two-process
# test runs it).
COMMAP_MAIN := $(wildcard firmware/main.cpp)

$(BUILD)/commap: $(call objs,firmware/main.cpp) $(LAYER_LIBS)
	$(CXX) $(LDFLAGS) -o $@ $(call objs,firmware/main.cpp) $(LAYER_LIBS) $(PKG_LIBS)

all: $(if $(COMMAP_MAIN),$(BUILD)/commap)
test: $(if $(COMMAP_MAIN),$(BUILD)/commap)
