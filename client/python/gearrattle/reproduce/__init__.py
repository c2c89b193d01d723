"""The paper's figures 4-14 and claims, computed through a running gearrattle-server.

    python3 -m gearrattle.reproduce --address HOST:PORT [--out out]

writes out/figures/figNN_*.png and, beside each, the CSV of the numbers it draws (see
gearrattle.reproduce.paper for what each figure holds and docs/validation.md for what
they show).
"""
