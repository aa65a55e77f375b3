"""OVITO reads our dumps as they are: every snapshot, the disks' ids, types, radii, positions
and velocities under OVITO's own property names, and a 2D cell periodic along the slope.

OVITO (``pip install ovito``, about 600 MB with its Qt) is not a dependency of the project:
the test runs with the Python of an environment that has it, named by ``OVITO_PYTHON`` (or
this one if it imports ovito), and is skipped otherwise."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

READ = """
import json, sys
from ovito.io import import_file
pipeline = import_file(sys.argv[1])
data = pipeline.compute(0)
print(json.dumps({"frames": pipeline.source.num_frames, "count": data.particles.count,
                  "properties": list(data.particles.keys()), "is2D": bool(data.cell.is2D),
                  "pbc": list(data.cell.pbc), "lx": float(data.cell[0, 0]),
                  "radius": [float(min(data.particles["Radius"])),
                             float(max(data.particles["Radius"]))]}))
"""


def ovito_python() -> str | None:
    named = os.environ.get("OVITO_PYTHON")
    if named:
        return named
    probe = subprocess.run([sys.executable, "-c", "import ovito"], capture_output=True)
    return sys.executable if probe.returncode == 0 else None


@pytest.mark.skipif(ovito_python() is None, reason="OVITO not installed here: set OVITO_PYTHON "
                    "to the python of an environment with `pip install ovito`")
def test_ovito_reads_a_chute_dump_as_written(tiny_workflow):
    dump = tiny_workflow.work / "results/dem/en0.5/tiny/theta26/dumps/window_t12.lammpstrj"
    done = subprocess.run([ovito_python(), "-c", READ, str(dump)], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    seen = json.loads(done.stdout.strip().splitlines()[-1])
    assert seen["frames"] == 60
    assert seen["count"] > 100
    assert {"Particle Identifier", "Particle Type", "Radius", "Position", "Velocity"} <= set(
        seen["properties"])
    assert seen["is2D"] and seen["pbc"][:2] == [True, False]
    assert 0.4 < seen["radius"][0] <= seen["radius"][1] < 1.1
