# catalyst_live.py - a Catalyst script for the Catalyst Live test: no extracts, no
# rendering; Live is switched on by MPSFLOW_CATALYST_LIVE=1 (as in pipelines/*.py).
import os

from paraview import catalyst
from paraview.simple import *  # noqa: F401,F403

producer = TrivialProducer(registrationName='input')

options = catalyst.Options()
options.GlobalTrigger = 'TimeStep'
if os.environ.get('MPSFLOW_CATALYST_LIVE', '0') not in ('', '0'):
    options.EnableCatalystLive = 1
    options.CatalystLiveTrigger = 'TimeStep'
    options.CatalystLiveURL = os.environ.get('MPSFLOW_CATALYST_LIVE_URL', 'localhost:22222')
