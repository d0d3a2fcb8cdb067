"""Shaders for other engines, printed from the material's pruned expression graph
(``model.material_color``) by ``code_printer``: what the material does not use is not in
them.

- 'GLSL': GLSL 1.20 in the compatibility profile, a drop-in for the fixed-function pipeline
  of a legacy GL program: it reads gl_Vertex, gl_Normal, gl_ModelViewMatrix, gl_NormalMatrix
  and gl_ModelViewProjectionMatrix and lights in eye space as GL does (§2.14.1), per pixel
  for Phong shading, per vertex (gl_FrontColor / gl_BackColor) for Gouraud and flat.
- 'GLSL_ES': GLSL ES 1.00 as three.js's ShaderMaterial takes it (WebGL 1 and 2): three.js
  declares ``position``, ``normal``, ``modelViewMatrix``, ``normalMatrix`` and
  ``projectionMatrix`` and the fragment precision, so the text uses them undeclared.
- 'GODOT': a Godot 4 spatial shader, ``render_mode unshaded``, lit in view space (Godot's
  VERTEX and NORMAL in ``fragment()``, MODELVIEW_MATRIX in ``vertex()``); ALBEDO is the
  colour sRGB-decoded, since Godot encodes it for the screen and GL showed its value as is.

Every light and material value is a uniform named after its GL name (``gl_state``), in eye
space; the light's GL values are turned into what the graph reads (the unit vector toward
a sun, the spot's axis, cos GL_SPOT_CUTOFF) at the top of the lighting function.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from . import gl_state, model
from .code_printer import literal, print_graph
from .expr import VECTOR, const, input_, inputs_of, normalize

TARGETS = ("GLSL", "GLSL_ES", "GODOT")
FUNCTION = "lit_color"
_POSITION, _NORMAL = "position", "normal"  # the lighting function's parameters (eye space)


@dataclass(frozen=True)
class Shader:
    """The files of one shader (by extension: '.vert' and '.frag', or '.gdshader') and the
    uniforms it declares (name → GLSL type), in declaration order."""

    files: dict[str, str]
    uniforms: dict[str, str]


def _uniform_type(value: gl_state.GLValue) -> str:
    if value.is_color or value.size == 3:
        return "vec3"
    return "vec4" if value.size == 4 else "float"


@dataclass(frozen=True)
class _Lighting:
    """The lighting function's text and what it reads."""

    helpers: list[str]
    function: str
    uniforms: dict[str, str]


def _bindings(names: set[str], lights: tuple[model.LightFeatures, ...]
              ) -> tuple[dict[str, str], list[str], dict[str, str]]:
    """The code of each graph input, the locals that derive light fields from GL's values,
    and the uniforms they read."""
    code = {_POSITION: _POSITION, _NORMAL: _NORMAL}
    derived: list[str] = []
    uniforms: dict[str, str] = {}

    def uniform(name: str, value: gl_state.GLValue) -> str:
        uniforms[name] = _uniform_type(value)
        return name

    light_fields = {v.field: v for v in gl_state.LIGHT_VALUES.values() if v.field}
    material_fields = {v.field: v for v in gl_state.MATERIAL_VALUES.values()}
    ambient = gl_state.LIGHT_MODEL_VALUES["GL_LIGHT_MODEL_AMBIENT"]
    for name in sorted(names - set(code), key=_input_order):
        if name == "global_ambient":
            code[name] = uniform(gl_state.light_model_uniform(ambient.gl_name), ambient)
        elif name.startswith("m_"):
            value = material_fields[name[2:]]
            code[name] = uniform(gl_state.material_uniform(value.gl_name), value)
        else:
            head, field = name.split("_", 1)
            index = int(head[1:])
            if field in light_fields:
                value = light_fields[field]
                code[name] = uniform(gl_state.light_uniform(index, value.gl_name), value)
                continue
            local = f"light{index}_{field}"
            expression = _derived(index, field, lights[index].type, uniform)
            kind = "vec3" if model.LIGHT_FIELDS[field] == VECTOR else "float"
            derived.append(f"    {kind} {local} = {expression};")
            code[name] = local
    return code, derived, uniforms


def _derived(index: int, field: str, light_type: str, uniform) -> str:
    """A light field the graph reads, from the GL values it comes from (§2.14.1)."""
    values = gl_state.LIGHT_VALUES

    def of(gl_name: str) -> str:
        return uniform(gl_state.light_uniform(index, gl_name), values[gl_name])

    if field == "position":  # a local light: P_pli with w ≠ 0, in eye space
        position = of("GL_POSITION")
        return f"{position}.xyz / {position}.w"
    if field == "axis" and light_type == "SUN":  # w = 0: the direction toward the light
        return f"normalize({of('GL_POSITION')}.xyz)"
    if field == "axis":  # the spot's +Z axis: against GL_SPOT_DIRECTION
        return f"-normalize({of('GL_SPOT_DIRECTION')})"
    assert field == "cos_cutoff", field
    return f"cos(radians({of('GL_SPOT_CUTOFF')}))"


def _input_order(name: str) -> tuple[int, int, str]:
    """Light model, then material, then the lights in GL order."""
    if name == "global_ambient":
        return (0, 0, name)
    if name.startswith("m_"):
        return (1, 0, name)
    head = name.split("_", 1)[0]
    return (2, int(head[1:]), name)


def _lighting(scene: model.SceneFeatures, material: model.MaterialFeatures) -> _Lighting:
    position = input_(_POSITION, VECTOR)
    # The eye is at the origin looking along −Z: the view vector is (0, 0, 1) unless the
    # viewer is local (GL_LIGHT_MODEL_LOCAL_VIEWER), then toward the eye.
    view = normalize(position * -1.0) if scene.local_viewer else const((0.0, 0.0, 1.0))
    surface = model.Surface(position=position, normal=input_(_NORMAL, VECTOR), view=view)
    color = model.material_color(scene, material, surface)
    code, derived, uniforms = _bindings(inputs_of([color]), scene.lights)
    printed = print_graph([color], code)
    body = [*derived, *printed.statements, f"    return {printed.outputs[0]};"]
    function = "\n".join([f"vec3 {FUNCTION}(vec3 {_POSITION}, vec3 {_NORMAL}) {{", *body, "}"])
    ordered = dict(sorted(uniforms.items(), key=lambda item: _uniform_order(item[0])))
    return _Lighting(printed.helpers, function, ordered)


def _uniform_order(name: str) -> tuple[int, int, str]:
    if name.startswith("u_light_model"):
        return (0, 0, name)
    if name.startswith("u_material"):
        return (1, 0, name)
    index = int(name.removeprefix("u_light").split("_", 1)[0])
    return (2, index, name)


def _value_literal(kind: str, value: list[float] | float) -> str:
    if isinstance(value, list):
        return f"{kind}({', '.join(literal(v) for v in value)})"
    return literal(value)


def _declarations(uniforms: Mapping[str, str],
                  values: Mapping[str, list[float] | float] | None = None) -> list[str]:
    if values is None:
        return [f"uniform {kind} {name};" for name, kind in uniforms.items()]
    return [f"uniform {kind} {name} = {_value_literal(kind, values[name])};"
            for name, kind in uniforms.items()]


def _join(*parts: str | list[str]) -> str:
    lines: list[str] = []
    for part in parts:
        lines.extend([part] if isinstance(part, str) else part)
    return "\n".join(lines).strip() + "\n"


def shader(target: str, scene: model.SceneFeatures, material: model.MaterialFeatures,
           per_pixel: bool, *, flat: bool = False, title: str = "",
           values: Mapping[str, list[float] | float] | None = None) -> Shader:
    """The shader of one material in ``target`` (:data:`TARGETS`): lit per pixel, or per
    vertex (``flat``: one colour per face, for the dialects that can say so). ``values``
    (uniform name → value) become the Godot uniforms' defaults."""
    if target not in TARGETS:
        raise ValueError(f"unknown shader target {target!r} (one of {', '.join(TARGETS)})")
    lighting = _lighting(scene, material)
    header = f"// GL Lighting: {title}" if title else "// GL Lighting"
    if flat and target != "GODOT":
        header += ("\n// Flat: " + ("call glShadeModel(GL_FLAT): GL takes each face's provoking "
                   "vertex colour" if target == "GLSL" else "WebGL 1 has no flat varyings: "
                   "give each face its own vertices with the face normal")
                   + " (the look lights each face at its centre)")
    if target == "GODOT":
        return Shader({".gdshader": _godot(lighting, scene, per_pixel, flat, header, values)},
                      lighting.uniforms)
    printer = _glsl if target == "GLSL" else _glsl_es
    vertex, fragment = printer(lighting, scene, per_pixel, header)
    return Shader({".vert": vertex, ".frag": fragment}, lighting.uniforms)


def _glsl(lighting: _Lighting, scene: model.SceneFeatures, per_pixel: bool,
          header: str) -> tuple[str, str]:
    version = "#version 120"
    uniforms = _declarations(lighting.uniforms)
    function = [*lighting.helpers, lighting.function]
    eye = ["    vec4 eye = gl_ModelViewMatrix * gl_Vertex;",
           "    vec3 eye_position = eye.xyz / eye.w;"]
    if per_pixel:
        vertex = _join(version, header + " (per pixel: vertex stage)", "",
                       "varying vec3 v_position;  // eye space",
                       "varying vec3 v_normal;  // eye space", "", "void main() {", eye,
                       "    v_position = eye_position;",
                       "    v_normal = gl_NormalMatrix * gl_Normal;",
                       "    gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex;", "}")
        facing = (["    if (!gl_FrontFacing) eye_normal = -eye_normal;  // two-sided"]
                  if scene.two_sided else [])
        fragment = _join(version, header + " (per pixel: fragment stage)", "", uniforms,
                         "varying vec3 v_position;", "varying vec3 v_normal;", "", function,
                         "", "void main() {",
                         "    vec3 eye_normal = normalize(v_normal);", facing,
                         f"    gl_FragColor = vec4({FUNCTION}(v_position, eye_normal), 1.0);",
                         "}")
        return vertex, fragment
    back = ([f"    gl_BackColor = vec4({FUNCTION}(eye_position, -eye_normal), 1.0);"
             "  // glEnable(GL_VERTEX_PROGRAM_TWO_SIDE)"] if scene.two_sided else [])
    vertex = _join(version, header + " (per vertex: vertex stage; glShadeModel GL_SMOOTH "
                   "or GL_FLAT picks the colours' interpolation)", "", uniforms, "",
                   function, "", "void main() {", eye,
                   "    vec3 eye_normal = normalize(gl_NormalMatrix * gl_Normal);",
                   f"    gl_FrontColor = vec4({FUNCTION}(eye_position, eye_normal), 1.0);",
                   back, "    gl_Position = gl_ModelViewProjectionMatrix * gl_Vertex;", "}")
    fragment = _join(version, header + " (per vertex: fragment stage)", "",
                     "void main() {", "    gl_FragColor = gl_Color;", "}")
    return vertex, fragment


def _glsl_es(lighting: _Lighting, scene: model.SceneFeatures, per_pixel: bool,
             header: str) -> tuple[str, str]:
    note = ("// three.js ShaderMaterial (GLSL ES 1.00): three.js declares position, normal, "
            "modelViewMatrix, normalMatrix, projectionMatrix and the precision")
    uniforms = _declarations(lighting.uniforms)
    function = [*lighting.helpers, lighting.function]
    eye = ["    vec4 eye = modelViewMatrix * vec4(position, 1.0);"]
    if per_pixel:
        vertex = _join(header + " (per pixel: vertex shader)", note, "",
                       "varying vec3 v_position;  // eye space",
                       "varying vec3 v_normal;  // eye space", "", "void main() {", eye,
                       "    v_position = eye.xyz / eye.w;",
                       "    v_normal = normalMatrix * normal;",
                       "    gl_Position = projectionMatrix * eye;", "}")
        facing = (["    if (!gl_FrontFacing) eye_normal = -eye_normal;  // two-sided "
                   "(side: THREE.DoubleSide)"] if scene.two_sided else [])
        fragment = _join(header + " (per pixel: fragment shader)", note, "", uniforms,
                         "varying vec3 v_position;", "varying vec3 v_normal;", "", function,
                         "", "void main() {",
                         "    vec3 eye_normal = normalize(v_normal);", facing,
                         f"    gl_FragColor = vec4({FUNCTION}(v_position, eye_normal), 1.0);",
                         "}")
        return vertex, fragment
    varyings = ["varying vec3 v_color;", *(["varying vec3 v_back_color;"]
                                           if scene.two_sided else [])]
    back = ([f"    v_back_color = {FUNCTION}(eye_position, -eye_normal);"]
            if scene.two_sided else [])
    vertex = _join(header + " (per vertex: vertex shader)", note, "", uniforms, varyings, "",
                   function, "", "void main() {", eye,
                   "    vec3 eye_position = eye.xyz / eye.w;",
                   "    vec3 eye_normal = normalize(normalMatrix * normal);",
                   f"    v_color = {FUNCTION}(eye_position, eye_normal);", back,
                   "    gl_Position = projectionMatrix * eye;", "}")
    color = "gl_FrontFacing ? v_color : v_back_color" if scene.two_sided else "v_color"
    fragment = _join(header + " (per vertex: fragment shader)", note, "", varyings, "",
                     "void main() {", f"    gl_FragColor = vec4({color}, 1.0);", "}")
    return vertex, fragment


# GL's colour is what the framebuffer holds and the monitor shows (three.js's ShaderMaterial
# writes gl_FragColor to the canvas as it is); Godot takes ALBEDO as linear and encodes it
# to sRGB for the screen, so the shader decodes first (the sRGB EOTF, IEC 61966-2-1).
_DECODE = "framebuffer_to_linear"
_GODOT_DECODE = (
    f"vec3 {_DECODE}(vec3 c) {{\n"
    "    // the screen shows GL's value: Godot encodes ALBEDO to sRGB, so decode it first\n"
    "    vec3 low = c / 12.92;\n"
    "    vec3 high = pow((max(c, vec3(0.04045)) + 0.055) / 1.055, vec3(2.4));\n"
    "    return mix(low, high, step(vec3(0.04045), c));\n"
    "}")


def _godot(lighting: _Lighting, scene: model.SceneFeatures, per_pixel: bool, flat: bool,
           header: str, values: Mapping[str, list[float] | float] | None) -> str:
    head = [header, "shader_type spatial;",
            "// unshaded: ALBEDO is the colour; cull_disabled: both sides drawn, as in GL",
            "render_mode unshaded, cull_disabled;", "", *_declarations(lighting.uniforms,
                                                                       values)]
    function = ["", *lighting.helpers, lighting.function, "", _GODOT_DECODE, ""]
    # Godot flips NORMAL on back faces when both sides are drawn; GL's one-sided lighting
    # lights them with the front normal, two-sided with the flipped one.
    if per_pixel:
        normal = ("normalize(NORMAL)" if scene.two_sided
                  else "FRONT_FACING ? normalize(NORMAL) : -normalize(NORMAL)")
        return _join(head, function, "void fragment() {",
                     f"    vec3 eye_normal = {normal};",
                     f"    ALBEDO = {_DECODE}({FUNCTION}(VERTEX, eye_normal));", "}")
    qualifier = "flat " if flat else ""  # the provoking vertex's colour, as GL_FLAT
    varyings = [f"varying {qualifier}vec3 v_color;",
                *([f"varying {qualifier}vec3 v_back_color;"] if scene.two_sided else [])]
    back = ([f"    v_back_color = {FUNCTION}(eye_position, -eye_normal);"]
            if scene.two_sided else [])
    color = "FRONT_FACING ? v_color : v_back_color" if scene.two_sided else "v_color"
    return _join(head, varyings, function, "void vertex() {",
                 "    vec3 eye_position = (MODELVIEW_MATRIX * vec4(VERTEX, 1.0)).xyz;",
                 "    vec3 eye_normal = normalize(MODELVIEW_NORMAL_MATRIX * NORMAL);",
                 f"    v_color = {FUNCTION}(eye_position, eye_normal);", back, "}", "",
                 "void fragment() {", f"    ALBEDO = {_DECODE}({color});", "}")
