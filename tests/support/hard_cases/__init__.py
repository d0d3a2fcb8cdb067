"""Hard cases of the GL lighting equation, run through every backend (numpy, Geometry Nodes,
Cycles) and measured against the float64 reference (``gl_reference``).

Shared by ``tests/equation/test_hard_cases.py`` (the assertions) and
``tools/hard_case_table.py`` (its section of docs/numbers.md), which use the names below.
The modules: ``error_model`` (bounds, ULPs, the measured record), ``catalogue`` (the
point-set cases), ``numpy_runner``, ``geometry_nodes``, ``renders`` (Cycles, also far from
the origin) and ``seam``. Nothing here imports ``bpy`` at module level: the numpy backend
runs without Blender, the Geometry Nodes and Cycles runners import it when called.

How errors are measured (the conventions the table states):

- **abs**: max over points and channels of |got − ref|.
- **ULP**: |got − ref| / spacing(float32(max(|ref|, 2⁻⁸))): float32 ULPs of the reference
  value; values below 2⁻⁸ (one step of an 8-bit framebuffer) count in ULPs of 2⁻⁸, 2⁻³¹ ≈
  4.7e-10, so an exact zero does not make every error infinitely many ULPs.
- **Jumps**: where GL's colour is discontinuous (the f_i step at n·l = 0, a spot's cone edge,
  h = 0 where h's direction is undefined, x^s with s < 1 at x = 0) a point within 2e-6 of the
  discontinuity may be decided either way by float32 rounding: there the error is taken to
  the nearest of the reference values at inputs perturbed by 2e-5 (both one-sided limits).
- **Singular GL** (documented finite results, also the reference's): att = 0 where the
  denominator k_c + k_l·d + k_q·d² is 0; normalize(0) = 0, so a zero normal lights nothing
  (emission and ambient terms only), a point at a light has l = 0 and h = 0 gives n·h = 0.
- **Resolution limit**: a point closer than 2⁻⁶⁰ (8.7e-19) to a local light is below what
  float32 resolves (d² leaves the normal float32 range): any finite value between the d = 0
  result and GL's answer (widened by 2⁻¹⁴⁹/d², the relative spacing of float32 denormals at
  d²) is accepted there.
- **Attenuation float32 cannot carry**: where GL's denominator is below 1/ATT_CAP = 1e-18,
  att = 1e18 (a cap: with colours ≤ 1e9 every product stays finite) is accepted besides GL's
  answer, and where it is below FLT_MIN (it underflows) also att = 0, the zero-denominator
  convention.
- **Overflow**: without clamping, a channel whose GL value exceeds 1e30 is beyond what a
  float32 sum of terms carries (and an implementation may cap the attenuation): any finite
  value ≥ 1 (saturated on any display) is accepted there.
- **Bound**: a point passes if its error is ≤ max(1e-5·max(1, |ref|), 8·2⁻²⁴·Σ κ·term),
  where κ is the condition number of the term in float32: s·x^(s−1) for the specular power,
  e·c^(e−1) for the spot, |P|/d and |P|/|eye − P| for a float32 position P far from the
  origin, 1/|l+v| for the half vector. Where κ is small the bound is 1e-5. A clamped
  channel whose unclamped value exceeds 1 by more than the bound must be 1 (to 1e-5).
  Cycles far from the origin is held to 64·2⁻²⁴·Σ κ·term: its hit point itself, formed
  from the camera ray in float32, is several ULPs of |P| off the exact one.
"""

from .catalogue import (
    OFFSET_DIRECTION,
    OFFSETS,
    SHININESS_SWEEP,
    Case,
    case_by_name,
    point_cases,
    unit,
)
from .error_model import (
    BACKENDS,
    CYCLES,
    EPS32,
    GEOMETRY_NODES,
    NUMPY,
    TOLERANCE,
    Measured,
    Setup,
    measure,
    reference,
    ulps,
)
from .geometry_nodes import reset_blender, run_geometry_nodes_case
from .numpy_runner import run_numpy, run_numpy_case
from .renders import renders, run_far_renders, run_render
from .seam import run_seam

__all__ = [
    "BACKENDS",
    "CYCLES",
    "Case",
    "EPS32",
    "GEOMETRY_NODES",
    "Measured",
    "NUMPY",
    "OFFSETS",
    "OFFSET_DIRECTION",
    "SHININESS_SWEEP",
    "Setup",
    "TOLERANCE",
    "case_by_name",
    "measure",
    "point_cases",
    "reference",
    "renders",
    "reset_blender",
    "run_far_renders",
    "run_geometry_nodes_case",
    "run_numpy",
    "run_numpy_case",
    "run_render",
    "run_seam",
    "ulps",
    "unit",
]
