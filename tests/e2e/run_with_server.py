#!/usr/bin/env python3
"""Runs pytest with a gearrattle-server up: starts the server (port 0, SQLite cache in a
temporary directory), exports GEARRATTLE_SERVER and GEARRATTLE_E2E_REQUIRE_SERVER=1, runs
`python -m pytest ARGS...`, and stops the server whatever happens.

    run_with_server.py SERVER_BINARY -- PYTEST_ARGS...
"""

import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from server_process import ServerProcess  # noqa: E402


def main(argv):
    if len(argv) < 3 or argv[2] != "--":
        print(__doc__, file=sys.stderr)
        return 2
    server_binary, pytest_args = argv[1], argv[3:]
    with tempfile.TemporaryDirectory(prefix="gearrattle-e2e-") as directory:
        server = ServerProcess(server_binary, os.path.join(directory, "c.sqlite"),
                               os.path.join(directory, "server.log"))
        try:
            address = server.start()
            environment = dict(os.environ, GEARRATTLE_SERVER=address,
                               GEARRATTLE_E2E_REQUIRE_SERVER="1")
            return subprocess.call([sys.executable, "-m", "pytest", *pytest_args],
                                   env=environment)
        finally:
            server.stop()
            if os.path.exists(server.log_path):
                # The server's log, for a failing run's post-mortem in the CTest output.
                with open(server.log_path, encoding="utf-8") as log:
                    sys.stdout.write("--- server log ---\n" + log.read())


if __name__ == "__main__":
    sys.exit(main(sys.argv))
