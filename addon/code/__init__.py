"""The look as code for other engines (``export``: GLSL 1.20, GLSL ES for three.js, Godot 4
shaders printed from each material's expression graph, and GL 1.x calls), GL calls read back
in (``gl_import``), the scene as GL state between them (``gl_scene``), the operators and the
panel section.

    bpy.ops.gl_lighting.export_code(target='GLSL', filepath='//look')
    bpy.ops.gl_lighting.import_code(text='glLightfv(GL_LIGHT0, GL_DIFFUSE, d); …')
    files = code.generate(scene, 'GL_CALLS').files   # the text, without writing a file
"""

from __future__ import annotations

from . import operators
from .export import TARGETS, CodeExport, generate, write_files
from .gl_import import ImportOutcome, import_calls

__all__ = ["TARGETS", "CodeExport", "ImportOutcome", "generate", "import_calls",
           "write_files"]

register, unregister = operators.register, operators.unregister
