"""Opens a wheatdem .pvd collection with ParaView's own readers and checks what it got.

Run with pvpython (scripts/check-paraview.sh does):  pvpython scripts/check_pvd.py RESULTS/frames.pvd

wheatdem writes its .vtp and .pvd files by hand, so the only real proof that ParaView reads them
is ParaView. Checks, at the last time step: the reader reported no errors, the data has points,
and the sphere arrays radius and velocity are there. Exits non-zero, saying why, otherwise.
"""

import os
import sys


def fail(message):
    print(f"check_pvd: FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def main(argv):
    if len(argv) != 2:
        print("usage: pvpython check_pvd.py FILE.pvd", file=sys.stderr)
        return 2
    path = os.path.abspath(argv[1])
    if not os.path.isfile(path):
        fail(f"no such file: {path}")

    # VTK readers report a malformed file through the output window, not by raising: collect
    # those messages so that a half-read file fails the check instead of printing and passing.
    from vtkmodules.vtkCommonCore import vtkOutputWindow, vtkStringOutputWindow

    # pvpython sends Python's own print() through the output window too, so the capture is
    # undone before anything is printed.
    previous = vtkOutputWindow.GetInstance()
    messages = vtkStringOutputWindow()
    vtkOutputWindow.SetInstance(messages)

    from paraview import simple

    reader = simple.PVDReader(FileName=path)
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues) if reader.TimestepValues is not None else []
    if isinstance(reader.TimestepValues, float):  # a single time step comes back as a scalar
        times = [reader.TimestepValues]
    last = times[-1] if times else 0.0
    reader.UpdatePipeline(time=last)

    vtkOutputWindow.SetInstance(previous)
    log = messages.GetOutput()
    if "ERROR" in log or "Error" in log:
        fail(f"the reader reported errors:\n{log}")

    info = reader.GetDataInformation()
    points = info.GetNumberOfPoints()
    arrays = list(reader.PointData.keys())
    print(f"check_pvd: {path}: {len(times)} time steps, last t = {last:g} s, "
          f"{points} points, {info.GetNumberOfCells()} cells, point arrays {arrays}")
    if points <= 0:
        fail("no points at the last time step")
    for name in ("radius", "velocity"):
        if name not in arrays:
            fail(f"point array '{name}' missing")
    lo, hi = reader.PointData["radius"].GetRange()
    if not (0.0 < lo <= hi):
        fail(f"radius range [{lo}, {hi}] m is not positive")
    if reader.PointData["velocity"].GetNumberOfComponents() != 3:
        fail("velocity does not have 3 components")
    print(f"check_pvd: OK (radius {lo:g} .. {hi:g} m)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
