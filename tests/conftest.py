from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

SMALL = """
title = "small"
[time]
end = 4.0e-5
[output]
history_every = 2.0e-6
frame_every = 2.0e-5
[materials.ice]
model = "pmb"
density = 900.0
youngs_modulus = 7.0e9
fracture_energy = 10.0
[bodies.plate]
material = "ice"
spacing = 0.002
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.06, 0.04, 0.006] } }
holes = [ { box = { min = [-0.001, 0.019, -0.001], max = [0.02, 0.021, 0.007] } } ]
[[boundaries]]
name = "top"
body = "plate"
region = { box = { min = [-1.0, 0.036, -1.0], max = [1.0, 1.0, 1.0] } }
velocity = { y = 1.0 }
time = { ramp = { duration = 5.0e-6 } }
[[boundaries]]
name = "bottom"
body = "plate"
region = { box = { min = [-1.0, -1.0, -1.0], max = [1.0, 0.004, 1.0] } }
fixed = ["x", "y", "z"]
[[loads]]
name = "push"
body = "plate"
region = { sphere = { center = [0.05, 0.02, 0.003], radius = 0.004 } }
force = [0.0, 0.0, -50.0]
time = { half_sine = { duration = 2.0e-5 } }
"""


@pytest.fixture
def small_case(tmp_path):
    p = tmp_path / "small.toml"
    p.write_text(SMALL)
    return p


def run_cli(*args):
    """Run the CLI in-process; returns (exit status, stdout, stderr)."""
    import io
    from contextlib import redirect_stderr, redirect_stdout

    from icepd.cli import main

    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        try:
            rc = main([str(a) for a in args])
        except SystemExit as e:  # argparse
            rc = e.code
    return rc, out.getvalue(), err.getvalue()


def read_frame(out, k):
    """The frame files of run folder `out` (from frames.pvd) and the point arrays of frame `k`
    (`"points"`: the positions), read with VTK's own reader."""
    import xml.etree.ElementTree as ET

    import vtk
    from vtk.util.numpy_support import vtk_to_numpy

    files = [d.get("file") for d in ET.parse(Path(out) / "frames" / "frames.pvd").getroot().iter("DataSet")
             if d.get("part", "0") == "0"]  # the particles (structures are the other parts)
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(str(Path(out) / "frames" / files[k]))
    r.Update()
    g = r.GetOutput()
    pd = g.GetPointData()
    arrays = {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i)) for i in range(pd.GetNumberOfArrays())}
    arrays["points"] = vtk_to_numpy(g.GetPoints().GetData())
    return files, arrays
