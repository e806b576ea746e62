"""crashlab: open, scriptable crash-occupant simulation on Exudyn."""

__version__ = "0.1.0"
