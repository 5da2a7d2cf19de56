"""The uniform plate the scaling and memory benchmarks run: one spacing throughout (fine = coarse),
the sphere a quarter of the plate's length from its edge, pictures off."""


def uniform_plate_scene(name, size, spacing, fracture, end_time):
    return {
        "name": name,
        "plate": {"size": size},
        "impactor": {"edge_distance": size[0] / 4},
        "mesh": {"fine_spacing": spacing, "coarse_spacing": spacing},
        "fracture": {"enabled": fracture},
        "time": {"end_time": end_time},
        "output": {"pictures": False},
    }
