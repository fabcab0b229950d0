"""A large render allocates its outputs and little else (issue: RSS of a 4096² render)."""

from __future__ import annotations

import subprocess
import sys

CODE = """
import resource, sys
from symcompile import Scene, render
render(Scene(), 8, 8)  # library loaded: the baseline
base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
out = render(Scene(), 4096, 4096)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
outputs = out.radiance.nbytes + out.pcode.nbytes + out.rcode.nbytes
print(base * 1024, peak * 1024, outputs)
"""


def test_4096_render_peak_rss_is_near_its_outputs():
    base, peak, outputs = map(int, subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True,
                                                   check=True).stdout.split())
    assert peak <= 1.5 * 2**30  # the bar
    assert peak - base <= 1.1 * outputs  # no temporaries beyond the outputs themselves
