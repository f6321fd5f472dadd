"""Console scripts: offline simulation, bag analysis, the demo and the stack runner."""
