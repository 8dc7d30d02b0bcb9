# Render one bagnold snapshot with ParaView (pvbatch, offscreen): the cell seen from the
# side (x to the right, z up), every particle a sphere of its radius, coloured by its
# velocity along x, the shear direction.
# Usage: pvbatch --force-offscreen-rendering scripts/render-snapshot.py RUN_DIR OUT.png [INDEX]
#   RUN_DIR  a `bagnold run` output folder with snapshots.pvd (output.snapshots_every_*)
#   INDEX    which snapshot of the series (default -1, the last)
# Debian: apt-get install -y paraview python3-paraview (pvbatch).
import sys

from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetColorTransferFunction,
                             GetScalarBar, Glyph, PVDReader, SaveScreenshot, Show)

run, png = sys.argv[1], sys.argv[2]
index = int(sys.argv[3]) if len(sys.argv) > 3 else -1
series = PVDReader(FileName=f"{run}/snapshots.pvd")
time = series.TimestepValues[index]
spheres = Glyph(Input=series, GlyphType="Sphere")
spheres.ScaleArray = ["POINTS", "radius_m"]
spheres.ScaleFactor = 2.0  # the glyph sphere has radius 0.5: scaled by 2r, radius r
spheres.GlyphMode = "All Points"
spheres.GlyphType.ThetaResolution = 16
spheres.GlyphType.PhiResolution = 16
view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [760, 940]
view.ViewTime = time
view.UseColorPaletteForBackground = 0
view.Background = [1, 1, 1]
view.OrientationAxesVisibility = 0
shown = Show(spheres, view)
ColorBy(shown, ("POINTS", "velocity_m_per_s", "X"))
lut = GetColorTransferFunction("velocity_m_per_s")
lut.ApplyPreset("Cool to Warm", True)
shown.SetScalarBarVisibility(view, True)
bar = GetScalarBar(lut, view)
bar.Title = "velocity x (m/s)"
bar.ComponentTitle = ""
bar.TitleColor = bar.LabelColor = [0, 0, 0]
bar.WindowLocation = "Any Location"
bar.Orientation = "Horizontal"
bar.Position = [0.3, 0.02]
bar.ScalarBarLength = 0.4
view.ResetCamera()
camera = view.GetActiveCamera()
camera.SetFocalPoint(*view.CameraFocalPoint)
camera.SetPosition(view.CameraFocalPoint[0], view.CameraFocalPoint[1] - 3.0,
                   view.CameraFocalPoint[2])
camera.SetViewUp(0, 0, 1)
view.ResetCamera()
camera.Zoom(1.2)
SaveScreenshot(png, view, ImageResolution=[760, 940])
print(f"{png}: snapshot at t = {time:.6g} s of {run}/snapshots.pvd")
