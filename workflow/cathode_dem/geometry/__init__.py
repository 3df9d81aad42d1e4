"""The scaled extruder of rule geometry, one job per module.

``lab`` reads the lab parameters, ``dimensions`` scales them, ``meshes`` grids each
part, ``meshcheck`` checks the grids as LIGGGHTS would, ``stl`` writes and reads them,
``build`` assembles all of it into the STL files and geometry.json.
"""


class GeometryError(ValueError):
    """A geometry parameter or mesh that LIGGGHTS would reject or that would break the model."""
