# Sources of the physics layer.
