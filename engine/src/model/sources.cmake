# Sources of the model layer.
