# The pose bridge's checks and conversion, apart from rospy: a localiser's pose (AMCL's
# PoseWithCovarianceStamped or a tf lookup) becomes the firmware's 92-byte pose datagram
# (README.md, "External pose datagram") or a named reason it is not sent.
import math
import struct
import zlib

# Reasons a pose is not sent; each is counted and logged by the node.
REASONS = ('frame', 'not_finite', 'stale', 'future', 'bad_covariance', 'covariance_too_large', 'bad_quaternion')


def encode_datagram(robot, stamp_ns, x, y, yaw, cov):
    """The datagram as hal/pose/pose_datagram.hpp lays it out (cov: xx, xy, xyaw, yy, yyaw, yawyaw)."""
    b = struct.pack('<4sBBHq3d6d', b'CMPO', 1, 0, robot, stamp_ns, x, y, yaw, *cov)
    return b + struct.pack('<I', zlib.crc32(b))


def planar_covariance(c6):
    """(x, y, yaw) upper triangle from ROS's row-major 6x6 over (x, y, z, roll, pitch, yaw)."""
    return (c6[0], c6[1], c6[5], c6[7], c6[11], c6[35])


def yaw_of(qx, qy, qz, qw):
    """Yaw of a unit quaternion (ZYX convention, as tf's getYaw); None when it is not one."""
    n = qx * qx + qy * qy + qz * qz + qw * qw
    if not math.isfinite(n) or abs(n - 1.0) > 1e-3:
        return None
    return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def strip_frame(f):
    return f[1:] if f.startswith('/') else f


class Limits:
    def __init__(self, map_frame='map', max_age_s=0.5, max_future_s=0.05, max_position_sd_m=2.0, max_yaw_sd_rad=1.0):
        self.map_frame = strip_frame(map_frame)
        self.max_age_s = max_age_s
        self.max_future_s = max_future_s
        self.max_position_sd_m = max_position_sd_m
        self.max_yaw_sd_rad = max_yaw_sd_rad


def check_covariance(cov, limits):
    """None, or why the (x, y, yaw) covariance is refused."""
    xx, xy, xt, yy, yt, tt = cov
    if xx < 0 or yy < 0 or tt < 0:
        return 'bad_covariance', 'a variance is negative'
    # The firmware's parser refuses what is not a covariance (hal/pose/pose_datagram.cpp): every
    # 2x2 principal minor must be non-negative.
    if xy * xy > xx * yy or xt * xt > xx * tt or yt * yt > yy * tt:
        return 'bad_covariance', 'not a covariance matrix (|cov_ij|^2 > var_i var_j)'
    if math.sqrt(max(xx, yy)) > limits.max_position_sd_m:
        return 'covariance_too_large', 'position sd %.3g m is over the limit %.3g m (localisation lost?)' % (
            math.sqrt(max(xx, yy)), limits.max_position_sd_m)
    if math.sqrt(tt) > limits.max_yaw_sd_rad:
        return 'covariance_too_large', 'yaw sd %.3g rad is over the limit %.3g rad' % (math.sqrt(tt), limits.max_yaw_sd_rad)
    return None


def convert(frame_id, age_s, position, quaternion, cov6, limits):
    """((x, y, yaw, cov3), None) for a pose to send, or (None, (reason, message)).

    age_s is how old the pose is on the localiser's clock (ROS time now minus the stamp): the
    datagram's stamp must be on the receiver's CLOCK_MONOTONIC, so the node subtracts this age
    from its own monotonic clock, which carries over whatever clock ROS runs on (wall or sim)."""
    if strip_frame(frame_id) != limits.map_frame:
        return None, ('frame', 'pose is in frame "%s", not the map frame "%s"' % (frame_id, limits.map_frame))
    values = list(position) + list(quaternion) + list(cov6)
    if not all(math.isfinite(v) for v in values) or not math.isfinite(age_s):
        return None, ('not_finite', 'a position, orientation, covariance or stamp value is NaN or infinite')
    if age_s > limits.max_age_s:
        return None, ('stale', 'pose is %.3f s old, over max_age %.3f s' % (age_s, limits.max_age_s))
    if age_s < -limits.max_future_s:
        return None, ('future', 'pose is stamped %.3f s in the future (clocks apart?)' % -age_s)
    yaw = yaw_of(*quaternion)
    if yaw is None:
        return None, ('bad_quaternion', 'orientation is not a unit quaternion')
    cov = planar_covariance(cov6)
    bad = check_covariance(cov, limits)
    if bad:
        return None, bad
    return (position[0], position[1], yaw, cov), None
