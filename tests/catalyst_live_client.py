#!/usr/bin/pvpython
"""catalyst_live_client.py - a headless Catalyst Live client (what `paraview --live PORT`
does, without the GUI), for the Catalyst Live test.

usage: pvpython catalyst_live_client.py PORT OUT.json
  Listens on PORT (paraview/live.py ConnectToCatalyst), waits for the simulation to
  connect, extracts its source 'input' (the particles) and writes
  {"points": N, "arrays": [...]} to OUT.json; exits 0 once the particles arrived, 1 if
  nothing came within 90 s.
"""
import json
import sys
import time

from paraview import live
from paraview.simple import *  # noqa: F401,F403

port, out = int(sys.argv[1]), sys.argv[2]
link = live.ConnectToCatalyst('127.0.0.1', port)  # not 'localhost': a minimal root may lack /etc/hosts
deadline = time.time() + 90
src, points = None, 0
while time.time() < deadline:
    live.ProcessServerNotifications()
    insitu = link.GetInsituProxyManager()
    # the simulation's source exists once it has connected and run its script
    if src is None and insitu is not None and insitu.GetProxy('sources', 'input') is not None:
        src = live.ExtractCatalystData(link, 'input')
    if src is not None:
        src.UpdatePipeline()
        points = src.GetDataInformation().GetNumberOfPoints()
        if points > 0:
            break
    time.sleep(0.02)
arrays = list(src.PointData.keys()) if src is not None and points > 0 else []
with open(out, 'w') as f:
    json.dump({"points": points, "arrays": arrays}, f)
print("catalyst_live_client: %d points, arrays %s" % (points, arrays))
sys.exit(0 if points > 0 else 1)
