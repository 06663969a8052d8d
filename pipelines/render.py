"""render.py - one image of a run through a state file's view (for the figures).

usage: pvbatch [--disable-xdisplay-test] pipelines/render.py RUN --state NAME --out PNG
               [--time T] [--crop X0 X1 Y0 Y1] [--size W H] [--csv CSV]
  RUN    a run folder (config.ini, particles.hdf.series and snapshots/, means.hdf)
  NAME   particles | vorticity | streamlines | pressure: the view of pipelines/state_NAME.py
  T      physical time in s of the snapshot to show (the nearest one is used and printed;
         default the last); ignored by pressure (the time means)
  crop   the window in x/D, y/D of the paper's frame (origin at the domain's lower-left
         corner; the paper's body centre is at 7, 6); the field views compute their grid
         over it. Default: the state's own (-2 D to 6 D and -2.4 D to 2.4 D about the body;
         the whole domain for particles)
  W H    image size in pixels (default 1200 650)
  CSV    also write the data shown as CSV: one row per point, its arrays (SI units, and the
         dimensionless ones by name: omega_d_over_u, speed_over_u, cp_mean) and its
         coordinates position:0, position:1 (m, the run's frame)
Prints one line: the image, the state, the time shown. Exit 0; 2 on bad usage or a run
file that is missing or unreadable (one message naming it); 1 if ParaView fails to write.
Images need an X display: on a headless machine run under `xvfb-run -a -s -noreset`, with
pvbatch's --disable-xdisplay-test (an X server that resets between ParaView's connections
makes it abort under load, "bad X server connection", exit 134; docs/paraview.md).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import flowviz  # noqa: E402 (found beside this file)
from paraview.simple import *  # noqa: E402,F401,F403


class Usage(argparse.ArgumentParser):
    def error(self, message):
        sys.stderr.write('render.py: %s\n%s' % (message, __doc__))
        sys.stderr.flush()
        os._exit(2)  # not sys.exit: see the end of this file


def main(argv):
    p = Usage(add_help=False)
    p.add_argument('run')
    p.add_argument('--state', required=True, choices=flowviz.STATES)
    p.add_argument('--out', required=True)
    p.add_argument('--time', type=float)
    p.add_argument('--crop', type=float, nargs=4, metavar=('X0', 'X1', 'Y0', 'Y1'))
    p.add_argument('--size', type=int, nargs=2, default=[1200, 650], metavar=('W', 'H'))
    p.add_argument('--csv')
    a = p.parse_args(argv)
    if a.crop and not (a.crop[0] < a.crop[1] and a.crop[2] < a.crop[3]):
        p.error('--crop %g %g %g %g: want X0 < X1 and Y0 < Y1' % tuple(a.crop))
    if min(a.size) < 16 or max(a.size) > 8192:
        p.error('--size %d %d: each within [16, 8192]' % tuple(a.size))
    if not os.environ.get('DISPLAY'):
        p.error('no X display (DISPLAY unset): ParaView renders through GLX here; '
                'run under `xvfb-run -a`')
    try:
        case = flowviz.case_from_run(a.run)
        window_d = None
        if a.crop:  # x/D, y/D of the paper's frame -> D about the body centre
            cx, cy = case.centre_x / case.d, case.centre_y / case.d
            window_d = (a.crop[0] - cx, a.crop[1] - cx, a.crop[2] - cy, a.crop[3] - cy)
        built = flowviz.build_state(a.state, os.path.abspath(a.run), time=a.time,
                                    size=a.size, window_d=window_d)
    except flowviz.RunError as e:
        sys.stderr.write('render.py: %s\n' % e)
        return 2
    view = built['view']
    Render(view)
    if not SaveScreenshot(a.out, view, ImageResolution=list(a.size)):
        sys.stderr.write('render.py: %s: ParaView could not write the image\n' % a.out)
        return 1
    if a.csv:
        # the points' coordinates as an array: the CSV writer leaves them out for images
        where = Calculator(registrationName='position', Input=built['source'])
        where.ResultArrayName = 'position'
        where.Function = 'coords'
        where.UpdatePipeline(built['time'] or 0.0)
        SaveData(a.csv, proxy=where, Precision=9)  # returns nothing in 5.11: check the file
        if not os.path.isfile(a.csv):
            sys.stderr.write('render.py: %s: ParaView could not write the data\n' % a.csv)
            return 1
    t = built['time']
    print('render.py: %s: state %s, %s%s' % (
        a.out, a.state, built['array'],
        '' if t is None else ', t = %.6g s (%.4g D/U)' % (t, t * case.u / case.d)))
    return 0


if __name__ == '__main__':
    code = main(sys.argv[1:])
    if code:
        # sys.exit from pvbatch with a render view alive crashes in ParaView 5.11's teardown
        # (SIGSEGV, exit 139; measured): leave at once instead, the files being closed
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
