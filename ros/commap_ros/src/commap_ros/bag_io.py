# commap-bag's work, apart from its command line: readings CSV <-> rosbag. The message layout
# is in ros/README.md, "Bags": robots' poses on /robot_<id>/amcl_pose, per-peer signals as
# commap_ros/PeerSignal, whole readings as commap_ros/SignalReading.
import bisect
import csv
import math
import os
import re
import shutil
import stat
import tempfile

READING_TYPE = 'commap_ros/SignalReading'
PEER_TYPE = 'commap_ros/PeerSignal'
POSE_TYPES = ('geometry_msgs/PoseWithCovarianceStamped', 'geometry_msgs/PoseStamped')
COLUMNS = ('x_src', 'y_src', 'x_dst', 'y_dst', 'rssi_dbm')
RSSI_RANGE = (-120.0, 0.0)  # common/physical_limits.hpp: what commap-map accepts
MAX_COORD = 1e5
MAX_CSV_BYTES = 64 << 20  # commap-map's bound on a CSV file


class BagError(Exception):
    """Bad input, with the file and the message or line at fault."""


def _pose_topic_regex(pattern):
    # '/robot_{id}/amcl_pose' -> a regex whose group 1 is the robot id.
    if pattern.count('{id}') != 1:
        raise BagError('--pose-topic %s: must contain {id} once' % pattern)
    head, tail = pattern.split('{id}')
    return re.compile('^' + re.escape(head) + r'(\d+)' + re.escape(tail) + '$')


def _check_value(where, name, v, lo=-MAX_COORD, hi=MAX_COORD):
    if not math.isfinite(v) or not lo <= v <= hi:
        raise BagError('%s: %s = %r is %s' % (where, name, v, 'not finite' if not math.isfinite(v) else
                                             'outside %g..%g' % (lo, hi)))


class Track:
    """One robot's poses over time, interpolated linearly between samples at most max_gap apart."""

    def __init__(self):
        self.samples = []

    def add(self, t, x, y):
        self.samples.append((t, x, y))

    def finish(self):
        self.samples.sort()
        self.times = [s[0] for s in self.samples]

    def at(self, t, max_gap):
        i = bisect.bisect_left(self.times, t)
        if i < len(self.times) and self.times[i] == t:
            return self.samples[i][1:]
        if i == 0 or i == len(self.times):
            return None
        (t0, x0, y0), (t1, x1, y1) = self.samples[i - 1], self.samples[i]
        if t1 - t0 > max_gap:
            return None
        a = (t - t0) / (t1 - t0)
        return (x0 + a * (x1 - x0), y0 + a * (y1 - y0))


def import_bag(path, pose_topic='/robot_{id}/amcl_pose', map_frame='map', max_gap=1.0):
    """Readings from a bag: (rows, report). rows are dicts with the CSV's columns, robot, seq and
    t_s (s from the earliest stamp); report counts what was read and what could not be placed."""
    import rosbag
    topic_re = _pose_topic_regex(pose_topic)
    tracks, direct, peers = {}, [], []
    report = dict(messages=0, poses=0, signal_readings=0, peer_signals=0, unplaced=0, other=0)
    _check_input(path, 'rosbag')
    try:
        bag = rosbag.Bag(path, 'r')
    except Exception as e:  # rosbag raises its own and OS errors: one message naming the file
        raise BagError('%s: not a readable rosbag: %s' % (path, e))
    with bag:
        for topic, msg, t in bag.read_messages():
            report['messages'] += 1
            where = '%s: %s at %.9f' % (path, topic, t.to_sec())
            kind = msg._type
            frame = getattr(getattr(msg, 'header', None), 'frame_id', None)
            if kind in POSE_TYPES and topic_re.match(topic):
                if frame.lstrip('/') != map_frame:
                    raise BagError('%s: pose in frame "%s", not the map frame "%s"' % (where, frame, map_frame))
                p = msg.pose.pose.position if kind == POSE_TYPES[0] else msg.pose.position
                _check_value(where, 'x', p.x)
                _check_value(where, 'y', p.y)
                tracks.setdefault(int(topic_re.match(topic).group(1)), Track()).add(msg.header.stamp.to_sec(), p.x, p.y)
                report['poses'] += 1
            elif kind == READING_TYPE:
                if frame.lstrip('/') != map_frame:
                    raise BagError('%s: reading in frame "%s", not the map frame "%s"' % (where, frame, map_frame))
                row = {c: getattr(msg, c) for c in COLUMNS}
                for c in COLUMNS[:4]:
                    _check_value(where, c, row[c])
                _check_value(where, 'rssi_dbm', row['rssi_dbm'], *RSSI_RANGE)
                row.update(robot=msg.robot, seq=msg.seq, t_s=msg.header.stamp.to_sec())
                direct.append(row)
                report['signal_readings'] += 1
            elif kind == PEER_TYPE:
                _check_value(where, 'rssi_dbm', msg.rssi_dbm, *RSSI_RANGE)
                peers.append((msg.header.stamp.to_sec(), msg.robot, msg.peer, msg.rssi_dbm))
                report['peer_signals'] += 1
            else:
                report['other'] += 1
    for tr in tracks.values():
        tr.finish()
    placed, next_seq = [], {}
    for stamp, robot, peer, rssi in sorted(peers):
        # The reading's source is the transmitting peer, its destination the receiver.
        dst = tracks[robot].at(stamp, max_gap) if robot in tracks else None
        src = tracks[peer].at(stamp, max_gap) if peer in tracks else None
        if src is None or dst is None:
            report['unplaced'] += 1
            continue
        seq = next_seq.get(robot, 0)
        next_seq[robot] = seq + 1
        placed.append(dict(x_src=src[0], y_src=src[1], x_dst=dst[0], y_dst=dst[1], rssi_dbm=rssi, robot=robot,
                           seq=seq, t_s=stamp))
    rows = sorted(direct + placed, key=lambda r: (r['t_s'], r['robot'], r['seq']))
    # t_s counts from the earliest stamp of the poses and readings read (a mission's time 0, as
    # export writes it), not the ROS epoch.
    stamps = [tr.times[0] for tr in tracks.values() if tr.times] + [r['t_s'] for r in rows]
    t0 = min(stamps) if stamps else 0.0
    for r in rows:
        r['t_s'] -= t0
    seen = set()
    for r in rows:
        if (r['robot'], r['seq']) in seen:
            raise BagError('%s: reading id (robot %d, seq %d) appears twice' % (path, r['robot'], r['seq']))
        seen.add((r['robot'], r['seq']))
    return rows, report


def _check_input(path, what):
    """An input must be a regular file: a directory or a device (/dev/zero: endless) is refused
    naming it, before anything reads it."""
    try:
        st = os.stat(path)
    except OSError as e:
        raise BagError('%s: cannot be read: %s' % (path, e.strerror))
    if stat.S_ISDIR(st.st_mode):
        raise BagError('%s: is a directory, not a %s' % (path, what))
    if not stat.S_ISREG(st.st_mode):
        raise BagError('%s: not a regular file (a device or a FIFO), not a %s' % (path, what))


def _output(path):
    """Where an output goes, as common/file_io's AtomicFile does it: (target, in_place). An existing
    device or FIFO (/dev/null, /dev/full) is written in place, never replaced by a regular file;
    a symbolic link is followed (its file is replaced, the link stays); a directory, or a folder
    that does not exist, is refused naming -o."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        d = os.path.dirname(os.path.abspath(path))
        if not os.path.isdir(d):
            raise BagError('-o %s: its folder %s does not exist' % (path, os.path.dirname(path) or '.'))
        return path, False
    except OSError as e:
        raise BagError('-o %s: %s' % (path, e.strerror))
    if stat.S_ISDIR(st.st_mode):
        raise BagError('-o %s: is a directory' % path)
    if not stat.S_ISREG(st.st_mode):
        return path, True
    return os.path.realpath(path), False


def _temporary_beside(target):
    """A temporary file in the target's folder with the mode a new file gets (mkstemp's is 0600)."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=os.path.basename(target) + '.', suffix='.tmp',
                                   dir=os.path.dirname(os.path.abspath(target)))
    except OSError as e:
        raise BagError('-o %s: cannot create a file in its folder: %s' % (target, e.strerror))
    mask = os.umask(0)
    os.umask(mask)
    os.fchmod(fd, 0o666 & ~mask)
    return fd, tmp


def _write_atomic(path, write):
    target, in_place = _output(path)
    if in_place:
        with open(target, 'w', newline='') as f:
            write(f)
        return
    fd, tmp = _temporary_beside(target)
    try:
        with os.fdopen(fd, 'w', newline='') as f:
            write(f)
        os.replace(tmp, target)
    except BaseException:
        os.unlink(tmp)
        raise


def write_readings_csv(path, rows):
    """The CSV commap-map reads; every float with repr's digits, so a round trip is exact."""
    def write(f):
        f.write('x_src,y_src,x_dst,y_dst,rssi_dbm,robot,seq,t_s\n')
        for r in rows:
            f.write('%r,%r,%r,%r,%r,%d,%d,%r\n' % (float(r['x_src']), float(r['y_src']), float(r['x_dst']),
                                                float(r['y_dst']), float(r['rssi_dbm']), r['robot'], r['seq'],
                                                float(r['t_s'])))
    _write_atomic(path, write)


def _read_csv(path, required, optional):
    if os.path.isdir(path):
        raise BagError('%s: is a directory, not a CSV file' % path)
    try:
        f = open(path, 'rb')
    except OSError as e:
        raise BagError('%s: cannot be read: %s' % (path, e.strerror))
    with f:
        # Bounded, as commap-map reads CSV: an endless device (/dev/zero) is an error, not a hang.
        data = f.read(MAX_CSV_BYTES + 1)
    if len(data) > MAX_CSV_BYTES:
        raise BagError('%s: larger than the limit of %d bytes' % (path, MAX_CSV_BYTES))
    try:
        text = data.decode('utf-8-sig')
    except UnicodeDecodeError as e:
        raise BagError('%s: not UTF-8 text (byte %d)' % (path, e.start))
    import io
    with io.StringIO(text, newline='') as f:
        reader = csv.reader(f)
        header = [h.strip().strip('"') for h in next(reader, [])]
        missing = [c for c in required if c not in header]
        if missing:
            raise BagError('%s: line 1: the header lacks %s' % (path, ', '.join(missing)))
        col = {c: header.index(c) for c in required + optional if c in header}
        rows = []
        for n, fields in enumerate(reader, start=2):
            if not fields:
                continue
            if len(fields) != len(header):
                raise BagError('%s: line %d: %d fields, the header has %d' % (path, n, len(fields), len(header)))
            row = {}
            for c, i in col.items():
                try:
                    row[c] = float(fields[i])
                except ValueError:
                    raise BagError('%s: line %d: %s is not a number: %r' % (path, n, c, fields[i]))
                if not math.isfinite(row[c]):
                    raise BagError('%s: line %d: %s is not finite' % (path, n, c))
            row['line'] = n
            rows.append(row)
    return rows


def readings_of_map(cmap, commap_map, out):
    """The readings a .cmap holds, written to `out` by `commap-map readings`; returns out."""
    import subprocess
    with open(out, 'w') as f:
        p = subprocess.run([commap_map, 'readings', cmap], stdout=f, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        raise BagError(p.stderr.strip().replace('commap-map: ', '') or '%s: commap-map readings failed' % cmap)
    return out


def export_bag(out, readings_csv, trajectories_csv=None, start=1.0, period=1.0, map_frame='map'):
    """A bag rviz and rqt_bag replay: each reading as a SignalReading and a line marker, each
    trajectory point as the robot's PoseWithCovarianceStamped. Returns counts."""
    import rosbag
    import rospy
    from geometry_msgs.msg import Point, PoseWithCovarianceStamped
    from std_msgs.msg import ColorRGBA
    from visualization_msgs.msg import Marker
    from commap_ros.msg import SignalReading

    rows = _read_csv(readings_csv, list(COLUMNS), ['robot', 'seq', 't_s'])
    for i, r in enumerate(rows):
        where = '%s: line %d' % (readings_csv, r['line'])
        for c in COLUMNS[:4]:
            _check_value(where, c, r[c])
        _check_value(where, 'rssi_dbm', r['rssi_dbm'], *RSSI_RANGE)
        r.setdefault('robot', 0.0)
        r.setdefault('seq', float(i))  # commap-map's default id: the row order
        r.setdefault('t_s', i * period)
        for c, hi in (('robot', 0xffff), ('seq', 0xffffffff)):
            if r[c] != int(r[c]) or not 0 <= r[c] <= hi:
                raise BagError('%s: %s = %r is not an integer 0..%d' % (where, c, r[c], hi))
    ids = {}
    for r in rows:
        key = (int(r['robot']), int(r['seq']))
        if key in ids:
            raise BagError('%s: line %d: reading id (robot %d, seq %d) is also on line %d' % (
                readings_csv, r['line'], key[0], key[1], ids[key]))
        ids[key] = r['line']
    traj = _read_csv(trajectories_csv, ['t_s', 'robot', 'x', 'y', 'yaw'], []) if trajectories_csv else []
    for p in traj:
        if p['robot'] != int(p['robot']) or not 0 <= p['robot'] <= 0xffff:
            raise BagError('%s: line %d: robot = %r is not an integer 0..65535' % (trajectories_csv, p['line'], p['robot']))
    events = [(start + r['t_s'], 0, r) for r in rows] + [(start + p['t_s'], 1, p) for p in traj]
    if any(t <= 0 for t, _, _ in events):
        raise BagError('a message would be stamped at or before time 0: give a later --start')
    events.sort(key=lambda e: (e[0], e[1]))

    def write(bag):
        for k, (t, kind, r) in enumerate(events):
            stamp = rospy.Time.from_sec(t)
            if kind == 0:
                m = SignalReading(robot=int(r['robot']), seq=int(r['seq']), rssi_dbm=r['rssi_dbm'],
                                  **{c: r[c] for c in COLUMNS[:4]})
                m.header.stamp, m.header.frame_id = stamp, map_frame
                bag.write('/commap/readings', m, stamp)
                mk = Marker(ns='readings', id=k, type=Marker.LINE_LIST, action=Marker.ADD)
                mk.header = m.header
                mk.pose.orientation.w = 1.0
                mk.scale.x = 0.05
                # Green at -30 dBm and above to red at the -93 dBm cutoff.
                a = min(1.0, max(0.0, (r['rssi_dbm'] + 93.0) / 63.0))
                mk.color = ColorRGBA(r=1.0 - a, g=a, b=0.0, a=0.8)
                mk.points = [Point(x=r['x_src'], y=r['y_src']), Point(x=r['x_dst'], y=r['y_dst'])]
                bag.write('/commap/reading_markers', mk, stamp)
            else:
                m = PoseWithCovarianceStamped()
                m.header.stamp, m.header.frame_id = stamp, map_frame
                m.pose.pose.position.x, m.pose.pose.position.y = r['x'], r['y']
                m.pose.pose.orientation.z = math.sin(r['yaw'] / 2.0)
                m.pose.pose.orientation.w = math.cos(r['yaw'] / 2.0)
                bag.write('/robot_%d/amcl_pose' % int(r['robot']), m, stamp)

    target, in_place = _output(out)
    if in_place:
        # rosbag seeks back over what it wrote: the bag is made in a scratch folder, then copied
        # into the device or FIFO.
        with tempfile.TemporaryDirectory() as d:
            tmp = os.path.join(d, 'out.bag')
            with rosbag.Bag(tmp, 'w') as bag:
                write(bag)
            with open(tmp, 'rb') as src, open(target, 'wb') as dst:
                shutil.copyfileobj(src, dst)
        return dict(readings=len(rows), poses=len(traj))
    fd, tmp = _temporary_beside(target)
    os.close(fd)
    try:
        with rosbag.Bag(tmp, 'w') as bag:
            write(bag)
        os.replace(tmp, target)
    except BaseException:
        os.unlink(tmp)
        raise
    return dict(readings=len(rows), poses=len(traj))
