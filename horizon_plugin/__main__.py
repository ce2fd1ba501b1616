"""``python -m horizon_plugin``: the ``horizon`` command line."""

from horizon_plugin.cli.main import main

raise SystemExit(main())
