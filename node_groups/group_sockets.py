"""Get-or-create node groups by name with a declared interface (no ".001" duplicates).

A group that already exists is rebuilt into a fresh copy, which takes its place and its
users once the pass is done (:func:`finish_rebuilds`; group nodes keep their links and
values where the sockets keep their names and order); its content is built by the caller.

Every edit of an interface (a socket, its description, default or range) makes Blender scan
every node tree and object of the file for the group's users, so each interface is built
once per pass, into an empty template, and the groups that have it are copies of that.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Literal

import bpy

MAX_NAME_BYTES = 63  # Blender cuts data-block names longer than this (UTF-8 bytes)

SocketKind = Literal["float", "vector", "color", "geometry", "matrix"]

_SOCKET_TYPES = {"float": "NodeSocketFloat", "vector": "NodeSocketVector",
                 "color": "NodeSocketColor", "geometry": "NodeSocketGeometry",
                 "matrix": "NodeSocketMatrix"}


@dataclass(frozen=True)
class SocketSpec:
    name: str
    kind: SocketKind
    description: str = ""
    default: float | tuple[float, ...] | None = None
    min: float | None = None
    max: float | None = None

    @property
    def socket_type(self) -> str:
        return _SOCKET_TYPES[self.kind]


def fit_name(prefix: str, name: str, suffix: str = "") -> str:
    """``prefix + name + suffix``, or, where Blender would cut that, the name shortened and
    marked with a digest of the full one: two long names never meet in one group, and the
    group is found again by the same name."""
    full = prefix + name + suffix
    if len(full.encode()) <= MAX_NAME_BYTES:
        return full
    digest = "…" + hashlib.sha1(name.encode()).hexdigest()[:6]
    room = MAX_NAME_BYTES - len((prefix + digest + suffix).encode())
    return prefix + name.encode()[:room].decode(errors="ignore") + digest + suffix


class GroupConflict(RuntimeError):
    """A data-block of the wanted name exists but is not a group this add-on can reuse."""


# Every group this add-on builds carries this mark, so a user's group that happens to have
# one of our names is never emptied, reused or deleted (a value no one types by accident).
GENERATED_KEY = "gl_lighting_generated"
GENERATED_MARK = "9f2c6e1a-gl-lighting-generated"


def is_generated(tree: bpy.types.NodeTree) -> bool:
    return tree.get(GENERATED_KEY) == GENERATED_MARK


def _apply_spec(item, spec: SocketSpec) -> None:
    item.description = spec.description
    if spec.default is not None and hasattr(item, "default_value"):
        value = spec.default
        if spec.kind == "color" and isinstance(value, tuple) and len(value) == 3:
            value = (*value, 1.0)
        item.default_value = value
    if spec.min is not None and hasattr(item, "min_value"):
        item.min_value = spec.min
    if spec.max is not None and hasattr(item, "max_value"):
        item.max_value = spec.max


# Custom property: what a group was built from. A group whose recorded signature equals the
# one a pass would build it from is reused as it is (re-apply with nothing changed rebuilds
# nothing). Bump BUILD_VERSION when what a signature describes is built differently.
SIGNATURE_KEY = "gl_lighting_signature"
BUILD_VERSION = 2


def built(name: str, tree_type: str, signature: str) -> bpy.types.NodeTree | None:
    """The group called ``name`` if it was built from exactly ``signature``, else None."""
    tree = bpy.data.node_groups.get(name)
    if tree is not None and tree.bl_idname == tree_type and tree.library is None \
            and tree.get(SIGNATURE_KEY) == f"{BUILD_VERSION}:{signature}":
        return tree
    return None


def mark_built(tree: bpy.types.NodeTree, signature: str) -> None:
    tree[SIGNATURE_KEY] = f"{BUILD_VERSION}:{signature}"


# Groups rebuilt in this pass while in use: (the one in use, its fresh replacement, name).
_pending: list[tuple[bpy.types.NodeTree, bpy.types.NodeTree, str]] = []
# This pass's empty groups by interface (tree type, inputs, outputs), removed when it ends.
_templates: dict[tuple[str, tuple[SocketSpec, ...], tuple[SocketSpec, ...]],
                 bpy.types.NodeTree] = {}
TEMPLATE_NAME = "GL Lighting interface template"


def _template(tree_type: str, inputs: list[SocketSpec],
              outputs: list[SocketSpec]) -> bpy.types.NodeTree:
    """An empty group with this interface and its Group Input and Output nodes."""
    key = (tree_type, tuple(inputs), tuple(outputs))
    template = _templates.get(key)
    if template is None:
        template = _templates[key] = bpy.data.node_groups.new(TEMPLATE_NAME, tree_type)
        template[GENERATED_KEY] = GENERATED_MARK
        for in_out, specs in (("OUTPUT", outputs), ("INPUT", inputs)):
            for spec in specs:
                _apply_spec(template.interface.new_socket(spec.name, in_out=in_out,
                                                          socket_type=spec.socket_type), spec)
        template.nodes.new("NodeGroupInput").location = (-250.0, 0.0)
        template.nodes.new("NodeGroupOutput")
    return template


def ensure_group(name: str, tree_type: str, inputs: list[SocketSpec],
                 outputs: list[SocketSpec]) -> bpy.types.NodeTree:
    """The node group called ``name`` with exactly this interface, holding only its Group
    Input and Output nodes (:func:`group_io`).

    An existing group is not emptied in place: every node edit would update all its users
    (measured: 8× slower per node with 100 materials), and a pass that is abandoned must
    leave it as it was. A fresh group is returned instead, and :func:`finish_rebuilds` swaps
    it in for the old one under the same name."""
    return copy_group(name, _template(tree_type, inputs, outputs))


def copy_group(name: str, source: bpy.types.NodeTree) -> bpy.types.NodeTree:
    """A copy of ``source`` (one of this pass's groups) to be the group called ``name``,
    in the way :func:`ensure_group` gives a fresh group."""
    tree_type = source.bl_idname
    tree = bpy.data.node_groups.get(name)
    if tree is not None and (tree.bl_idname != tree_type or tree.library is not None):
        raise GroupConflict(f"'{name}' exists and is not an editable {tree_type}")
    if tree is not None and not is_generated(tree):
        raise GroupConflict(f"a node group called '{name}' exists and is not GL Lighting's: "
                            "rename it to let GL Lighting build its own")
    fresh = source.copy()
    fresh.name = name  # a ".001" name while the old one exists
    if tree is not None:
        _pending.append((tree, fresh, name))
    return fresh


def final_name(tree: bpy.types.NodeTree) -> str:
    """The name ``tree`` has once this pass's rebuilds are in place."""
    return next((name for _, new, name in _pending if new == tree), tree.name)


def finish_rebuilds(unused: Callable[[], Iterable[bpy.types.NodeTree]] = tuple) -> None:
    """Put every group rebuilt aside in this pass in place of the one it replaces: all users
    move over, the old group goes, the new one takes its name. The groups ``unused`` names
    once the users have moved go in the same removal (each removal scans the whole file)."""
    # Each remap scans the whole file (13 ms at 2,000 objects). A group that lost its last
    # user already (the modifiers and materials took the new one) needs none, unless a node
    # editor shows it, which is turned to the new one.
    shown = _in_node_editors()
    for old, new, _ in _pending:
        if old.users or old.as_pointer() in shown:
            old.user_remap(new)
    removed = {*(old for old, _, _ in _pending), *_templates.values(), *unused()}
    if removed:
        bpy.data.batch_remove(list(removed))
    _templates.clear()
    while _pending:
        _, new, name = _pending.pop()
        new.name = name


def _in_node_editors() -> set[int]:
    """The trees (as pointers) a node editor shows, its nested groups included."""
    return {path.node_tree.as_pointer() for screen in bpy.data.screens
            for area in screen.areas for space in area.spaces if space.type == "NODE_EDITOR"
            for path in space.path if path.node_tree is not None}


def abandon_rebuilds() -> None:
    """A pass failed: drop the half-built replacements, keep the groups in use."""
    bpy.data.batch_remove([new for _, new, _ in _pending] + list(_templates.values()))
    _pending.clear()
    _templates.clear()


def group_io(tree: bpy.types.NodeTree, width: float) -> tuple[bpy.types.Node, bpy.types.Node]:
    """The Group Input and Group Output nodes of a group from :func:`ensure_group`, placed
    ``width`` apart."""
    group_in, group_out = tree.nodes[:2]
    group_out.location = (width + 150.0, 0.0)
    return group_in, group_out
