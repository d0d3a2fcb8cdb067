"""The lighting model and the node groups built from it.

``equation/`` is the model itself, Blender-free. The modules here turn its expressions into
node trees: ``node_builder`` (Math / Vector Math / Mix nodes in any tree), ``shader_model``
(per pixel), ``geometry_model`` (per vertex / face, Geometry Nodes), ``sources`` (the
driven per-light and per-scene groups), ``library`` (the Add-menu groups), with
``group_sockets`` and ``drivers`` as their tools. Nothing here imports from ``addon/``.
"""
