"""The memory that new allocations may take, for the checks that refuse what would not fit
(frames: waveiso.render; volumes: waveiso.raw.check_memory): beyond it, Linux kills a process
that fills the memory rather than refuse it the allocation."""

from __future__ import annotations

import os
from pathlib import Path


def available() -> int | None:
    """Bytes that new allocations can take: Linux's MemAvailable (beyond it they swap), or less
    where this process's cgroup (a container's memory limit) or its address-space limit (ulimit
    -v) leaves less; None where none of them says."""
    found = []
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            found += [int(line.split()[1]) * 1024 for line in f if line.startswith("MemAvailable:")]
    except (OSError, ValueError, IndexError):
        pass
    try:  # cgroup v2; "max" where no limit is set
        limit = Path("/sys/fs/cgroup/memory.max").read_text().strip()
        if limit != "max":
            found.append(int(limit) - int(Path("/sys/fs/cgroup/memory.current").read_text()))
    except (OSError, ValueError):
        pass
    try:  # ulimit -v: allocations fail beyond the address space it leaves, whatever memory is free
        import resource  # POSIX only

        limit = resource.getrlimit(resource.RLIMIT_AS)[0]
        if limit != resource.RLIM_INFINITY:
            pages = int(Path("/proc/self/statm").read_text().split()[0])  # the address space in use
            found.append(limit - pages * os.sysconf("SC_PAGE_SIZE"))
    except (ImportError, OSError, ValueError, IndexError):
        pass
    return min(found) if found else None
