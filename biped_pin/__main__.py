"""``python -m biped_pin``: the command line."""

from biped_pin.console import run

run()
