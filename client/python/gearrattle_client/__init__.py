"""Thin Python client of gearrattle-server.

The generated stubs (gearrattle/v1/gearrattle_pb2*.py, google/rpc/*_pb2.py) are built by
the CMake target ``python_stubs`` into ``<build>/python``; put that directory and
``client/python`` on PYTHONPATH::

    PYTHONPATH=build/release/python:client/python python3 -c \\
        "import gearrattle_client as g; print(g.Client().steady_state()['status'])"
"""

from gearrattle_client.client import Client, GearRattleError, model_spec

__all__ = ["Client", "GearRattleError", "model_spec"]
