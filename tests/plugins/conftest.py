"""Plugin tests import the bundled plugins' modules (``fog``, ``outline``) by file name."""
import sys
from pathlib import Path

PLUGINS = Path(__file__).resolve().parents[2] / "plugins"
if str(PLUGINS) not in sys.path:
    sys.path.insert(0, str(PLUGINS))
