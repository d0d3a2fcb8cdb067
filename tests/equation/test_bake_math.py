"""The bake's texel rasteriser and padding against brute force: every texel centre inside a
UV triangle is found once with weights that reproduce it, none outside; padding fills every
texel from its neighbours without leaving the covered range. Needs no Blender."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from load_model import node_groups

node_groups()
from node_groups.equation import bake_math  # noqa: E402


def _inside_brute_force(uv: np.ndarray, width: int, height: int) -> np.ndarray:
    """(H·W,) bool: texel centres inside any triangle, by the sign of three edge functions
    (inclusive), one texel and one triangle at a time."""
    def edge(s, t, p):
        return (t[0] - s[0]) * (p[1] - s[1]) - (t[1] - s[1]) * (p[0] - s[0])

    inside = np.zeros(width * height, dtype=bool)
    for j in range(height):
        for i in range(width):
            p = np.array([(i + 0.5) / width, (j + 0.5) / height])
            for a, b, c in uv:
                signs = np.array([edge(a, b, p), edge(b, c, p), edge(c, a, p)])
                area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
                if abs(area) > 1e-12 and (np.all(signs >= -1e-12) or np.all(signs <= 1e-12)):
                    inside[j * width + i] = True
    return inside


point = st.tuples(st.floats(-0.2, 1.2), st.floats(-0.2, 1.2))


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(point, point, point), min_size=1, max_size=4),
       st.integers(1, 12), st.integers(1, 12))
def test_rasterize_finds_exactly_the_texel_centres_inside(triangles, width, height):
    uv = np.array(triangles, dtype=np.float64)
    texels = bake_math.rasterize(uv, width, height)
    assert len(np.unique(texels.index)) == len(texels.index)
    found = np.zeros(width * height, dtype=bool)
    found[texels.index] = True
    expected = _inside_brute_force(uv, width, height)
    # A centre within rounding of an edge may go either way; all others must agree.
    disagree = np.flatnonzero(found != expected)
    for k in disagree:
        p = np.array([(k % width + 0.5) / width, (k // width + 0.5) / height])
        distance = min(abs(np.cross(b - a, p - a)) / max(np.linalg.norm(b - a), 1e-300)
                       for tri in uv for a, b in ((tri[0], tri[1]), (tri[1], tri[2]),
                                                  (tri[2], tri[0])))
        assert distance < 1e-7, f"texel {k} misclassified at distance {distance}"
    centres = np.stack([(texels.index % width + 0.5) / width,
                        (texels.index // width + 0.5) / height], axis=-1)
    rebuilt = np.einsum("kc,kcj->kj", texels.weights, uv[texels.triangle])
    assert np.allclose(rebuilt, centres, atol=1e-9)
    assert np.all(texels.weights >= -1e-9)


def test_two_triangles_of_a_square_cover_every_texel_once():
    uv = np.array([[(0, 0), (1, 0), (1, 1)], [(0, 0), (1, 1), (0, 1)]], dtype=np.float64)
    texels = bake_math.rasterize(uv, 16, 8, chunk=50)  # chunks smaller than a triangle
    assert np.array_equal(np.sort(texels.index), np.arange(16 * 8))


def test_interpolate_weights_corner_values():
    uv = np.array([[(0, 0), (1, 0), (0, 1)]], dtype=np.float64)
    texels = bake_math.rasterize(uv, 4, 4)
    values = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0], [5.0, 5.0]])
    got = bake_math.interpolate(values, np.array([[0, 1, 2]]), texels)
    assert np.allclose(got, texels.weights[:, :2])


def test_pad_fills_rings_from_neighbours_then_everything_within_range():
    rng = np.random.default_rng(1)
    image = np.zeros((40, 40, 3))
    covered = np.zeros((40, 40), dtype=bool)
    covered[5:9, 30:35] = True
    covered[25:30, 3:6] = True
    image[covered] = rng.uniform(0.2, 0.8, size=(covered.sum(), 3))
    padded = bake_math.pad(image, covered, margin=2)
    assert np.array_equal(padded[covered], image[covered])
    # the first ring: mean of the covered 8-neighbours
    y, x = 4, 31
    neighbours = [(y + dy, x + dx) for dy in (-1, 0, 1) for dx in (-1, 0, 1)
                  if (dy or dx) and covered[y + dy, x + dx]]
    assert np.allclose(padded[y, x], np.mean([image[p] for p in neighbours], axis=0))
    low, high = image[covered].min(axis=0), image[covered].max(axis=0)
    assert np.all(padded >= low - 1e-12) and np.all(padded <= high + 1e-12)
    # every mip level stays within the covered colours (no black bleeds in)
    level = padded
    while level.shape[0] > 1:
        level = level.reshape(level.shape[0] // 2, 2, level.shape[1] // 2, 2, 3).mean((1, 3)) \
            if level.shape[0] % 2 == 0 else level[:1, :1]
        assert np.all(level >= low - 1e-12)


def test_srgb_decode_matches_the_standard_at_known_points():
    encoded = np.array([0.0, 0.04045, 0.5, 1.0])
    assert np.allclose(bake_math.srgb_decode(encoded),
                       [0.0, 0.04045 / 12.92, 0.21404114, 1.0], atol=1e-8)
