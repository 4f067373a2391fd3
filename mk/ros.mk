# The optional ROS 1 part (ros/README.md): nothing here is in `make`, `make test`, asan or fuzz;
# the firmware never links ROS.
#   make ros         generate the package's messages and services (genpy) into $(BUILD)/ros/python
#                    and build the test helpers $(BUILD)/ros/pose_listen and team_send
#   make ros-check   install the Debian ROS 1 packages it needs (as make test installs its own),
#                    then run ros/commap_ros/test/ros_check.py against a real rosmaster it starts
#                    on a free port (and stops): bridge, map server, bags, launch file
.PHONY: ros ros-check ros-deps

# Debian 12's ROS 1 (Noetic line), no ROS apt repository: the master and command-line tools,
# the Python client, the message types the nodes use, the generator for our own, bags.
ROS_DEB_PACKAGES := ros-core python3-rospy python3-rosmaster python3-roslaunch python3-rosbag \
                    python3-std-msgs python3-geometry-msgs python3-nav-msgs python3-visualization-msgs \
                    python3-tf2-ros python3-tf2-msgs python3-genpy python3-genmsg ros-std-msgs \
                    ros-geometry-msgs python3-diagnostic-msgs python3-numpy
# ROS's Python is Debian's; a python3 earlier on PATH (pyenv, a venv) has no rospy.
ROS_PYTHON := /usr/bin/python3
ROS_PKG    := ros/commap_ros
ROS_GEN    := $(BUILD)/ros/python/commap_ros
ROS_MSGS   := $(wildcard $(ROS_PKG)/msg/*.msg)
ROS_SRVS   := $(wildcard $(ROS_PKG)/srv/*.srv)
ROS_INCLUDES := -Icommap_ros:$(ROS_PKG)/msg -Istd_msgs:/usr/share/std_msgs/msg \
                -Igeometry_msgs:/usr/share/geometry_msgs/msg

ros-deps: $(BUILD)/.ros-deps
$(BUILD)/.ros-deps: mk/deps.sh mk/ros.mk
	@mkdir -p $(BUILD)
	@sh mk/deps.sh $(ROS_DEB_PACKAGES)
	@touch $@

# genpy writes one module per file and an __init__.py per folder; the package's own __init__
# joins the generated folder to ros/commap_ros/src/commap_ros (pkgutil.extend_path).
$(ROS_GEN)/.generated: $(ROS_MSGS) $(ROS_SRVS) mk/ros.mk | $(BUILD)/.ros-deps
	@rm -rf $(ROS_GEN) && mkdir -p $(ROS_GEN)/msg $(ROS_GEN)/srv
	$(ROS_PYTHON) /usr/lib/genpy/genmsg_py.py -p commap_ros $(ROS_INCLUDES) -o $(ROS_GEN)/msg $(ROS_MSGS)
	$(ROS_PYTHON) /usr/lib/genpy/genmsg_py.py --initpy -p commap_ros -o $(ROS_GEN)/msg
	$(ROS_PYTHON) /usr/lib/genpy/gensrv_py.py -p commap_ros $(ROS_INCLUDES) -o $(ROS_GEN)/srv $(ROS_SRVS)
	$(ROS_PYTHON) /usr/lib/genpy/gensrv_py.py --initpy -p commap_ros -o $(ROS_GEN)/srv
	@cp $(ROS_PKG)/src/commap_ros/__init__.py $(ROS_GEN)/__init__.py
	@touch $@

$(BUILD)/ros/pose_listen: $(ROS_PKG)/test/pose_listen.cpp $(BUILD)/libcommap_hal.a | $(BUILD)/.deps
	@mkdir -p $(@D)
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) $(PKG_CFLAGS) $(LDFLAGS) -o $@ $< $(BUILD)/libcommap_hal.a $(PKG_LIBS)

$(BUILD)/ros/team_send: $(ROS_PKG)/test/team_send.cpp $(LAYER_LIBS) | $(BUILD)/.deps
	@mkdir -p $(@D)
	$(CXX) $(CPPFLAGS) $(CXXFLAGS) $(PKG_CFLAGS) $(LDFLAGS) -o $@ $< $(LAYER_LIBS) $(PKG_LIBS)

ros: $(ROS_GEN)/.generated $(BUILD)/ros/pose_listen $(BUILD)/ros/team_send $(BUILD)/commap-map $(BUILD)/commap-team

ros-check: $(BUILD)/.deps $(BUILD)/.ros-deps ros $(BUILD)/commap-world
	@COMMAP_BUILD=$(abspath $(BUILD)) $(ROS_PYTHON) $(ROS_PKG)/test/ros_check.py
