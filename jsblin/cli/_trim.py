"""``jsblin trim AIRCRAFT CONDITION-FLAGS``."""
