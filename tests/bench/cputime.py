#!/usr/bin/env python3
"""cputime.py OUT ERR CMD...: run CMD with stdout to OUT and stderr to ERR,
and print the CPU seconds (user + system) of it and all its waited-for
descendants (getrusage RUSAGE_CHILDREN), then its exit status."""
import resource
import subprocess
import sys

out, err, cmd = sys.argv[1], sys.argv[2], sys.argv[3:]
before = resource.getrusage(resource.RUSAGE_CHILDREN)
with open(out, 'w') as o, open(err, 'w') as e:
    status = subprocess.call(cmd, stdout=o, stderr=e)
after = resource.getrusage(resource.RUSAGE_CHILDREN)
cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
print('%.3f %d' % (cpu, status))
