"""The jsbsim package, imported here once for the flight layer, quietly, and its stock root."""

from __future__ import annotations

import os
from pathlib import Path

os.environ.setdefault("JSBSIM_DEBUG", "0")
import jsbsim

__all__ = ["JSBSIM_ROOT", "JSBSIM_VERSION", "jsbsim"]

#: The jsbsim package's own root: stock aircraft, engines, systems and scripts.
JSBSIM_ROOT = Path(jsbsim.get_default_root_dir())
#: The jsbsim package's version.
JSBSIM_VERSION: str = jsbsim.__version__
