"""Frame fields (docs/theory.md §17): the peridynamic stress against a bar in tension and a block under
pressure, the strain and dilatation beside it, and `icepd.read_frames` against VTK's own readers."""
import numpy as np
import pytest

from icepd.outputs.frames import read_frames
from icepd.run import run
from icepd.case import load

E = 5.0e9
RELAXED = """
[time]
end = 1.0
[solver]
kind = "dynamic_relaxation"
load_steps = 2
tolerance = 1e-6
[output]
history_every = 0.5
frame_every = 1.0
fields = ["stress", "strain", "dilatation", "displacement", "reference_position"]
[materials.ice]
model = "{model}"
density = 900.0
youngs_modulus = 5.0e9
poissons_ratio = 0.3
critical_stretch = 0.01
"""


def _run(tmp_path, text, name):
    p = tmp_path / f"{name}.toml"
    p.write_text(f'title = "{name}"\n' + text)
    run(load(p), tmp_path / name, progress=False)
    return read_frames(tmp_path / name)[-1]


def test_bar_in_tension_reports_sigma_equal_e_eps(tmp_path):
    """A PMB bar 0.3 x 0.04 x 0.04 m (8 layers) pulled apart at its ends, relaxed to equilibrium:
    its core (away from the ends and the free faces) has sigma_xx = E eps_xx within 3%, and the mean
    sigma_xx over its middle cross-sections times the area is the end reaction within 1%."""
    f = _run(tmp_path, RELAXED.format(model="pmb").replace("poissons_ratio = 0.3\n", "") + """
[bodies.bar]
material = "ice"
spacing = 0.005
horizon = 3.015
shape = { box = { min = [0.0, 0.0, 0.0], max = [0.3, 0.04, 0.04] } }
[[boundaries]]
body = "bar"
region = { box = { min = [-1, -1, -1], max = [0.015, 1, 1] } }
velocity = {x = -1.0e-4}
[[boundaries]]
name = "right"
body = "bar"
region = { box = { min = [0.285, -1, -1], max = [1, 1, 1] } }
velocity = {x = 1.0e-4}
""", "bar")
    x0, s, e = f["reference_position"], f["stress"], f["strain"]
    middle = (x0[:, 0] > 0.09) & (x0[:, 0] < 0.21)
    core = middle & np.all(np.abs(x0[:, 1:] - 0.02) < 0.01, axis=1)
    assert s[core, 0].mean() / (E * e[core, 0].mean()) == pytest.approx(1.0, abs=0.03)
    # uniaxial: the lateral stress is nil, the strain contracts by about PMB's 1/4
    assert abs(s[core, 1].mean()) < 0.02 * s[core, 0].mean()
    assert -e[core, 1].mean() / e[core, 0].mean() == pytest.approx(0.25, abs=0.05)
    h = np.genfromtxt(tmp_path / "bar" / "history.csv", delimiter=",", names=True, deletechars="")
    assert s[middle, 0].mean() * 0.04 * 0.04 == pytest.approx(h["right.fx"][-1], rel=0.01)
    # the strain matches the displacement gradient along the bar
    slope = np.polyfit(x0[middle, 0], f["displacement"][middle, 0], 1)[0]
    assert e[middle, 0].mean() == pytest.approx(slope, rel=0.01)


@pytest.mark.parametrize("model", ["pmb", "lps"])
def test_pressurised_block_reports_its_pressure(tmp_path, model):
    """A 0.15 m cube (30 layers) with 1 MPa applied on all six faces as loads on their outer layer,
    relaxed: its interior reports pressure 1 MPa within 3% (the surface layers' different stiffness
    shifts the interior by 2-3% at this size), with a von Mises stress under 2% of it, and a mid-plane
    cross-section's mean sigma_xx is -1 MPa within 0.5% (equilibrium)."""
    L, dx, p = 0.15, 0.005, 1.0e6
    loads = ""
    for ax in range(3):
        for sgn in (-1, 1):
            lo, hi, f = [-1, -1, -1], [1, 1, 1], [0.0, 0.0, 0.0]
            if sgn < 0:
                hi[ax] = dx
            else:
                lo[ax] = L - dx
            f[ax] = -sgn * p * L * L
            loads += (f'[[loads]]\nbody = "block"\nregion = {{ box = {{ min = {lo}, max = {hi} }} }}\nforce = {f}\n'
                      'time = { ramp = { duration = 1.0 } }\n')
    text = RELAXED.format(model=model) + f"""
[bodies.block]
material = "ice"
spacing = {dx}
horizon = 3.015
shape = {{ box = {{ min = [0.0, 0.0, 0.0], max = [{L}, {L}, {L}] }} }}
""" + loads
    if model == "pmb":
        text = text.replace("poissons_ratio = 0.3\n", "")
    f = _run(tmp_path, text, f"block_{model}")
    x0 = f["reference_position"]
    core = np.all(np.abs(x0 - L / 2) < 0.02, axis=1)
    assert f["pressure"][core].mean() == pytest.approx(p, rel=0.03)
    assert f["von_mises"][core].mean() < 0.02 * p
    slab = np.abs(x0[:, 0] - L / 2) < 0.003
    assert -f["stress"][slab, 0].mean() == pytest.approx(p, rel=0.005)
    # principal stresses all about -p, dilatation and strain negative in the core
    assert np.allclose(f["principal_stress"][core], -p, rtol=0.06)
    assert f["dilatation"][core].max() < 0 and np.all(f["strain"][core, :3] < 0)


def test_read_frames_gives_what_vtk_reads(tmp_path):
    """Every point array of every frame that read_frames returns equals VTK's
    vtkXMLUnstructuredGridReader's; the structures' VTP pieces equal vtkXMLPolyDataReader's, at the
    pose history.csv gives."""
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy

    text = (__import__("pathlib").Path(__file__).parent.parent / "examples" / "three_point_bending.toml").read_text()
    text = text.replace("end = 0.11 ", "end = 0.0008 ").replace("frame_every = 0.01", "frame_every = 0.0004")
    text = text.replace('fields = ["damage", "displacement", "velocity"]',
                        'fields = ["damage", "stress", "strain", "dilatation"]')
    text = text.replace("spacing = 0.005", "spacing = 0.01").replace("history_every = 2.0e-4", "history_every = 4.0e-4")
    text = text.replace("velocity = [0.0, 0.0, -0.005]", "velocity = [0.0, 0.0, -0.5]")
    text = text.replace("0.08229", "0.0825").replace("-0.01229", "-0.0125")
    p = tmp_path / "tpb.toml"
    p.write_text(text)
    run(load(p), tmp_path / "tpb", progress=False)
    frames = read_frames(tmp_path / "tpb")
    assert len(frames) == 4 and sorted(frames[0].structures) == ["indenter", "support_left", "support_right"]
    h = np.genfromtxt(tmp_path / "tpb" / "history.csv", delimiter=",", names=True, deletechars="")
    for k, fr in enumerate(frames):
        r = vtk.vtkXMLUnstructuredGridReader()
        r.SetFileName(str(tmp_path / "tpb" / "frames" / f"frame_{k:05d}.vtu"))
        r.Update()
        g = r.GetOutput()
        pd = g.GetPointData()
        names = {pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())}
        assert names == set(fr.fields) >= {"stress", "von_mises", "pressure", "principal_stress", "strain", "dilatation"}
        for n in names:
            assert np.array_equal(vtk_to_numpy(pd.GetArray(n)), fr[n], equal_nan=True), n
        assert np.array_equal(vtk_to_numpy(g.GetPoints().GetData()), fr.points)
        q = vtk.vtkXMLPolyDataReader()
        q.SetFileName(str(tmp_path / "tpb" / "frames" / f"frame_{k:05d}_indenter.vtp"))
        q.Update()
        poly = q.GetOutput()
        s = fr.structures["indenter"]
        assert np.array_equal(vtk_to_numpy(poly.GetPoints().GetData()), s["points"])
        assert poly.GetNumberOfPolys() == len(s["triangles"]) > 0
        # the pose is the history's: the indenter's displacement at this frame's time
        row = int(np.argmin(np.abs(h["time"] - fr.time)))
        assert h["time"][row] == pytest.approx(fr.time)
        uz = vtk_to_numpy(poly.GetFieldData().GetArray("displacement"))[0][2]
        assert uz == pytest.approx(h["indenter.uz"][row], rel=1e-12, abs=1e-15) and s["displacement"][2] == uz
        # its surface moved by that much: its lowest point is its reference lowest point plus uz
        assert s["points"][:, 2].min() == pytest.approx(0.0825 - 0.0125 + uz, abs=1e-12)
