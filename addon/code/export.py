"""The look as code: :func:`generate` returns the text of each file for a target, from the
scene's current state (``gl_scene``) and each material's pruned graph (``shader_code``);
:func:`write_files` puts them beside a path.

- 'GLSL', 'GLSL_ES': ``<stem>.vert``, ``<stem>.frag`` and ``<stem>.json`` (every uniform
  and its current value), one set per material and shading (``<stem>_<material>…`` when
  there are several);
- 'GODOT': ``<stem>.gdshader`` (the current values are the uniforms' defaults) and its
  ``.json``;
- 'GL_CALLS': ``<stem>.c``, the light model and lights once, then a block per material.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path

import bpy

from ...node_groups.equation import gl_calls, gl_state, shader_code
from ...node_groups.equation.gl_state import MAX_LIGHTS
from .. import look
from ..core import scene_reader
from ..core.reporting import Outcome
from .gl_scene import SceneState, read

TARGETS = (*shader_code.TARGETS, "GL_CALLS")


@dataclass
class CodeExport(Outcome):
    """The files of an export: name suffix (appended to the stem) → text."""

    files: dict[str, str] = field(default_factory=dict)

    def summary(self, target: str) -> str:
        return f"{target}: {len(self.files)} file(s)"


def _uses(scene: bpy.types.Scene, objects: list[bpy.types.Object] | None
          ) -> dict[bpy.types.Material | None, list[str]]:
    """Each material the objects draw with (None: an empty slot, GL's default material)
    and the shadings it is drawn with, in a stable order."""
    drawn = [o for o in (objects if objects is not None else scene_reader.scene_objects(scene))
             if o.type in scene_reader.SURFACE_TYPES]
    shadings, _ = look.object_shadings(scene, drawn)
    uses: dict[bpy.types.Material | None, list[str]] = {}
    for obj in sorted(drawn, key=lambda o: o.name):
        slots = [slot.material for slot in obj.material_slots] or [None]
        for material in slots:
            modes = uses.setdefault(material, [])
            if shadings[obj.name_full] not in modes:
                modes.append(shadings[obj.name_full])
    return uses


def _identifier(name: str) -> str:
    return re.sub(r"\W+", "_", name).strip("_") or "material"


def _state(scene: bpy.types.Scene, material: bpy.types.Material | None, shading: str,
           view_layer: bpy.types.ViewLayer | None) -> SceneState:
    read_state = read(scene, material, view_layer)
    read_state.state.shade_model = gl_state.SHADE_MODEL_OF[shading]
    return read_state


def shade_model(scene: bpy.types.Scene) -> str:
    """glShadeModel's value for the scene's shading (Phong: GL_SMOOTH, per vertex in GL)."""
    return gl_state.SHADE_MODEL_OF[scene.gl_lighting.shading]


def generate(scene: bpy.types.Scene, target: str,
             objects: list[bpy.types.Object] | None = None,
             view_layer: bpy.types.ViewLayer | None = None) -> CodeExport:
    """The files of ``target`` (:data:`TARGETS`) for the materials ``objects`` draw with
    (default: every object of the scene), as ``view_layer`` renders the lights now."""
    if target not in TARGETS:
        raise ValueError(f"unknown target {target!r} (one of {', '.join(TARGETS)})")
    uses = _uses(scene, objects)
    export = CodeExport()
    if not uses:
        uses = {None: [scene.gl_lighting.shading]}
        export.warnings.append("no object to light: GL's default material is written")
    if target == "GL_CALLS":
        _gl_calls(scene, uses, view_layer, export)
        return export
    several = len(uses) > 1
    for material, shadings in uses.items():
        name = material.name if material is not None else "GL default material"
        for shading in shadings:
            suffix = f"_{_identifier(name)}" if several else ""
            suffix += f"_{shading.lower()}" if len(shadings) > 1 else ""
            found = _state(scene, material, shading, view_layer)
            export.warnings.extend(n for n in found.notes if n not in export.warnings)
            values = gl_state.uniform_values(found.state)
            program = shader_code.shader(
                target, found.features, found.material_features, shading == "PHONG",
                flat=shading == "FLAT", title=f"material '{name}', {shading.title()} shading",
                values=values)
            for extension, text in program.files.items():
                export.files[suffix + extension] = text
            export.files[suffix + ".json"] = json.dumps({
                "target": target, "material": name, "shading": shading,
                "view": scene.camera.name if scene.camera else None,
                "uniforms": {u: values[u] for u in program.uniforms}}, indent=2) + "\n"
    return export


def _gl_calls(scene: bpy.types.Scene, uses: dict[bpy.types.Material | None, list[str]],
              view_layer: bpy.types.ViewLayer | None, export: CodeExport) -> None:
    states = [(material, shading, _state(scene, material, shading, view_layer))
              for material, shadings in uses.items() for shading in shadings]
    first = states[0][2]
    notes = list(first.notes)
    count = len(first.state.lights)
    if count > MAX_LIGHTS:
        left_out = ", ".join(f"'{n}'" for n in first.light_names[MAX_LIGHTS:])
        notes.append(f"{count} lights: GL has {MAX_LIGHTS}, the first {MAX_LIGHTS} are "
                     f"written; left out: {left_out}")
        first.state.lights = {i: v for i, v in first.state.lights.items() if i < MAX_LIGHTS}
    features = first.features
    if features.specular_model == "PHONG":
        notes.append("the scene's specular is Phong (r·v): GL computes Blinn (n·h), so GL "
                     "draws other highlights")
    if not features.clamp:
        notes.append("the scene does not clamp: GL clamps every lit colour to [0, 1]")
    if any(shading == "PHONG" for _, shading, _ in states):
        notes.append("Phong shading (per pixel) has no GL 1.x call: glShadeModel(GL_SMOOTH) "
                     "lights per vertex (the GLSL export lights per pixel)")
    for material, _, found in states:
        shininess = found.state.material["GL_SHININESS"][0]
        if shininess > 128.0:
            name = material.name if material is not None else "GL default material"
            notes.append(f"material '{name}': GL_SHININESS {shininess:g} is beyond GL's "
                         "0–128 (GL_INVALID_VALUE: GL ignores the call)")
    export.warnings.extend(notes)

    def label(material: bpy.types.Material | None, shading: str) -> str:
        name = material.name if material is not None else "GL default material"
        return name + (f" ({shading.title()})" if len(uses[material]) > 1 else "")

    camera = f", view of camera '{scene.camera.name}'" if scene.camera else ""
    export.files[".c"] = gl_calls.write(
        first.state, first.light_names, label(states[0][0], states[0][1]), notes,
        f"scene '{scene.name}'{camera}",
        others=[(label(m, s), found.state) for m, s, found in states[1:]])


def write_files(export: CodeExport, filepath: str) -> list[Path]:
    """Write the files beside ``filepath`` (its extension replaced); their paths."""
    base = Path(bpy.path.abspath(filepath))
    stem = base.with_suffix("") if base.suffix else base
    written = []
    for suffix, text in export.files.items():
        path = stem.parent / (stem.name + suffix)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        written.append(path)
    return written
