"""The lighting model: terms, the expression type and the backends built from them.

Nothing here imports from ``addon/``; only the node builders touch ``bpy``.
"""
