# particles.py - in-situ view of the particles coloured by speed (ParaView 5.9+ style
# Catalyst script).
#
# The fluid and wall particles (adaptors/catalyst.h: source 'input'; ghosts have no vertex
# cell and are not drawn) as points coloured by |u| / U, the whole domain in view.
#
# Output (relative to the extracts folder, which mpsflow sets to RUN/catalyst):
#   particles/particles_STEP.png
#
# Catalyst Live as in vorticity.py (MPSFLOW_CATALYST_LIVE=1).
import os

from paraview import catalyst
from paraview.simple import *  # noqa: F401,F403 (the Catalyst script convention)

# ---- settings: extract path, image, window and camera (one place) -------------------
EXTRACT_PNG = 'particles/particles_{timestep:08d}.png'
IMAGE_SIZE = [1250, 600]              # pixels (width, height)
WINDOW = None                         # (x0, x1, y0, y1) in m; None = the whole domain
POINT_SIZE = 3.0                      # pixels
SPEED_RANGE_U = (0.0, 1.5)            # colour map of |u| / U
BACKGROUND = [1.0, 1.0, 1.0]          # white

OUT = os.environ.get('PARAVIEW_OVERRIDE_EXTRACTS_OUTPUT_DIRECTORY', '.')
os.makedirs(os.path.join(OUT, os.path.dirname(EXTRACT_PNG)), exist_ok=True)

# ---- the case (field data of the input, adaptors/catalyst.h) ------------------------
producer = TrivialProducer(registrationName='input')
producer.UpdatePipeline()


def case(name):
    """One of the adaptor's field-data constants (dx, d, u_ref, centre_x, ...)."""
    return producer.FieldData[name].GetRange(0)[0]


U = case('u_ref')
X0, X1, Y0, Y1 = WINDOW or (0.0, case('length'), 0.0, case('height'))

# ---- pipeline (the image needs an X display: without one ParaView's render view aborts
# the process, so the script then does nothing but say so) --------------------------------
RENDER = bool(os.environ.get('DISPLAY'))
if not RENDER:
    print('%s: no X display (DISPLAY unset): no PNG images; run under `xvfb-run -a`' % __name__)
speed = Calculator(registrationName='speed', Input=producer)
speed.ResultArrayName = 'speed_over_u'
speed.Function = 'mag(velocity)/%.17g' % U

if RENDER:
    view = CreateView('RenderView')
    view.ViewSize = IMAGE_SIZE
    view.Background = BACKGROUND
    view.UseColorPaletteForBackground = 0
    view.OrientationAxesVisibility = 0
    view.CameraParallelProjection = 1
    view.CameraPosition = [0.5 * (X0 + X1), 0.5 * (Y0 + Y1), 10.0 * (Y1 - Y0)]
    view.CameraFocalPoint = [0.5 * (X0 + X1), 0.5 * (Y0 + Y1), 0.0]
    view.CameraViewUp = [0.0, 1.0, 0.0]
    view.CameraParallelScale = 0.5 * max(Y1 - Y0, (X1 - X0) * IMAGE_SIZE[1] / IMAGE_SIZE[0])

    shown = Show(speed, view)
    shown.Representation = 'Points'
    shown.PointSize = POINT_SIZE
    ColorBy(shown, ('POINTS', 'speed_over_u'))
    lut = GetColorTransferFunction('speed_over_u')
    lut.ApplyPreset('Turbo', True)
    lut.RescaleTransferFunction(*SPEED_RANGE_U)
    lut.AutomaticRescaleRangeMode = 'Never'
    bar = GetScalarBar(lut, view)
    bar.Title = '|u| / U'
    bar.ComponentTitle = ''
    bar.TitleColor = bar.LabelColor = [0.0, 0.0, 0.0]
    shown.SetScalarBarVisibility(view, True)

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
