"""meshcat's server, bound to one address (127.0.0.1 unless told), that dies with its parent.

meshcat-python's own ``meshcat-server`` serves its web page on every interface
(tornado's ``listen`` without an address): anyone on the network could open a
replay. This entry point runs the same ``ZMQWebSocketBridge`` with the web
server bound to ``--host``, and prints the two lines meshcat's launcher prints
(``zmq_url=...``, ``web_url=...``) so a Visualizer can connect to it.

Run as ``python -m biped_pin.viewer.server [--host ADDRESS]``.
"""

from __future__ import annotations

import argparse
import functools
import os
import signal
import sys

from biped_pin.lifetime import exit_with_parent


def main(argv: list[str] | None = None) -> int:
    """Serve until killed."""
    parser = argparse.ArgumentParser(prog="python -m biped_pin.viewer.server")
    parser.add_argument("--host", default="127.0.0.1", help="address the web page is served on (default 127.0.0.1)")
    args = parser.parse_args(argv)
    exit_with_parent(os.getppid())  # the server dies with the process that started it (kill -9 included)
    import tornado.web
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    listen = tornado.web.Application.listen
    tornado.web.Application.listen = functools.partialmethod(listen, address=args.host)  # type: ignore[method-assign,assignment]
    bridge = ZMQWebSocketBridge(host="127.0.0.1")  # the ZMQ socket is for this machine's clients only
    bridge.web_url = bridge.web_url.replace("127.0.0.1", f"[{args.host}]" if ":" in args.host else args.host)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
