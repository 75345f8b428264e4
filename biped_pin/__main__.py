"""``python -m biped_pin``: the command line."""

import sys

try:
    from biped_pin.cli import main
except KeyboardInterrupt:  # Ctrl-C while the command line loads: no traceback
    sys.stderr.write("biped-pin: interrupted\n")
    raise SystemExit(130) from None

raise SystemExit(main())
