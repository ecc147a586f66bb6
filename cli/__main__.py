"""``python -m crestline``: the same as the ``crestline`` command."""

from .command import main

raise SystemExit(main())
