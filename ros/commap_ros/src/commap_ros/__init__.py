# commap_ros: the Python side of commap's ROS 1 part. The generated message and service modules
# (commap_ros.msg, commap_ros.srv) live in the build tree's copy of this package; extend_path
# joins the two, as catkin's devel space does.
from pkgutil import extend_path
__path__ = extend_path(__path__, __name__)
