"""three.js (tests/support/threejs.py) shows a glb from Blender's own exporter as the glTF
spec and three.js's colour handling say: an unlit quad whose COLOR_0 multiplies a
baseColorTexture (KHR_materials_unlit) renders, in every pixel, within one 8-bit step of

    round(255 * OETF(baseColorFactor * EOTF(texel / 255) * COLOR_0))

worked out here from the file's own bytes (the texture decoded by Blender, COLOR_0 read
from its accessor). The judge of the glTF tests; the stored-value product texel/255 x
OETF(COLOR_0) (what a GL framebuffer would show) is measurably not what three.js shows.
"""

from __future__ import annotations

import bpy
import numpy as np
from glb import Glb, export
from threejs import srgb_decode, srgb_encode

SIZE = 64  # pixels; the texture's 4x4 texels are 16x16 pixels each
# The texture's bytes, bottom row first (as Blender stores it): dark values on the sRGB
# curve's linear segment (b <= 10), mid-tones and the ends.
TEXELS = np.array([
    [[255, 255, 255], [200, 100, 50], [5, 10, 128], [0, 64, 255]],
    [[128, 128, 128], [30, 180, 90], [250, 2, 77], [64, 32, 16]],
    [[8, 200, 160], [99, 99, 240], [140, 60, 10], [180, 250, 35]],
    [[12, 40, 220], [230, 170, 120], [70, 255, 3], [160, 16, 200]],
], np.uint8)
# COLOR_0 of each quarter of the quad (linear, glTF's convention): -x-y, +x-y, -x+y, +x+y
QUARTER_COLORS = np.array([[1.0, 1.0, 1.0], [0.5, 0.25, 0.75], [0.2, 0.9, 0.4],
                           [0.05, 0.6, 1.0]])
# glTF is +Y up: Blender's (x, y, z) is glTF's (x, z, -y). A camera above the quad, Blender's
# +Y up on screen, so pixel rows and columns run as the texture's.
CAMERA = {"position": [0.0, 5.0, 0.0], "target": [0.0, 0.0, 0.0], "up": [0.0, 0.0, -1.0],
          "ortho": [-1.0, 1.0, -1.0, 1.0], "near": 0.1, "far": 10.0}


def _textured_quad() -> None:
    """The quad [-1, 1]^2 as four faces of their own (no shared corners, so each has its own
    COLOR_0), UV = its x, y on [0, 1]^2, a material that multiplies the Closest-filtered
    texture by the colour attribute, unlit."""
    vertices, faces = [], []
    for k, (x, y) in enumerate([(-1, -1), (0, -1), (-1, 0), (0, 0)]):
        vertices += [(x, y, 0), (x + 1, y, 0), (x + 1, y + 1, 0), (x, y + 1, 0)]
        faces.append(range(4 * k, 4 * k + 4))
    mesh = bpy.data.meshes.new("Quad")
    mesh.from_pydata(vertices, [], faces)
    mesh.color_attributes.new("Col", "FLOAT_COLOR", "CORNER")
    mesh.uv_layers.new(name="UVMap")
    # looked up after both exist: a new layer moves the others' data
    colors, uv = mesh.color_attributes["Col"], mesh.uv_layers["UVMap"]
    for loop in mesh.loops:
        co = mesh.vertices[loop.vertex_index].co
        uv.data[loop.index].uv = ((co.x + 1) / 2, (co.y + 1) / 2)
        colors.data[loop.index].color = (*QUARTER_COLORS[loop.index // 4], 1.0)
    image = bpy.data.images.new("Texels", 4, 4, alpha=True)
    image.pixels.foreach_set((np.concatenate([TEXELS, np.full((4, 4, 1), 255)], axis=2)
                              .reshape(-1) / 255.0).astype(np.float32))
    image.pack()
    material = bpy.data.materials.new("Unlit")
    material.use_nodes = True
    nodes, links = material.node_tree.nodes, material.node_tree.links
    nodes.clear()
    texture = nodes.new("ShaderNodeTexImage")
    texture.image, texture.interpolation = image, "Closest"
    attribute = nodes.new("ShaderNodeVertexColor")
    attribute.layer_name = "Col"
    multiply = nodes.new("ShaderNodeMix")
    multiply.data_type, multiply.blend_type = "RGBA", "MULTIPLY"
    multiply.inputs["Factor"].default_value = 1.0
    links.new(texture.outputs["Color"], multiply.inputs[6])
    links.new(attribute.outputs["Color"], multiply.inputs[7])
    # The exporter's unlit form (what its importer builds): Emission seen by camera rays only.
    # The multiply straight into Surface is unlit too, but bpy 5.0.1's exporter then misses
    # the multiply (it looks for one behind a colour socket) and writes a white COLOR_0 with
    # the attribute as COLOR_1 (measured; 4.2.23 writes the attribute as COLOR_0).
    emission = nodes.new("ShaderNodeEmission")
    links.new(multiply.outputs[2], emission.inputs["Color"])
    camera_only = nodes.new("ShaderNodeMixShader")
    links.new(nodes.new("ShaderNodeLightPath").outputs["Is Camera Ray"], camera_only.inputs[0])
    links.new(nodes.new("ShaderNodeBsdfTransparent").outputs[0], camera_only.inputs[1])
    links.new(emission.outputs[0], camera_only.inputs[2])
    links.new(camera_only.outputs[0], nodes.new("ShaderNodeOutputMaterial").inputs["Surface"])
    mesh.materials.append(material)
    bpy.context.scene.collection.objects.link(bpy.data.objects.new("Quad", mesh))


def _texture_from_file(glb: Glb, folder) -> np.ndarray:
    """The baseColorTexture's bytes as the file holds them (decoded by Blender's PNG
    reader, bottom row first), RGB."""
    material = glb.gltf["materials"][0]
    source = glb.gltf["textures"][material["pbrMetallicRoughness"]["baseColorTexture"]
                                  ["index"]]["source"]
    path = folder / "texture.png"
    path.write_bytes(glb.image_bytes(source))
    image = bpy.data.images.load(str(path))
    pixels = np.empty(len(image.pixels), np.float32)
    image.pixels.foreach_get(pixels)
    return np.rint(pixels.reshape(image.size[1], image.size[0], 4)[..., :3] * 255.0)


def _colors_by_quarter(glb: Glb) -> np.ndarray:
    """COLOR_0 of each quarter, from the file's triangles: (4, 3), one colour per quarter."""
    primitive = glb.gltf["meshes"][0]["primitives"][0]
    positions = glb.accessor(primitive["attributes"]["POSITION"])
    colors = glb.accessor(primitive["attributes"]["COLOR_0"])[:, :3]
    triangles = glb.accessor(primitive["indices"]).astype(int).reshape(-1, 3)
    centres = positions[triangles].mean(axis=1)
    quarter = (centres[:, 0] > 0).astype(int) + 2 * (-centres[:, 2] > 0)  # Blender's y = -z
    found = np.empty((4, 3))
    for k in range(4):
        corners = colors[triangles[quarter == k]].reshape(-1, 3)
        assert len(corners) and np.all(corners == corners[0]), f"quarter {k}: {corners}"
        found[k] = corners[0]
    return found


def test_three_shows_color_0_times_the_texture_as_glTF_says(blender, threejs, tmp_path):
    _textured_quad()
    glb = export(tmp_path / "quad.glb")
    material = glb.gltf["materials"][0]
    assert "KHR_materials_unlit" in material["extensions"]
    factor = np.array(material["pbrMetallicRoughness"].get("baseColorFactor", [1, 1, 1, 1]))
    texels = _texture_from_file(glb, tmp_path)
    np.testing.assert_array_equal(texels, TEXELS)  # the exporter kept the bytes
    colors = _colors_by_quarter(glb)
    np.testing.assert_allclose(colors, QUARTER_COLORS, atol=1 / 65535)

    shown = threejs.render(tmp_path / "quad.glb", SIZE, SIZE, CAMERA)[..., :3].astype(float)

    step = SIZE // 4
    rows, columns = np.mgrid[0:SIZE, 0:SIZE]  # row 0 the bottom, as the texture's
    texel = texels[rows // step, columns // step]
    color = colors[(rows // (SIZE // 2)) * 2 + columns // (SIZE // 2)]
    expected = np.rint(255 * srgb_encode(factor[:3] * srgb_decode(texel / 255) * color))
    assert np.abs(shown - expected).max() <= 1.0, np.abs(shown - expected).max()
    # and not the GL framebuffer's stored-value product: the test tells them apart
    stored = np.rint(255 * (texel / 255) * srgb_encode(color))
    assert np.abs(shown - stored).max() > 4.0
