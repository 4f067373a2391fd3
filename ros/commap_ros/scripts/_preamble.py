# Put the package's modules and its generated messages on sys.path (a checkout has no catkin
# devel space); every script of this package runs this first.
import os
import sys

_src = os.path.join(os.path.dirname(os.path.realpath(__file__)), '..', 'src')
sys.path.insert(0, os.path.normpath(_src))
from commap_ros import paths  # noqa: E402
sys.path.insert(0, paths.generated_python())
import commap_ros  # noqa: E402
import pkgutil  # noqa: E402
commap_ros.__path__ = pkgutil.extend_path(commap_ros.__path__, 'commap_ros')
