"""``jsblin conditions AIRCRAFT``: the aircraft's named flight conditions as a table."""
