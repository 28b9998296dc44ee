"""``python -m wingslevel``: the command line."""

from wingslevel.cli import main

raise SystemExit(main())
