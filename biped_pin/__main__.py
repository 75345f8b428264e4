"""``python -m biped_pin``: the command line."""

from biped_pin.cli import main

raise SystemExit(main())
