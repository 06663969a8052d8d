# streamlines.py - in-situ streamlines around the body (ParaView 5.9+ style Catalyst script).
#
# The particle velocities (adaptors/catalyst.h: source 'input', point array 'velocity')
# are interpolated to a uniform grid around the body exactly as in vorticity.py
# (PointVolumeInterpolator, Gaussian kernel of radius R = 3 dx and sharpness 4, grid
# spacing dx), and streamlines of that field are traced (StreamTracer, Runge-Kutta 4-5,
# both directions) from two seed lines: one across the oncoming flow, 1.5 D upstream of
# the body centre (SEED_UPSTREAM_D), and one across the near wake just behind the body
# (SEED_WAKE_D), which picks up the recirculating streamlines behind it.
#
# Outputs (relative to the extracts folder, which mpsflow sets to RUN/catalyst):
#   streamlines/streamlines_STEP.pvtp the lines with velocity and speed (PolyData)
#   streamlines/streamlines_STEP.png  the lines coloured by speed / U, body grey
#
# Catalyst Live as in vorticity.py (MPSFLOW_CATALYST_LIVE=1).
import os

from paraview import catalyst
from paraview.simple import *  # noqa: F401,F403 (the Catalyst script convention)

# ---- settings: extract paths, image, window and camera, seeds (one place) -----------
EXTRACT_VTP = 'streamlines/streamlines_{timestep:08d}.pvtp'
EXTRACT_PNG = 'streamlines/streamlines_{timestep:08d}.png'
IMAGE_SIZE = [1000, 600]              # pixels (width, height)
WINDOW_D = (-2.0, 6.0, -2.4, 2.4)     # grid and camera: x0, x1, y0, y1 in D about the centre
GRID_SPACING_DX = 1.0                 # grid spacing / dx
KERNEL_RADIUS_DX = 3.0                # Gaussian kernel radius R / dx
KERNEL_SHARPNESS = 4.0                # s in exp(-s r^2 / R^2)
SEED_UPSTREAM_D = (-1.5, -2.0, 2.0, 40)  # x, y0, y1 (D about the centre), seed count
SEED_WAKE_D = (0.7, -0.6, 0.6, 12)       # the same, just behind the body
SPEED_RANGE_U = (0.0, 1.5)            # colour map of |u| / U
BACKGROUND = [1.0, 1.0, 1.0]          # white

OUT = os.environ.get('PARAVIEW_OVERRIDE_EXTRACTS_OUTPUT_DIRECTORY', '.')
for _path in (EXTRACT_VTP, EXTRACT_PNG):
    os.makedirs(os.path.join(OUT, os.path.dirname(_path)), exist_ok=True)

# ---- the case (field data of the input, adaptors/catalyst.h) ------------------------
producer = TrivialProducer(registrationName='input')
producer.UpdatePipeline()


def case(name):
    """One of the adaptor's field-data constants (dx, d, u_ref, centre_x, ...)."""
    return producer.FieldData[name].GetRange(0)[0]


DX, D, U = case('dx'), case('d'), case('u_ref')
XC, YC = case('centre_x'), case('centre_y')
X0, X1 = max(XC + WINDOW_D[0] * D, 0.0), min(XC + WINDOW_D[1] * D, case('length'))
Y0, Y1 = max(YC + WINDOW_D[2] * D, 0.0), min(YC + WINDOW_D[3] * D, case('height'))
H = GRID_SPACING_DX * DX
NX, NY = int(round((X1 - X0) / H)) + 1, int(round((Y1 - Y0) / H)) + 1

# ---- pipeline: the grid (as vorticity.py), then the tracers -----------------------------
grid = PointVolumeInterpolator(registrationName='grid', Input=producer,
                               Source='Bounded Volume')
grid.Kernel = 'GaussianKernel'
grid.Kernel.KernelFootprint = 'Radius'
grid.Kernel.Radius = KERNEL_RADIUS_DX * DX
grid.Kernel.Sharpness = KERNEL_SHARPNESS
grid.NullPointsStrategy = 'Closest Point'
EPS = 1e-3 * H  # two layers z = +-EPS, the 2D interpolation each (see vorticity.py)
grid.Source.Origin = [X0, Y0, -EPS]
grid.Source.Scale = [(NX - 1) * H, (NY - 1) * H, 2 * EPS]
grid.Source.RefinementMode = 'Use resolution'
grid.Source.Resolution = [NX - 1, NY - 1, 1]
plane = ExtractSubset(registrationName='plane', Input=grid)
plane.VOI = [0, NX - 1, 0, NY - 1, 0, 0]


def tracer(name, seed):
    x, y0, y1, n = seed
    t = StreamTracer(registrationName=name, Input=plane, SeedType='Line')
    t.Vectors = ['POINTS', 'velocity']
    t.SeedType.Point1 = [XC + x * D, YC + y0 * D, 0.0]
    t.SeedType.Point2 = [XC + x * D, YC + y1 * D, 0.0]
    t.SeedType.Resolution = n - 1
    t.IntegrationDirection = 'BOTH'
    t.IntegratorType = 'Runge-Kutta 4-5'
    t.MaximumStreamlineLength = 2.0 * (X1 - X0)
    return t


lines = AppendDatasets(registrationName='lines', Input=[tracer('upstream', SEED_UPSTREAM_D),
                                                          tracer('wake', SEED_WAKE_D)])
speed = Calculator(registrationName='speed', Input=lines)
speed.ResultArrayName = 'speed_over_u'
speed.Function = 'mag(velocity)/%.17g' % U
surface = ExtractSurface(registrationName='surface', Input=speed)

vtp = CreateExtractor('VTP', surface, registrationName='vtp')
vtp.Trigger = 'TimeStep'
vtp.Writer.FileName = EXTRACT_VTP
# inline base64 (DataMode Binary), not an appended block: with Debian 12's current libexpat
# (2.5.0-1+deb12u5) VTK's XML readers fail on appended data, raw ("not well-formed (invalid
# token)") and base64 ("junk after document element") alike; measured (docs/insitu.md)
vtp.Writer.DataMode = 'Binary'

# ---- image (needs an X display: without one ParaView's render view aborts the process) ---
RENDER = bool(os.environ.get('DISPLAY'))
if not RENDER:
    print('%s: no X display (DISPLAY unset): no PNG images; run under `xvfb-run -a`' % __name__)
if RENDER:
    view = CreateView('RenderView')
    view.ViewSize = IMAGE_SIZE
    view.Background = BACKGROUND
    view.UseColorPaletteForBackground = 0
    view.OrientationAxesVisibility = 0
    view.CameraParallelProjection = 1
    view.CameraPosition = [0.5 * (X0 + X1), 0.5 * (Y0 + Y1), 10.0 * D]
    view.CameraFocalPoint = [0.5 * (X0 + X1), 0.5 * (Y0 + Y1), 0.0]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.CameraParallelScale = 0.5 * max(Y1 - Y0, (X1 - X0) * IMAGE_SIZE[1] / IMAGE_SIZE[0])

    shown = Show(surface, view)
    ColorBy(shown, ('POINTS', 'speed_over_u'))
    shown.LineWidth = 2.0
    lut = GetColorTransferFunction('speed_over_u')
    lut.ApplyPreset('Viridis (matplotlib)', True)
    lut.RescaleTransferFunction(*SPEED_RANGE_U)
    lut.AutomaticRescaleRangeMode = 'Never'
    bar = GetScalarBar(lut, view)
    bar.Title = '|u| / U'
    bar.ComponentTitle = ''
    bar.TitleColor = bar.LabelColor = [0.0, 0.0, 0.0]
    shown.SetScalarBarVisibility(view, True)

    if case('body') > 0.5:
        body = Plane(registrationName='body')
        body.Origin = [XC - 0.5 * D, YC - 0.5 * D, 0.01 * D]
        body.Point1 = [XC + 0.5 * D, YC - 0.5 * D, 0.01 * D]
        body.Point2 = [XC - 0.5 * D, YC + 0.5 * D, 0.01 * D]
        body_shown = Show(body, view)
        body_shown.AmbientColor = body_shown.DiffuseColor = [0.5, 0.5, 0.5]

    png = CreateExtractor('PNG', view, registrationName='png')
    png.Trigger = 'TimeStep'
    png.Writer.FileName = EXTRACT_PNG
    png.Writer.ImageResolution = IMAGE_SIZE
    png.Writer.OverrideColorPalette = ''

# ---- Catalyst options -------------------------------------------------------------------
options = catalyst.Options()
options.GlobalTrigger = 'TimeStep'
if os.environ.get('MPSFLOW_CATALYST_LIVE', '0') not in ('', '0'):
    options.EnableCatalystLive = 1
    options.CatalystLiveTrigger = 'TimeStep'
    options.CatalystLiveURL = os.environ.get('MPSFLOW_CATALYST_LIVE_URL', 'localhost:22222')
