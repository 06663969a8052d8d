# vorticity.py - in-situ vorticity of the wake (ParaView 5.9+ style Catalyst script).
#
# The particles (adaptors/catalyst.h: source 'input', point array 'velocity') are
# interpolated to a uniform grid around the body with ParaView's PointVolumeInterpolator
# and a Gaussian kernel (vtkGaussianKernel, radius footprint):
#     u(x) = sum_j w_j u_j / sum_j w_j,   w_j = exp(-s |x - x_j|^2 / R^2) for |x - x_j| <= R,
# R = KERNEL_RADIUS_DX dx = 3 dx and sharpness s = 4, i.e. a Gaussian of standard deviation
# sigma = R / sqrt(2 s) = 1.06 dx truncated at 2.8 sigma (about 28 particles inside R).
# Wall particles (velocity 0 on the no-slip body) take part, so the grid sees the body.
# The Gradient filter (central differences on the grid) gives the vorticity vector; its z
# component omega = dv/dx - du/dy (1/s) is written as 'omega', and omega D/U as
# 'omega_d_over_u'. Flow in +x past the body: omega < 0 above it, > 0 below.
#
# Outputs (relative to the extracts folder, which mpsflow sets to RUN/catalyst):
#   vorticity/vorticity_STEP.pvti the grid: velocity, omega, omega_d_over_u (ImageData)
#   vorticity/vorticity_STEP.png  omega D/U in colour with black contour lines, body grey
# Open the .pvti files in ParaView (File > Open: the vorticity_..pvti group is one series).
#
# Catalyst Live: with MPSFLOW_CATALYST_LIVE=1 in the environment the script connects to
# a ParaView client listening at MPSFLOW_CATALYST_LIVE_URL (default localhost:22222;
# start `paraview --live 22222` first; README.md, "In-situ visualisation").
import os

from paraview import catalyst
from paraview.simple import *  # noqa: F401,F403 (the Catalyst script convention)

# ---- settings: extract paths, image, window and camera, kernel (one place) ----------
EXTRACT_VTI = 'vorticity/vorticity_{timestep:08d}.pvti'
EXTRACT_PNG = 'vorticity/vorticity_{timestep:08d}.png'
IMAGE_SIZE = [1000, 600]              # pixels (width, height)
WINDOW_D = (-2.0, 6.0, -2.4, 2.4)     # grid and camera: x0, x1, y0, y1 in D about the centre
GRID_SPACING_DX = 1.0                 # grid spacing / dx
KERNEL_RADIUS_DX = 3.0                # Gaussian kernel radius R / dx
KERNEL_SHARPNESS = 4.0                # s in exp(-s r^2 / R^2)
COLOUR_RANGE_U_OVER_D = 4.0           # colour map over omega D/U in [-this, this]
CONTOURS_U_OVER_D = [-4, -2, -1, -0.5, 0.5, 1, 2, 4]  # contour lines of omega D/U
BACKGROUND = [1.0, 1.0, 1.0]          # white

# Extractors do not create folders: make the ones named above in the extracts folder.
OUT = os.environ.get('PARAVIEW_OVERRIDE_EXTRACTS_OUTPUT_DIRECTORY', '.')
for _path in (EXTRACT_VTI, EXTRACT_PNG):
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

# ---- pipeline ---------------------------------------------------------------------------
grid = PointVolumeInterpolator(registrationName='grid', Input=producer,
                               Source='Bounded Volume')
grid.Kernel = 'GaussianKernel'
grid.Kernel.KernelFootprint = 'Radius'
grid.Kernel.Radius = KERNEL_RADIUS_DX * DX
grid.Kernel.Sharpness = KERNEL_SHARPNESS
grid.NullPointsStrategy = 'Closest Point'
# The bounded volume must have a thickness: two layers at z = +-EPS (weights of particles
# at z = 0 all scale by the same factor there, so each layer is the 2D interpolation),
# then the layer z = -EPS is kept as a 2D image.
EPS = 1e-3 * H
grid.Source.Origin = [X0, Y0, -EPS]
grid.Source.Scale = [(NX - 1) * H, (NY - 1) * H, 2 * EPS]
grid.Source.RefinementMode = 'Use resolution'
grid.Source.Resolution = [NX - 1, NY - 1, 1]
plane = ExtractSubset(registrationName='plane', Input=grid)
plane.VOI = [0, NX - 1, 0, NY - 1, 0, 0]

gradient = Gradient(registrationName='gradient', Input=plane)
gradient.ScalarArray = ['POINTS', 'velocity']
gradient.ComputeGradient = 0
gradient.ComputeVorticity = 1
gradient.VorticityArrayName = 'vorticity_vector'

omega = Calculator(registrationName='omega', Input=gradient)
omega.ResultArrayName = 'omega'
omega.Function = 'vorticity_vector_Z'
omega_nd = Calculator(registrationName='omega_nd', Input=omega)
omega_nd.ResultArrayName = 'omega_d_over_u'
omega_nd.Function = 'omega*%.17g' % (D / U)
fields = PassArrays(registrationName='fields', Input=omega_nd)
fields.PointDataArrays = ['velocity', 'omega', 'omega_d_over_u']

vti = CreateExtractor('VTI', fields, registrationName='vti')
vti.Trigger = 'TimeStep'
vti.Writer.FileName = EXTRACT_VTI
# inline base64 (DataMode Binary), not an appended block: with Debian 12's current libexpat
# (2.5.0-1+deb12u5) VTK's XML readers fail on appended data, raw ("not well-formed (invalid
# token)") and base64 ("junk after document element") alike; measured (docs/insitu.md)
vti.Writer.DataMode = 'Binary'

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

    shown = Show(fields, view)
    shown.Representation = 'Slice'
    ColorBy(shown, ('POINTS', 'omega_d_over_u'))
    lut = GetColorTransferFunction('omega_d_over_u')
    lut.ApplyPreset('Cool to Warm', True)
    lut.RescaleTransferFunction(-COLOUR_RANGE_U_OVER_D, COLOUR_RANGE_U_OVER_D)
    lut.AutomaticRescaleRangeMode = 'Never'
    bar = GetScalarBar(lut, view)
    bar.Title = 'omega D/U'
    bar.ComponentTitle = ''
    bar.TitleColor = bar.LabelColor = [0.0, 0.0, 0.0]
    shown.SetScalarBarVisibility(view, True)

    lines = Contour(registrationName='contours', Input=fields)
    lines.ContourBy = ['POINTS', 'omega_d_over_u']
    lines.Isosurfaces = CONTOURS_U_OVER_D
    lines_shown = Show(lines, view)
    lines_shown.ColorArrayName = ['POINTS', '']
    lines_shown.AmbientColor = lines_shown.DiffuseColor = [0.0, 0.0, 0.0]
    lines_shown.LineWidth = 1.5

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
