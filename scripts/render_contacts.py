# Renders a biaxial run's contact network from results.xdmf with ParaView (offscreen):
# the contacts as lines between disc centres, coloured by bond status
# (0 intact, 1 broken in tension, 2 broken in shear, 3 crushed, 4 unbonded).
#   xvfb-run -a pvpython scripts/render_contacts.py DIR/results.xdmf OUT.png [SNAPSHOT]
import sys

from paraview.simple import (ColorBy, CreateView, GetColorTransferFunction, Render, SaveScreenshot,
                             Show, Xdmf3ReaderS, ExtractBlock)

path, png = sys.argv[1], sys.argv[2]
reader = Xdmf3ReaderS(FileName=[path])
reader.UpdatePipelineInformation()
times = list(reader.TimestepValues)
time = times[int(sys.argv[3])] if len(sys.argv) > 3 else times[-1]
reader.UpdatePipeline(time)
x0, x1, y0, y1, _, _ = reader.GetDataInformation().GetBounds()
width = 1000
height = max(200, int(width * (y1 - y0) / max(x1 - x0, 1e-12)))
view = CreateView("RenderView")
view.ViewSize = [width + 250, height]
view.ViewTime = time
view.OrientationAxesVisibility = 0
view.Background = [1.0, 1.0, 1.0]
try:
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass
lines = Show(reader, view)
ColorBy(lines, ("CELLS", "bond_status"))
lut = GetColorTransferFunction("bond_status")
lut.InterpretValuesAsCategories = 1
lut.Annotations = ["0", "intact", "1", "broken in tension", "2", "broken in shear", "3", "crushed", "4", "unbonded"]
lut.IndexedColors = [0.1, 0.6, 0.1, 0.9, 0.1, 0.1, 0.1, 0.2, 0.9, 0.9, 0.6, 0.0, 0.75, 0.75, 0.75]
lines.LineWidth = 2.0
lines.SetScalarBarVisibility(view, True)
view.CameraParallelProjection = 1
view.ResetCamera()
view.CameraPosition = [0.5 * (x0 + x1), 0.5 * (y0 + y1), 1.0]
view.CameraFocalPoint = [0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.0]
view.CameraViewUp = [0.0, 1.0, 0.0]
view.CameraParallelScale = 0.52 * (y1 - y0)
Render(view)
SaveScreenshot(png, view, ImageResolution=[width + 250, height])
print(f"wrote {png} (axial strain {time:.4f})")
