"""Live view of the wheelclimb diagnostics in Foxglove."""
