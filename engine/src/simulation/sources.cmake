# Sources of the simulation layer.
