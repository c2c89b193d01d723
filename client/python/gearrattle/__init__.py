"""gearrattle: the Python client of gearrattle-server, and the paper's reproduction.

    from gearrattle import Client
    with Client("127.0.0.1:50051") as client:
        result = client.steady(load_ratio=0.5, damping="linear")
        print(result["status"], result["x_max_m"])

    python3 -m gearrattle.reproduce --address 127.0.0.1:50051 --out out

The generated stubs are the subpackages gearrattle.v1 (the API) and gearrattle._rpc
(google.rpc and the health messages). Installed, they sit in this package's directory;
from a build tree they sit in <build>/python/gearrattle, which this package's __path__
takes in (pkgutil.extend_path: every `gearrattle` directory on sys.path contributes), so
PYTHONPATH=<build>/python:client/python works without installing anything.
"""

import pkgutil

__path__ = pkgutil.extend_path(__path__, __name__)

from gearrattle.client import DEFAULT_ADDRESS, Client  # noqa: E402
from gearrattle.driveline import Driveline  # noqa: E402
from gearrattle.errors import GearRattleError  # noqa: E402
from gearrattle.model import model_spec  # noqa: E402
from gearrattle.results import SAMPLE_COLUMNS, collect_sweep  # noqa: E402
from gearrattle.system import System  # noqa: E402

__version__ = "0.1.0"
__all__ = ["Client", "Driveline", "GearRattleError", "DEFAULT_ADDRESS", "SAMPLE_COLUMNS", "System",
           "collect_sweep", "model_spec"]
