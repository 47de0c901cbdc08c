"""executive: a behaviour-tree task executive that declutters surfaces with a simulated HSR."""

__version__ = "0.1.0"
