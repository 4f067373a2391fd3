# Where the pieces the nodes need are found on a checkout: the generated messages (make ros)
# and the commap-map binary, both under the build folder unless the environment says otherwise.
import os
import shutil

_HERE = os.path.dirname(os.path.realpath(__file__))
REPO = os.path.normpath(os.path.join(_HERE, '..', '..', '..', '..'))


def build_dir():
    return os.environ.get('COMMAP_BUILD', os.path.join(REPO, 'build'))


def generated_python():
    """The folder that holds the generated commap_ros.msg and commap_ros.srv."""
    return os.path.join(build_dir(), 'ros', 'python')


def commap_map_binary():
    """The commap-map program: the build folder's, else the one on PATH (make install-robot)."""
    built = os.path.join(build_dir(), 'commap-map')
    if os.access(built, os.X_OK):
        return built
    return shutil.which('commap-map') or built
