"""ggncs-mb: spacecraft GNC simulation with multi-body and flexible dynamics on exudyn.

``GGNCS_EXUDYN_FAST=1`` in the environment makes the package load exudyn's build without range
checks (``sys.exudynFast``; measured 20 % faster on the hinged-panel case), as long as nothing has
imported exudyn before. It is off by default: a wrong index then crashes the interpreter instead of
raising an error.
"""

import os
import sys
from importlib.metadata import PackageNotFoundError, version

if os.environ.get("GGNCS_EXUDYN_FAST") == "1" and "exudyn" not in sys.modules:
    sys.exudynFast = True

try:
    __version__ = version("ggncs-mb")
except PackageNotFoundError:  # running from a source tree that was not installed
    __version__ = "0.0.0+source"
