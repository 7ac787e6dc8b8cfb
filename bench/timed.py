#!/usr/bin/env python3
"""timed.py CMD...: runs CMD (stdout discarded) and prints "WALL_SECONDS MAX_RSS_KIB".

Exits with CMD's status when it fails. Used by the bench/run_*.sh scripts.
"""
import resource
import subprocess
import sys
import time

t = time.perf_counter()
rc = subprocess.call(sys.argv[1:], stdout=subprocess.DEVNULL)
wall = time.perf_counter() - t
if rc != 0:
    sys.exit(rc)
print(f"{wall:.3f} {resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss}")
