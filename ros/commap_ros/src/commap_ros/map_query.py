# A client of `commap-map serve` (tools/README.md, "commap-map serve"): the C++ map in a child
# process, asked over its stdin/stdout, so the ROS side answers exactly as commap-map predict.
import struct
import subprocess
import threading

import numpy as np


class QueryError(Exception):
    """The map process refused a request (the message says why) or is gone."""


class MapProcess:
    def __init__(self, binary, cmap, env=None, on_stderr=None):
        """on_stderr(line): called with each line the map process prints (its warnings, e.g. a
        map fitted on another environment), from a thread of its own."""
        self.on_stderr = on_stderr
        args = [binary, 'serve', cmap] + (['--env', env] if env else [])
        self.proc = subprocess.Popen(args, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self.lock = threading.Lock()
        self.stderr_lines = []
        threading.Thread(target=self._drain_stderr, daemon=True).start()
        try:
            self.info = self.request_info()
        except QueryError as e:
            self.close()
            raise QueryError('%s (%s)' % (e, ' '.join(self.stderr_lines[-3:]).strip() or 'no message'))

    def _drain_stderr(self):
        for line in self.proc.stderr:
            text = line.decode(errors='replace').rstrip()
            self.stderr_lines.append(text)
            del self.stderr_lines[:-50]
            if self.on_stderr:
                self.on_stderr(text)

    def _call(self, op, payload):
        with self.lock:
            try:
                self.proc.stdin.write(op + struct.pack('<I', len(payload)) + payload)
                self.proc.stdin.flush()
                head = self.proc.stdout.read(5)
                if len(head) != 5:
                    raise QueryError('the map process ended (exit %s)' % self.proc.poll())
                (n,) = struct.unpack('<I', head[1:])
                body = self.proc.stdout.read(n)
            except (BrokenPipeError, ValueError, OSError) as e:
                raise QueryError('the map process is gone: %s' % e)
        if len(body) != n:
            raise QueryError('the map process ended inside a reply')
        if head[:1] == b'E':
            raise QueryError(body.decode(errors='replace'))
        if head[:1] != op and not (op == b'L' and head[:1] == b'I'):
            raise QueryError('unexpected reply %r to %r' % (head[:1], op))
        return body

    @staticmethod
    def _parse_info(body):
        return dict(kv.split('=', 1) for kv in body.decode().split(' ') if '=' in kv)

    def request_info(self):
        return self._parse_info(self._call(b'I', b''))

    def reload(self, path=''):
        """Loads `path` (or the same file again); on refusal the previous map stays served."""
        self.info = self._parse_info(self._call(b'L', path.encode()))
        return self.info

    def predict(self, pairs, threshold, with_noise=False):
        """pairs: (n, 4) array of x_src, y_src, x_dst, y_dst -> (n, 3) mean_dbm, std_db, p_link."""
        pairs = np.ascontiguousarray(pairs, dtype='<f8').reshape(-1, 4)
        body = self._call(b'P', struct.pack('<BdI', int(bool(with_noise)), threshold, len(pairs)) + pairs.tobytes())
        (n,) = struct.unpack('<I', body[:4])
        return np.frombuffer(body, dtype='<f8', offset=4).reshape(n, 3)

    def grid(self, x, y, threshold, with_noise=False):
        """From source (x, y) to every cell: (width, height, origin_x, origin_y, resolution,
        (height * width, 3) float32 of mean_dbm, std_db, p_link, NaN where not free)."""
        body = self._call(b'G', struct.pack('<ddBd', x, y, int(bool(with_noise)), threshold))
        w, h, ox, oy, res = struct.unpack('<IIddd', body[:32])
        return w, h, ox, oy, res, np.frombuffer(body, dtype='<f4', offset=32).reshape(w * h, 3)

    def close(self):
        try:
            self.proc.stdin.close()
        except OSError:
            pass
        try:
            self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
