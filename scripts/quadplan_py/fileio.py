"""Atomic output files and cleanup of the temporary files of killed writers.

Every file the Python tools write (map sidecars, planner configs, reports, CSV, tuned YAML)
goes through `atomic_write`: the content is written to a temporary sibling named
"<name>.tmp<pid>..." and renamed over the final name, so a killed writer never leaves a
partial file there. The C++ writers use the same scheme (include/quadplan/core/atomic_file.h:
".<name>.tmp<pid>-<n>"), so `remove_stale_temp_files` cleans up after both.
"""

import contextlib
import os
import re

# A pid in a temporary name: "maze_1.tmp1234.pcd", "x.json.tmp1234", ".x.pcd.tmp1234-0".
_TMP_PID = re.compile(r"\.tmp(\d+)(?=$|[.-])")


def temp_name(path):
    return f"{path}.tmp{os.getpid()}"


@contextlib.contextmanager
def atomic_open(path, mode="w", **kw):
    """open() for writing whose result appears at `path` only when the block succeeds."""
    tmp = temp_name(path)
    try:
        with open(tmp, mode, **kw) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.remove(tmp)
        raise


def atomic_write(path, data):
    """Writes str or bytes to `path` atomically."""
    with atomic_open(path, "wb" if isinstance(data, (bytes, bytearray)) else "w") as f:
        f.write(data)


def _pid_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


def temp_pids(name):
    """The writer pids a temporary file name carries ([] for a regular name)."""
    return [int(m.group(1)) for m in _TMP_PID.finditer(name)]


def remove_stale_temp_files(folder):
    """Removes temporary files in `folder` whose writer (a pid in the name) is dead on this
    host; returns the names removed. The cache folder is local to the sweep client, so the
    pid is checked here (a shared folder written by other hosts would need another scheme)."""
    removed = []
    try:
        names = os.listdir(folder)
    except OSError:
        return removed
    me = os.getpid()
    for name in names:
        pids = temp_pids(name)
        if not pids or me in pids or all(_pid_alive(p) for p in pids):
            continue
        path = os.path.join(folder, name)
        try:
            if os.path.isfile(path):
                os.remove(path)
                removed.append(name)
        except OSError:
            pass
    return sorted(removed)
