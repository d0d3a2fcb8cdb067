"""What a comparison renders: its options, checked, and the list of renders, in the order
that needs the fewest switches (the reference first, as every error is measured against it;
then the rest of the physically based side; then the GL look, variant by variant)."""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass
from pathlib import Path

SHADINGS = ("FLAT", "GOURAUD", "PHONG")
SPECULAR_MODELS = ("BLINN", "PHONG")
ENGINES = ("CYCLES", "EEVEE")
DEFAULT_SAMPLES = (1, 4, 16, 64, 256)
DEFAULT_REFERENCE = 1024
DEFAULT_SIZE = 320  # longer side in pixels: the default comparison runs in about a minute
MAX_SIZE = 8192


class CompareError(Exception):
    """The comparison cannot run as asked; the message says why. Nothing was changed."""


@dataclass
class Options:
    output_dir: str
    samples: tuple[int, ...] = DEFAULT_SAMPLES
    reference_samples: int = DEFAULT_REFERENCE
    engines: tuple[str, ...] = ("CYCLES",)
    shadings: tuple[str, ...] = SHADINGS
    specular_models: tuple[str, ...] = SPECULAR_MODELS
    resolution: tuple[int, int] = (0, 0)  # (0, 0): the scene's aspect, longer side `size`
    size: int = DEFAULT_SIZE
    materials: str = "DERIVED"  # 'DERIVED' from the GL values | 'OWN' shaders
    max_bounces: int = -1  # -1: the scene's own light paths
    filter_width: float = 0.01
    gl_samples: int = 1
    eevee_samples: int = 16
    view_transform: str = "RAW"  # previews: 'RAW' (GL framebuffer) | 'STANDARD' (sRGB)

    def as_dict(self) -> dict:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}


@dataclass
class Item:
    name: str
    label: str
    engine: str  # 'CYCLES' | 'EEVEE'
    look: str  # 'PBR' | 'GL'
    samples: int
    role: str  # 'reference' | 'noise' | 'model' | 'engine'
    shading: str | None = None
    specular_model: str | None = None


def parse_samples(text: str) -> tuple[int, ...]:
    """'1, 4, 16' or '1 4 16' → (1, 4, 16); sorted, without repeats."""
    parts = [p for p in re.split(r"[\s,;]+", text.strip()) if p]
    if not parts:
        raise CompareError("the sample ladder is empty: give sample counts like '1 4 16 64'")
    try:
        values = {int(p) for p in parts}
    except ValueError:
        raise CompareError(f"the sample ladder {text!r} is not a list of whole numbers "
                           "(e.g. '1 4 16 64')") from None
    if min(values) < 1:
        raise CompareError(f"sample counts must be at least 1, got {min(values)}")
    return tuple(sorted(values))


def check(options: Options) -> None:
    if not options.samples:
        raise CompareError("the sample ladder is empty")
    if min(options.samples) < 1 or options.reference_samples < 1:
        raise CompareError("sample counts must be at least 1")
    if options.gl_samples < 1 or options.eevee_samples < 1:
        raise CompareError("the GL look and EEVEE need at least 1 sample")
    if "CYCLES" not in options.engines:
        raise CompareError("Cycles must be among the engines: it renders the converged "
                           "reference every error is measured against")
    unknown = set(options.engines) - set(ENGINES)
    if unknown:
        raise CompareError(f"unknown engine(s) {sorted(unknown)}; choose from {ENGINES}")
    for values, allowed, what in ((options.shadings, SHADINGS, "shading"),
                                  (options.specular_models, SPECULAR_MODELS,
                                   "specular model")):
        if not values:
            raise CompareError(f"choose at least one {what} for the GL look")
        if set(values) - set(allowed):
            raise CompareError(f"unknown {what}(s) {sorted(set(values) - set(allowed))}")
    if options.materials not in ("DERIVED", "OWN"):
        raise CompareError(f"materials must be 'DERIVED' or 'OWN', got {options.materials!r}")
    width, height = options.resolution
    if (width, height) != (0, 0) and not (1 <= width <= MAX_SIZE and 1 <= height <= MAX_SIZE):
        raise CompareError(f"the resolution must be between 1 and {MAX_SIZE} pixels, got "
                           f"{width}×{height}")
    if not 1 <= options.size <= MAX_SIZE:
        raise CompareError(f"the size must be between 1 and {MAX_SIZE} pixels")
    if not options.output_dir.strip():
        raise CompareError("no output folder given")


def resolution(options: Options, scene_width: int, scene_height: int, pixel_aspect: float
               ) -> tuple[int, int]:
    """The render size: as given, or the scene's shape (pixel aspect included) scaled so its
    longer side is ``size``."""
    if options.resolution != (0, 0):
        return options.resolution
    width, height = scene_width * pixel_aspect, float(scene_height)
    scale = options.size / max(width, height, 1.0)
    return max(1, round(scene_width * scale)), max(1, round(scene_height * scale))


def items(options: Options) -> list[Item]:
    result = [Item(f"cycles-pbr-ref-{options.reference_samples}",
                   f"reference {options.reference_samples}", "CYCLES", "PBR",
                   options.reference_samples, "reference")]
    result += [Item(f"cycles-pbr-{s}", f"cycles {s}", "CYCLES", "PBR", s, "noise")
               for s in options.samples]
    eevee = "EEVEE" in options.engines
    if eevee:
        result.append(Item(f"eevee-pbr-{options.eevee_samples}",
                           f"eevee {options.eevee_samples}", "EEVEE", "PBR",
                           options.eevee_samples, "engine"))
    for shading in [s for s in SHADINGS if s in options.shadings]:
        for model in [m for m in SPECULAR_MODELS if m in options.specular_models]:
            variant = f"{shading.lower()}-{model.lower()}"
            result.append(Item(f"cycles-gl-{variant}", f"gl {variant.replace('-', ' ')}",
                               "CYCLES",
                               "GL", options.gl_samples, "model", shading, model))
            if eevee:
                result.append(Item(f"eevee-gl-{variant}", f"eevee gl {variant.replace('-', ' ')}",
                                   "EEVEE", "GL", 1, "model", shading, model))
    return result


def output_folder(path: str) -> Path:
    import bpy

    if path.startswith("//") and not bpy.data.filepath:
        raise CompareError(f"output folder {path}: '//' is relative to the .blend file, and "
                           "this file is not saved yet; save it or choose an absolute folder")
    return Path(bpy.path.abspath(path)).expanduser().resolve()


def check_writable(out: Path) -> None:
    """Create ``out`` if needed and prove a file can be written there."""
    import tempfile

    if out.exists() and not out.is_dir():
        raise CompareError(f"output folder {out}: exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise CompareError(f"output folder {out}: cannot create it: "
                           f"{error.strerror or error}") from None
    try:
        with tempfile.NamedTemporaryFile(dir=out, prefix=".gl-compare-write-test-"):
            pass
    except OSError as error:
        raise CompareError(f"output folder {out}: not writable: "
                           f"{error.strerror or error}") from None
