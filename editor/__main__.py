"""``python -m editor`` is the ``planefx`` command."""
import sys

from planefx.cli import main

sys.exit(main())
