# The robot binary: $(BUILD)/commap from firmware/main.cpp (the layer libraries leave every
# */main.cpp out), linked with the layers. It is part of `make` only once firmware/node.cpp
# exists: until the Node is implemented, main.cpp cannot link, and the build must not fail.
COMMAP_MAIN := $(wildcard firmware/main.cpp)
COMMAP_READY := $(and $(COMMAP_MAIN),$(wildcard firmware/node.cpp))

$(BUILD)/commap: $(call objs,firmware/main.cpp) $(LAYER_LIBS)
	$(CXX) $(LDFLAGS) -o $@ $(call objs,firmware/main.cpp) $(LAYER_LIBS) $(PKG_LIBS)

all: $(if $(COMMAP_READY),$(BUILD)/commap)
# The two-process test (tests/tools/commap_two_process_test.cpp) runs the robot binary itself.
test: $(if $(COMMAP_READY),$(BUILD)/commap)
