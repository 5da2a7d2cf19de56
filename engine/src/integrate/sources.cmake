# Sources of the integrate layer.
