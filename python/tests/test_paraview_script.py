"""docs/paraview_shapes.py run the three ways ParaView's Programmable Filter and a shell run it:
as the body of a function whose local is `self` with __name__ == "__main__" (ParaView 5.11),
through exec(open(...).read()) inside such a function, and with `self` a global (older
ParaView); and from the command line. ParaView itself is not installed here: `self` is a
stand-in with the two methods the script calls, on VTK's Python (python3-vtk9)."""
import subprocess
import sys
import textwrap

import pytest

import grains

vtk = pytest.importorskip("vtk")

SCENE = "python/tests/data/two_stages.toml"


@pytest.fixture(scope="module")
def frame(source, tmp_path_factory):
    out = tmp_path_factory.mktemp("vtk") / "run"
    s = grains.Scene(source / SCENE, out=out,
                     set={"output.vtk_every": 100, "stages[0].stop.steps": 100, "stages[1].stop.steps": 1})
    s.run()
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(out / "vtk" / "particles_000001.vtu"))
    reader.Update()
    assert reader.GetOutput().GetNumberOfPoints() == 27
    return out / "vtk" / "particles_000001.vtu", reader.GetOutput()


class Filter:
    """What the script uses of ParaView's vtkPythonProgrammableFilter."""

    def __init__(self, grid):
        self.grid, self.out = grid, vtk.vtkPolyData()

    def GetInputDataObject(self, port, connection):
        return self.grid

    def GetPolyDataOutput(self):
        return self.out


def check(out):
    assert out.GetNumberOfCells() > 27 * 100
    assert out.GetPointData().GetNumberOfArrays() >= 1


def test_paraview_511_function_body(source, frame):
    text = (source / "docs/paraview_shapes.py").read_text()
    code = "def RequestData(self):\n" + textwrap.indent(text, "    ") + "\n"
    f = Filter(frame[1])
    env = {"__name__": "__main__"}
    exec(compile(code, "paraview_shapes.py", "exec"), env)
    env["RequestData"](f)
    check(f.out)


def test_paraview_exec_open_inside_a_function(source, frame):
    path = source / "docs/paraview_shapes.py"

    def request_data(self):
        exec(open(path).read())

    f = Filter(frame[1])
    request_data(f)
    check(f.out)


def test_self_as_a_global(source, frame):
    f = Filter(frame[1])
    exec(compile((source / "docs/paraview_shapes.py").read_text(), "paraview_shapes.py", "exec"),
         {"__name__": "__main__", "self": f})
    check(f.out)


def test_command_line(source, frame, tmp_path):
    out = tmp_path / "shapes.vtp"
    proc = subprocess.run([sys.executable, source / "docs/paraview_shapes.py", frame[0], out, "6"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "27 grains" in proc.stdout and out.exists()
