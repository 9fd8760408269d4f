"""``python -m planefx`` is the ``planefx`` command."""
import sys

from planefx.editor.cli import main

sys.exit(main())
