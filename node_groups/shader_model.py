"""Per-pixel (Phong-shaded) model groups: the pruned equation of :mod:`model` as a shader
node group, shared by every material with the same features in the same scene.
"""

from __future__ import annotations

import hashlib
from dataclasses import replace

import bpy

from .equation import model, terms
from .equation.expr import (
    VECTOR,
    Expr,
    const,
    dot,
    input_,
    inputs_of,
    labelled,
    labels_scoped,
    less_than,
    normalize,
)
from .group_sockets import SocketSpec, built, ensure_group, group_io, mark_built
from .material_sockets import material_sockets
from .node_builder import connect, emit
from .sources import (
    GEOMETRY_TREE,
    GROUP_NODE,
    KIND_SUFFIX,
    SHADER_TREE,
    LightSource,
    bind_sources,
    drive_light_field,
    light_signature,
    reads_only,
    scene_signature,
    socket_targets,
)

MODEL_PREFIX = "GL Model · "
COLOR = "Color"
# The term passes (``Scene.gl_lighting.term_passes``): the model group's outputs, and the
# AOVs they are written to, by term (emission, then model.TERMS).
TERM_PASSES = {"emission": "GL Emission", "ambient": "GL Ambient", "diffuse": "GL Diffuse",
               "specular": "GL Specular"}
FEATURES_KEY = "gl_lighting_features"  # custom property: the features a model group encodes


def model_group_name(scene: bpy.types.Scene, scene_features: model.SceneFeatures,
                     material_features: model.MaterialFeatures,
                     sources: list[LightSource], term_passes: bool = False) -> str:
    """A stable name: the same scene, lights and features give the same group."""
    identity = repr((scene.name_full, scene_features, material_features,
                     [(s.object.name_full, s.name) for s in sources], [s.mode for s in sources]))
    if term_passes:
        identity += " term passes"
    digest = hashlib.sha1(identity.encode()).hexdigest()[:6]
    return f"{MODEL_PREFIX}{len(sources)} lights · {_terms_letters(material_features)} · {digest}"


def _terms_letters(material_features: model.MaterialFeatures) -> str:
    return "".join(letter for letter, on in (
        ("E", material_features.emission), ("A", material_features.ambient),
        ("D", material_features.diffuse), ("S", material_features.specular)) if on) or "-"


# --- the term group: one light's contribution, shared by every light and material alike ---

TERM_PREFIX = "GL Term · "
# A term group's outputs: att·spot times each bracket term (model.TERMS), and their sum.
TERM_OUTPUTS = {name: name.capitalize() for name in model.TERMS}
_SURFACE_INPUTS = ("position", "normal", "view")
SUM = "sum"  # the term group's input: the colour so far, to which its Color output adds


def _term_socket(input_name: str) -> str:
    """The term group's socket for a model input: "position", "light diffuse", "material
    shininess" (light 0's inputs stand for whichever light the group node serves)."""
    if input_name.startswith("L0_"):
        return "light " + input_name[3:]
    if input_name.startswith("m_"):
        return "material " + input_name[2:]
    return input_name


def term_group_name(light: model.LightFeatures, material_features: model.MaterialFeatures,
                    specular_model: str, tree_type: str = SHADER_TREE) -> str:
    identity = repr((light, material_features, specular_model))
    digest = hashlib.sha1(identity.encode()).hexdigest()[:6]
    return (f"{TERM_PREFIX}{light.type.title()} · {_terms_letters(material_features)} · "
            f"{digest}{KIND_SUFFIX[tree_type]}")


@labels_scoped
def build_term_group(light: model.LightFeatures, material_features: model.MaterialFeatures,
                     scene_features: model.SceneFeatures, tree_type: str = SHADER_TREE
                     ) -> bpy.types.NodeTree:
    """att·spot·[a_m·a_l + (n⊙l) d_m·d_l + f (n⊙h)^s s_m·s_l] of one light (§2.12.1), from
    the shading point (position, lighting normal, view vector), the material's values and
    the light's fields. Every light with the same features under every material with the
    same features uses this one group, so a material's tree holds one group node per light
    and the nodes of each term exist once (Blender rebuilds a tree on every node added).
    ``tree_type`` GEOMETRY_TREE gives the per-vertex copy (Geometry Nodes cannot hold shader
    groups), which forms l as VP·(1/|VP|) (``model.Surface.divide_by_length``)."""
    name = term_group_name(light, material_features, scene_features.specular_model, tree_type)
    signature = repr((light, material_features, scene_features.specular_model))
    existing = built(name, tree_type, signature)
    if existing is not None:
        return existing
    surface = model.Surface(divide_by_length=tree_type == GEOMETRY_TREE)
    parts = model.light_parts(0, light, material_features, scene_features, surface)
    outputs = {TERM_OUTPUTS[name]: labelled(term * parts.factor, name)
               for name, term in parts.terms().items()}
    # The sum comes last: Blender 5.0 inlines groups for Cycles by evaluating each node's
    # inputs last one first, and Cycles numbers (and so compiles) nodes in that order; with
    # the sum last, light 0's term is compiled first, then its sum, then light 1's term...
    outputs[COLOR] = labelled(model.light_term(
        0, light, material_features, scene_features, surface) + input_(SUM, VECTOR), "Σ lights")
    # Per vertex, a spot whose cone misses the lit points' bounds is skipped: Geometry
    # Nodes evaluate only the branch a single-valued Switch picks, and the term is 0 there.
    reach = model.cone_reaches_sphere(0) if tree_type == GEOMETRY_TREE and light.cone \
        else None
    expressions = [e for e in [*outputs.values(), reach] if e is not None and not e.is_const]
    names = sorted(inputs_of(expressions), key=lambda n: (
        n != SUM, n not in _SURFACE_INPUTS, not n.startswith("m_"), n))
    kinds = {**{f"m_{f}": k for f, k in model.MATERIAL_FIELDS.items()},
             **{f"L0_{f}": k for f, k in model.LIGHT_FIELDS.items()},
             **model.BOUNDS_FIELDS, **dict.fromkeys((SUM, *_SURFACE_INPUTS), VECTOR)}
    inputs = [SocketSpec(_term_socket(n), "vector" if kinds[n] == VECTOR else "float")
              for n in names]
    tree = ensure_group(name, tree_type, inputs, [SocketSpec(o, "vector") for o in outputs])
    group_in, group_out = group_io(tree, 0.0)
    group_in.location = (-400.0, 0.0)
    bind = {n: group_in.outputs[_term_socket(n)] for n in names}
    emitted = emit(tree, [*outputs.values(), *([reach] if reach else [])], bind,
                   origin=(-200.0, 0.0))
    right = max((n.location.x for n in emitted.nodes), default=0.0)
    group_out.location = (right + 450.0, 0.0)
    for output, source in zip(outputs, emitted.sources[:len(outputs)], strict=True):
        if reach is not None and output == COLOR:
            source = _unless_out_of_reach(tree, emitted.sources[-1], group_in.outputs[SUM],
                                          source, (right + 250.0, 0.0))
        connect(tree, source, group_out.inputs[output])
    mark_built(tree, signature)
    return tree


def _unless_out_of_reach(tree: bpy.types.NodeTree, reach, before, after,
                         location: tuple[float, float]) -> bpy.types.NodeSocket:
    """The sum with the light added where it may reach (``reach`` 1), the sum before it
    where it cannot: a Switch, whose unpicked input is never evaluated."""
    switch = tree.nodes.new("GeometryNodeSwitch")
    switch.input_type, switch.location = "VECTOR", location
    switch.label = "skip a cone that misses the bounds"
    for socket, value in ((switch.inputs["Switch"], reach), (switch.inputs["False"], before),
                          (switch.inputs["True"], after)):
        connect(tree, value, socket)
    return switch.outputs[0]


# |Incoming − view axis|² below this: the view is orthographic (its rays are parallel, so
# Incoming is the axis itself, up to rounding); a perspective ray is that close to the axis
# only within 1e-5 rad of the image centre, where both forms below agree anyway.
_PARALLEL_RAYS = 1e-10


def _local_view(position: Expr) -> Expr:
    """The local viewer's v, the unit vector from the point to the eye (§2.12.1), chosen at
    render time for the view that draws: through a perspective view the ray's own direction,
    Geometry > Incoming (exact at any distance from the origin, where eye − P loses the
    hit point's rounding); through an orthographic view, whose rays are all parallel,
    normalize(eye − P) with the eye at the view's position, as GL does."""
    incoming, axis = input_("incoming", VECTOR), input_("view_axis", VECTOR)
    from_eye = normalize(input_("eye", VECTOR) - position)
    offset = incoming - axis
    orthographic = labelled(less_than(dot(offset, offset), _PARALLEL_RAYS), "orthographic")
    return labelled(incoming + (from_eye - incoming) * orthographic, "v")


@labels_scoped
def build_model_group(scene: bpy.types.Scene, scene_features: model.SceneFeatures,
                      material_features: model.MaterialFeatures,
                      sources: list[LightSource], cache: dict[str, bpy.types.NodeTree],
                      slots: list[int] | None = None, term_passes: bool = False
                      ) -> bpy.types.NodeTree:
    """Get or rebuild the model group for these features: the shading point, then the
    lights in chained groups of ``LIGHTS_PER_CHUNK`` (per light its source group and its
    term group, which adds into the sum). ``slots`` gives each source's place among the
    scene's lights (default: its index); a chunk holds the slots 8k to 8k + 7 that are
    present, so culling one light in or out changes one chunk. ``cache`` holds the groups
    already built in this pass. With ``term_passes`` the group also outputs each term's
    unclamped sum (:data:`TERM_PASSES`), summed light by light beside the colour; without,
    it is exactly the colour's tree."""
    name = model_group_name(scene, scene_features, material_features, sources, term_passes)
    signature = repr((scene_signature(scene), scene_features, material_features,
                      [light_signature(s) for s in sources]))
    if term_passes:
        signature += " term passes"
    existing = built(name, SHADER_TREE, signature)
    if existing is not None:
        return existing
    surface = model.Surface()
    raw_normal = input_("raw_normal", VECTOR)
    backfacing = input_("backfacing", "float")
    surface.normal = terms.lighting_normal(raw_normal, backfacing, scene_features.two_sided)
    surface.view = (_local_view(surface.position) if scene_features.local_viewer
                    else input_("view_axis", VECTOR))
    slots = list(range(len(sources))) if slots is None else slots
    chunks = light_chunks(sources, slots, scene_features, material_features, cache,
                          SHADER_TREE)
    term_inputs = [names for chunk in chunks for _, _, names in chunk]
    base = model.base_color(scene_features, material_features)
    wanted = {f"m_{n[len('material '):]}" for names in term_inputs for n in names
              if n.startswith("material ")}
    needed = inputs_of([base]) | wanted
    point = {"position": surface.position, "normal": surface.normal, "view": surface.view}
    used_point = [n for n in _SURFACE_INPUTS if any(n in names for names in term_inputs)]
    needed |= inputs_of([point[n] for n in used_point])

    # Each pass starts from what no light adds: e_m, and a_m·a_global for the ambient one.
    starts = _pass_starts(scene_features, material_features) if term_passes else {}
    needed |= inputs_of(list(starts.values()))

    inputs = material_sockets(needed)
    outputs = [SocketSpec(COLOR, "color", "GL lit colour")]
    outputs += [SocketSpec(TERM_PASSES[term], "color", f"the unclamped {term} term",
                           default=e.value if e.is_const else None)
                for term, e in starts.items()]
    tree = ensure_group(name, SHADER_TREE, inputs, outputs)
    tree[FEATURES_KEY] = repr((scene_features, material_features))
    group_in, group_out = group_io(tree, 0.0)
    group_in.location = (-600.0, 300.0)
    bind: dict[str, object] = {f"m_{spec.name.lower()}": group_in.outputs[spec.name]
                               for spec in inputs}

    if needed & {"position", "raw_normal", "backfacing", "incoming"}:
        geometry = tree.nodes.new("ShaderNodeNewGeometry")
        geometry.location = (-600.0, 0.0)
        bind.update(position=geometry.outputs["Position"],
                    raw_normal=geometry.outputs["Normal"],
                    backfacing=geometry.outputs["Backfacing"],
                    incoming=geometry.outputs["Incoming"])
    bind.update(bind_sources(tree, scene, [], needed, cache))  # the scene's source group

    shared = emit(tree, [base] + [point[n] for n in used_point] + list(starts.values()), bind,
                  origin=(-400.0, 0.0))
    values: dict[str, object] = {n: bind[f"m_{n[len('material '):]}"] for n in
                                 {n for names in term_inputs for n in names}
                                 if n.startswith("material ")}
    values.update(zip(used_point, shared.sources[1:1 + len(used_point)], strict=True))
    color = shared.sources[0]
    sums = dict(zip(starts, shared.sources[1 + len(used_point):], strict=True))
    x = max((n.location.x for n in shared.nodes), default=0.0) + 250.0
    for i, chunk in enumerate(chunks):
        group = chunk_group(scene, chunk, cache, term_passes)
        node = tree.nodes.new("ShaderNodeGroup")
        node.node_tree = group
        node.label = ", ".join(source.name for source, _, _ in chunk)
        node.location = (x + 250.0 * i, 0.0)
        for socket in node.inputs:
            term = _pass_sum_term(socket.name)
            connect(tree, color if socket.name == SUM else sums[term] if term
                    else values[socket.name], socket)
        color = node.outputs[COLOR]
        sums.update({term: node.outputs[TERM_OUTPUTS[term]] for term in model.TERMS
                     if TERM_OUTPUTS[term] in node.outputs})
    x += 250.0 * len(chunks)
    if scene_features.clamp:
        clamp = emit(tree, [model.finished(scene_features, input_("sum", VECTOR))],
                     {"sum": color}, origin=(x, 0.0))
        color = clamp.sources[0]
    group_out.location = (x + 500.0, 0.0)
    connect(tree, color, group_out.inputs[COLOR])
    for term, value in sums.items():
        connect(tree, value, group_out.inputs[TERM_PASSES[term]])
    mark_built(tree, signature)
    return tree


def light_chunks(sources: list[LightSource], slots: list[int],
                 scene_features: model.SceneFeatures, material_features: model.MaterialFeatures,
                 cache: dict[str, bpy.types.NodeTree], tree_type: str) -> list[list]:
    """The lights that add something to this material (one whose terms all fold to 0 gets
    no nodes) as (light source, its term group, the group's input names), in chunks of the
    slots 8k to 8k + 7 (``slots``: each source's place among the scene's lights), so culling
    one light in or out changes one chunk."""
    chunks: dict[int, list] = {}
    for source, light, slot in zip(sources, scene_features.lights, slots, strict=True):
        if model.light_term(0, light, material_features, scene_features,
                            model.Surface()).is_const:
            continue
        name = term_group_name(light, material_features, scene_features.specular_model,
                               tree_type)
        if name not in cache:
            cache[name] = build_term_group(light, material_features, scene_features, tree_type)
        group = cache[name]
        names = [item.name for item in group.interface.items_tree
                 if item.item_type == "SOCKET" and item.in_out == "INPUT"]
        chunks.setdefault(slot // LIGHTS_PER_CHUNK, []).append((source, group, names))
    return list(chunks.values())


def _pass_starts(scene_features: model.SceneFeatures,
                 material_features: model.MaterialFeatures) -> dict[str, Expr]:
    """Each term pass before any light adds to it (§2.12.1): e_m, a_m·a_global, 0, 0."""
    zero = const((0.0, 0.0, 0.0))
    ambient = model.base_color(scene_features, replace(material_features, emission=False))
    emission = model.base_color(scene_features, replace(material_features, ambient=False))
    return {"emission": emission, "ambient": ambient, "diffuse": zero, "specular": zero}


def _pass_sum_socket(term: str) -> str:
    """A chunk group's input carrying one term pass's sum so far."""
    return f"{SUM} {term}"


def _pass_sum_term(socket_name: str) -> str | None:
    prefix = f"{SUM} "
    return socket_name[len(prefix):] if socket_name.startswith(prefix) else None


# Lights per chunk group. Blender updates a whole tree on every node and link added from Python
# (about 9 ms per link in a 128-light tree), so one tree holding every light costs the square
# of the light count; trees of at most this many lights keep the build linear.
LIGHTS_PER_CHUNK = 8
CHUNK_PREFIX = "GL Sum · "


@labels_scoped
def chunk_group(scene: bpy.types.Scene, chunk: list, cache: dict[str, bpy.types.NodeTree],
                term_passes: bool = False) -> bpy.types.NodeTree:
    """A group adding up to ``LIGHTS_PER_CHUNK`` lights into the sum: per light its source
    group and its term group, chained through the sum (with ``term_passes``, also through
    one sum per bracket term). ``chunk`` is a list of (light source, term group, term group
    input names); the term groups' tree type (shader or geometry) is the chunk's."""
    tree_type = chunk[0][1].bl_idname
    identity = repr([(light_signature(source), group.name, names)
                     for source, group, names in chunk] + [scene.name_full])
    if term_passes:
        identity += " term passes"
    digest = hashlib.sha1(identity.encode()).hexdigest()[:8]
    name = f"{CHUNK_PREFIX}{len(chunk)} lights · {digest}{KIND_SUFFIX[tree_type]}"
    if name in cache:
        return cache[name]
    # Per vertex, a light of the scene itself has its values driven straight into its term
    # node: Geometry Nodes evaluate a source group's nodes again for every object (measured:
    # 16% of the evaluation at 50 lights), where Cycles folds them once into constants.
    direct = [source for source, _, _ in chunk
              if tree_type == GEOMETRY_TREE and not source.instancers]
    read = tuple(id_ for source in direct for id_ in (source.object, source.object.data))
    existing = built(name, tree_type, identity)
    if existing is not None and (not read or reads_only(existing, read)):
        cache[name] = existing
        return existing
    shared = sorted({n for _, _, names in chunk for n in names if not n.startswith("light ")},
                    key=lambda n: (n != SUM, n not in _SURFACE_INPUTS, n))
    inputs = [SocketSpec(n, "float" if n in ("material shininess", model.BOUNDS_RADIUS)
                         else "vector") for n in shared]
    outputs = [SocketSpec(COLOR, "vector")]
    # The passes of the terms some light of the chunk has: running sums in and out.
    passed = [t for t in model.TERMS if term_passes and any(
        group.interface.items_tree.get(TERM_OUTPUTS[t]) for _, group, _ in chunk)]
    inputs += [SocketSpec(_pass_sum_socket(t), "vector") for t in passed]
    outputs += [SocketSpec(TERM_OUTPUTS[t], "vector") for t in passed]
    tree = cache[name] = ensure_group(name, tree_type, inputs, outputs)
    group_in, group_out = group_io(tree, 250.0 * len(chunk))
    color = group_in.outputs[SUM]
    sums = {t: group_in.outputs[_pass_sum_socket(t)] for t in passed}
    driven: list[tuple[LightSource, bpy.types.Node, list[str]]] = []
    for i, (source, group, names) in enumerate(chunk):
        fields = [n[len("light "):] for n in names if n.startswith("light ")]
        light_sockets = {} if source in direct else bind_sources(
            tree, scene, [source], {f"L0_{f}" for f in fields}, cache)
        term = tree.nodes.new(GROUP_NODE[tree_type])
        term.node_tree = group
        term.label = f"{source.name} (term)"
        term.location = (250.0 * i, -300.0)
        if source in direct:
            driven.append((source, term, fields))
        for socket_name in names:
            if socket_name.startswith("light "):
                if source in direct:
                    continue
                value = light_sockets[f"L0_{socket_name[len('light '):]}"]
            elif socket_name == SUM:
                value = color
            else:
                value = group_in.outputs[socket_name]
            connect(tree, value, term.inputs[socket_name])
        color = term.outputs[COLOR]
        for t in passed:
            if TERM_OUTPUTS[t] in term.outputs:
                add = emit(tree, [input_("term", VECTOR) + input_("sum", VECTOR)],
                           {"sum": sums[t], "term": term.outputs[TERM_OUTPUTS[t]]},
                           origin=(250.0 * i, -600.0 - 150.0 * model.TERMS.index(t)))
                sums[t] = add.sources[0]
    connect(tree, color, group_out.inputs[COLOR])
    for t in passed:
        connect(tree, sums[t], group_out.inputs[TERM_OUTPUTS[t]])
    # Drivers last: once a tree has one, Blender takes every edit of it for a change of its
    # output and scans the file for the tree's users.
    for source, term, fields in driven:
        for field in fields:
            drive_light_field(source, field, socket_targets(term.inputs[f"light {field}"]))
    mark_built(tree, identity)
    return tree


def evaluated_node_count(tree: bpy.types.NodeTree, *nodes: bpy.types.Node) -> int:
    """How many nodes the renderer evaluates for the results of ``nodes`` (outputs): those
    and everything linked upstream of them, each once, group nodes expanded through the
    outputs actually used (an unlinked node is never evaluated). Group Input/Output and
    reroutes are not counted."""
    seen: set[tuple] = set()
    # NodeSocket.links scans every link of the tree on each call: index each tree once.
    links_into: dict[int, dict[tuple[str, str], list]] = {}

    def follow(tree, socket, path) -> None:
        index = links_into.get(tree.as_pointer())
        if index is None:
            index = links_into[tree.as_pointer()] = {}
            for link in tree.links:
                if link.is_valid and not link.is_muted:
                    key = (link.to_node.name, link.to_socket.identifier)
                    index.setdefault(key, []).append(link)
        for link in index.get((socket.node.name, socket.identifier), ()):
            visit(tree, link.from_node, link.from_socket, path)

    def visit(tree, node, out_socket, path) -> None:
        key = (path, node.name, out_socket.identifier if out_socket else "")
        if key in seen:
            return
        seen.add(key)
        if node.bl_idname == "NodeReroute":
            follow(tree, node.inputs[0], path)
        elif node.bl_idname == "NodeGroupInput":
            parent_tree, group_node = path[-1]
            parent_socket = next(s for s in group_node.inputs
                                 if s.identifier == out_socket.identifier)
            follow(parent_tree, parent_socket, path[:-1])
        elif node.bl_idname.endswith("NodeGroup") and node.node_tree is not None:
            inner = node.node_tree
            output = next((n for n in inner.nodes if n.bl_idname == "NodeGroupOutput"
                           and n.is_active_output), None)
            if output is not None:
                socket = next(s for s in output.inputs if s.identifier == out_socket.identifier)
                follow(inner, socket, (*path, (tree, node)))
        else:
            counted.add((tuple(n.name for _, n in path), node.name))
            for socket in node.inputs:
                follow(tree, socket, path)

    counted: set[tuple] = set()
    for node in nodes:
        visit(tree, node, None, ())
    return len(counted)
