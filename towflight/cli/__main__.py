"""``python -m towflight.cli``: the ``towflight`` command."""

import sys

from towflight.cli import main

sys.exit(main())
