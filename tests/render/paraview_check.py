# The ParaView route of docs/output.md, in Debian's ParaView (pvpython, under xvfb-run):
# open a run's particles.pvd, apply docs/paraview_shapes.py through a Programmable Filter
# both ways the docs tell users to (the whole file pasted as the Script, and the one exec
# line), check the filter's output has every grain's triangles, and save a screenshot that
# must not be blank. Run by tests/render (ParaViewRoute) and `make paraview-test`:
#   pvpython paraview_check.py RUN_DIR docs/paraview_shapes.py OUT_PREFIX
# $GRAINS_PARAVIEW_SITE: a folder put first on sys.path (ParaView's Python modules extracted
# from python3-paraview, which cannot be installed beside python3-vtk9; see the Makefile).
import builtins
import os
import sys

site = os.environ.get("GRAINS_PARAVIEW_SITE")
if site:
    sys.path.insert(0, site)

from paraview import servermanager  # noqa: E402
from paraview.simple import (GetActiveViewOrCreate, GetParaViewVersion, OpenDataFile,  # noqa: E402
                             ProgrammableFilter, Render, ResetCamera, SaveScreenshot, Show)
from vtkmodules.vtkIOImage import vtkPNGReader  # noqa: E402

run_dir, script, out_prefix = sys.argv[1:4]
pvd = os.path.join(run_dir, "vtk", "particles.pvd")
reader = OpenDataFile(pvd)
times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
reader.UpdatePipeline(times[-1])
grains = servermanager.Fetch(reader).GetNumberOfPoints()
print("ParaView %s: %s, %d frames, %d grains in the last" % (GetParaViewVersion(), pvd, len(times), grains))
RES = 12  # the script's RESOLUTION: 4 res (res - 1) triangles per grain
failed = []
with open(script) as f:
    pasted = f.read()
for route, text in (("pasted", pasted), ("exec line", "exec(open(%r).read())" % os.path.abspath(script))):
    pf = ProgrammableFilter(Input=reader)
    pf.OutputDataSetType = "vtkPolyData"
    pf.Script = text
    pf.UpdatePipeline(times[-1])
    out = servermanager.Fetch(pf)
    tris = out.GetNumberOfCells() if out is not None else 0
    expect = 4 * RES * (RES - 1) * grains
    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [400, 300]
    view.ViewTime = times[-1]
    view.OrientationAxesVisibility = 0
    view.Background = [1, 1, 1]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass
    disp = Show(pf, view)
    ResetCamera(view)
    Render(view)
    png = "%s_%s.png" % (out_prefix, route.replace(" ", "_"))
    SaveScreenshot(png, view, ImageResolution=[400, 300])
    r = vtkPNGReader()
    r.SetFileName(png)
    r.Update()
    im = r.GetOutput()
    sc = im.GetPointData().GetScalars()
    nc = sc.GetNumberOfComponents()
    n = im.GetNumberOfPoints()
    bg = sc.GetTuple(0)
    # builtins: the Programmable Filter runs in this interpreter's __main__ and imports
    # numpy_interface.algorithms (its own sum, max) there.
    differ = builtins.sum(1 for i in range(n) if builtins.max(abs(a - b) for a, b in zip(sc.GetTuple(i)[:3], bg[:3])) > 30)
    ok = tris == expect and differ > 0.02 * n
    print("%s: %d triangles (expected %d), screenshot %s %dx%d, %.1f %% of its pixels differ from the corner"
          % (route, tris, expect, png, im.GetDimensions()[0], im.GetDimensions()[1], 100.0 * differ / n))
    if not ok:
        failed.append(route)
    from paraview.simple import Delete, Hide
    Hide(pf, view)
    Delete(pf)
if failed:
    print("FAILED: " + ", ".join(failed))
    sys.exit(1)
print("paraview route OK")
