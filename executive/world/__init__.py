"""The simulated HSR world: everything a real robot could not observe stays in this package."""
