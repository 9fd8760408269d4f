"""``python -m editor`` is the ``planefx`` command."""
import sys

from planefx.editor.cli import main

sys.exit(main())
