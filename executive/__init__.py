"""The kitchen executive: loads recipes and scenes, runs the behaviour tree,
listens for abort requests and writes the run report."""
