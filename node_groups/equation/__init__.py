"""The GL lighting equation without Blender: the expression type (``expr``), the terms as the
spec writes them (``terms``), the whole equation of one material pruned to what a scene uses
(``model``), the GL parameters and their defaults (``parameters``), the numpy evaluator
(``numpy_backend``, ``numpy_shading``) and the conversions between GL values and Blender's
physical units (``physical``).

Nothing here imports ``bpy`` or anything outside this package
(``tests/equation/test_equation_pure.py`` imports every module in a Python without Blender);
the node builders one level up turn the same expressions into shader and Geometry Nodes groups.
"""
