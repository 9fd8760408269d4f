"""``python -m editor`` is the ``planefx`` command."""
import sys

from editor.cli import main

sys.exit(main())
