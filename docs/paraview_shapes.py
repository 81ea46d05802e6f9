# Draws every particle of a grains particles_*.vtu as its poly-superellipsoid surface, from
# the point arrays "shape" (rx+, rx-, ry+, ry-, rz+, rz-, e1, e2) and "quaternion" (w, x, y, z).
#
# In ParaView: select particles.pvd, Filters > Alphabetical > Programmable Filter, set
# "Output Data Set Type" to vtkPolyData and paste this whole file as the Script (or put
#   exec(open('/path/to/grains/docs/paraview_shapes.py').read())
# there). It follows the time series like any filter. RESOLUTION sets the facets per grain.
# Both ways are checked in Debian's ParaView 5.11 by `make paraview-test`
# (tests/render/paraview_check.py).
#
# Outside ParaView (VTK's Python, Debian python3-vtk9):
#   /usr/bin/python3 docs/paraview_shapes.py particles_000010.vtu shapes_000010.vtp [RESOLUTION]
import math
import sys

import vtk

RESOLUTION = 12  # latitude bands; 2 x RESOLUTION meridians


def _spow(v, e):
    return math.copysign(abs(v) ** e, v)


def surfaces(grid, resolution=RESOLUTION):
    """vtkPolyData of triangulated surfaces, one closed mesh per point of `grid`."""
    pd = grid.GetPointData()
    shape, quat = pd.GetArray("shape"), pd.GetArray("quaternion")
    ids = pd.GetArray("id")
    out = vtk.vtkPolyData()
    if shape is None or quat is None:
        raise RuntimeError("the input needs point arrays 'shape' and 'quaternion' (grains particles_*.vtu)")
    nphi, ntheta = resolution, 2 * resolution
    pts, tris = vtk.vtkPoints(), vtk.vtkCellArray()
    pts.SetDataTypeToDouble()
    pid = vtk.vtkIdTypeArray()
    pid.SetName("id")
    for i in range(grid.GetNumberOfPoints()):
        c = grid.GetPoint(i)
        rxp, rxm, ryp, rym, rzp, rzm, e1, e2 = (shape.GetComponent(i, k) for k in range(8))
        w, x, y, z = (quat.GetComponent(i, k) for k in range(4))
        n = math.sqrt(w * w + x * x + y * y + z * z) or 1.0
        w, x, y, z = w / n, x / n, y / n, z / n
        R = ((1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
             (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
             (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)))
        base = pts.GetNumberOfPoints()

        def put(theta, phi):
            # the same parametrisation as grains' PolySuperellipsoid::surface_point
            ct, st, cp, sp = math.cos(theta), math.sin(theta), math.cos(phi), math.sin(phi)
            px = _spow(ct, e1) * abs(cp) ** e2
            py = _spow(st, e1) * abs(cp) ** e2
            pz = _spow(sp, e2)
            px *= rxp if px >= 0 else rxm
            py *= ryp if py >= 0 else rym
            pz *= rzp if pz >= 0 else rzm
            pts.InsertNextPoint(c[0] + R[0][0] * px + R[0][1] * py + R[0][2] * pz,
                                c[1] + R[1][0] * px + R[1][1] * py + R[1][2] * pz,
                                c[2] + R[2][0] * px + R[2][1] * py + R[2][2] * pz)
            pid.InsertNextValue(int(ids.GetTuple1(i)) if ids is not None else i)

        put(0.0, -math.pi / 2)
        for a in range(1, nphi):
            phi = -math.pi / 2 + math.pi * a / nphi
            for b in range(ntheta):
                put(2 * math.pi * b / ntheta, phi)
        put(0.0, math.pi / 2)
        south, north = base, pts.GetNumberOfPoints() - 1

        def ring(a, b):
            return base + 1 + (a - 1) * ntheta + (b % ntheta)

        for b in range(ntheta):
            tris.InsertNextCell(3, (south, ring(1, b + 1), ring(1, b)))
            tris.InsertNextCell(3, (north, ring(nphi - 1, b), ring(nphi - 1, b + 1)))
        for a in range(1, nphi - 1):
            for b in range(ntheta):
                tris.InsertNextCell(3, (ring(a, b), ring(a, b + 1), ring(a + 1, b + 1)))
                tris.InsertNextCell(3, (ring(a, b), ring(a + 1, b + 1), ring(a + 1, b)))
    out.SetPoints(pts)
    out.SetPolys(tris)
    out.GetPointData().AddArray(pid)
    return out


# ParaView's Programmable Filter: ParaView 5.11 runs the script as the body of a function
# whose local is `self` (older versions made it a global), with __name__ == "__main__", so
# `self` is looked up by name, not in globals(). Pasted through exec(open(...).read()) the
# definitions above are locals of that exec, which surfaces() (looking up globals) cannot
# see: they are made globals first.
try:
    _filter = self  # noqa: F821 (ParaView defines self)
except NameError:
    _filter = None
if _filter is not None and hasattr(_filter, "GetPolyDataOutput"):
    globals().update({k: v for k, v in locals().items() if k in ("math", "vtk", "RESOLUTION", "_spow", "surfaces")})
    _filter.GetPolyDataOutput().ShallowCopy(surfaces(_filter.GetInputDataObject(0, 0)))
elif __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit("usage: python3 paraview_shapes.py particles.vtu out.vtp [RESOLUTION]")
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(sys.argv[1])
    reader.Update()
    poly = surfaces(reader.GetOutput(), int(sys.argv[3]) if len(sys.argv) > 3 else RESOLUTION)
    writer = vtk.vtkXMLPolyDataWriter()
    writer.SetFileName(sys.argv[2])
    writer.SetInputData(poly)
    if writer.Write() != 1:
        sys.exit("cannot write " + sys.argv[2])
    print("%s: %d grains, %d triangles" % (sys.argv[2], reader.GetOutput().GetNumberOfPoints(), poly.GetNumberOfCells()))
