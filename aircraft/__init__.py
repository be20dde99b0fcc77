"""Aircraft that jsblin knows by name: one folder per aircraft (TOML and reference data).

Shipped inside the package as ``jsblin.aircraft_data`` so an installed jsblin never
reads the source tree at run time.
"""
