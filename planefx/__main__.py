"""``python -m planefx`` is the ``planefx`` command."""
import sys

from planefx.cli import main

sys.exit(main())
