"""``bpy.ops.gl_lighting.compare``: the GL look against Cycles' physically based render.

- exactness: Lambert materials under one 'PHYSICAL' light with direct light only: the GL look
  equals Cycles' render of the compare feature's own derived materials to 1e-4 relative,
  in report.json and in the EXRs (read here with OpenEXR, independently of the add-on);
- the report: every field present, finite and typed; the PNGs at their sizes; the HTML
  naming every picture;
- the ladder: noise falls with samples, the GL look is faster than Cycles at its top;
- the scene comes back exactly (a full dump before and after), after success, a failure
  midway, Ctrl-C and cancel; bad input is refused with a clear message and changes nothing.
"""

from __future__ import annotations

import importlib
import json
import math
import os
import signal
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from types import SimpleNamespace

import blender_utils
import bpy
import numpy as np
import OpenEXR
import pytest
import tree_dump as td
from paths import REPO_ROOT

from sample_scenes import lambert_spheres

RELATIVE = 1e-4
SCENE_SIZE = (960, 540)


def _module(name: str):
    return importlib.import_module(f"{blender_utils.addon_module_name}.addon.compare.{name}")


# --- scenes and dumps ---------------------------------------------------------------------


def lambert_scene(kind: str = "SPOT") -> bpy.types.Scene:
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = SCENE_SIZE
    lambert_spheres.build(scene, kind)
    return scene


def glossy_scene() -> bpy.types.Scene:
    """Two GL materials with specular (one emissive) under a CLASSIC point light with
    quadratic attenuation and a sun, GL look applied."""
    scene = bpy.context.scene
    scene.render.resolution_x, scene.render.resolution_y = SCENE_SIZE
    from sample_scenes import common

    common.dark_world(scene)
    for i, (diffuse, specular, shininess) in enumerate((((0.6, 0.2, 0.1), (0.8, 0.8, 0.8), 40.0),
                                                        ((0.1, 0.4, 0.7), (0.3, 0.3, 0.3), 4.0))):
        material = common.gl_material(f"Glossy {i}", diffuse=diffuse, specular=specular,
                                      shininess=shininess,
                                      emission=(0.05, 0.0, 0.0) if i else (0.0, 0.0, 0.0))
        common.mesh_object(scene, f"Ball {i}", common.uv_sphere_mesh(f"Ball {i}", 1.0, 24, 12),
                           material, location=(2.4 * i - 1.2, 0.0, 0.0))
    common.camera(scene, (0.0, -8.0, 1.0), (0.0, 0.0, 0.0), lens=45.0)
    common.gl_light(scene, "Lamp", "POINT", (1.0, -4.0, 3.0), attenuation=(0.0, 0.0, 0.04))
    common.gl_light(scene, "Sun", "SUN", (0.0, -5.0, 5.0), target=(0.0, 0.0, 0.0),
                    diffuse=(0.3, 0.3, 0.35), specular=(0.3, 0.3, 0.35))
    common.apply_gl_look(scene)
    return scene


def user_render_settings(scene: bpy.types.Scene) -> None:
    """Render settings unlike the comparison's, which it must give back."""
    render = scene.render
    render.engine = "CYCLES"
    render.resolution_percentage = 50
    render.film_transparent = False
    render.use_border, render.border_max_x = True, 0.6
    render.use_compositing = True
    render.filepath = "//my_renders/frame_"
    settings = render.image_settings
    if hasattr(settings, "media_type"):
        settings.media_type = "IMAGE"
    settings.file_format = "JPEG"
    settings.quality = 77
    cycles = scene.cycles
    cycles.samples = 77
    cycles.pixel_filter_type = "BLACKMAN_HARRIS"
    cycles.filter_width = 2.25
    cycles.use_denoising = True
    cycles.sample_clamp_indirect = 3.0
    cycles.max_bounces = 5
    scene.eevee.taa_render_samples = 33
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.exposure = 0.5


def dump() -> dict:
    """The whole user-visible state the comparison touches or could touch."""
    td.settle()
    scene = bpy.context.scene
    structs = {  # first: in 4.2, reading `light.cycles` creates its (empty) storage
        "render": td.dump_struct(scene.render),
        "cycles": td.dump_struct(scene.cycles),
        "eevee": td.dump_struct(scene.eevee),
        "view": td.dump_struct(scene.view_settings),
        "display": td.dump_struct(scene.display_settings),
        "gl": td.dump_struct(scene.gl_lighting),
        "lights": {li.name_full: td.dump_struct(li) for li in bpy.data.lights},
        "worlds": {w.name_full: td.dump_tree(w.node_tree) for w in bpy.data.worlds},
        "images": sorted(i.name_full for i in bpy.data.images if i.name != "Render Result"),
        "camera": scene.camera.name if scene.camera else None,
        "engine": scene.render.engine,
    }
    return {"file": td.dump_file(), "values": td.dump_values(), **structs}


def assert_restored(before: dict, after: dict, what: str) -> None:
    """``tree_dump.assert_same``, except for one value Blender initializes by itself: 5.0's
    output linear colour space reads '' until the output format first changes (in the UI as
    here), and no API sets it back to unset."""
    linear = ("render", "image_settings", "linear_colorspace_settings")
    old, new = before, after
    for key in linear:
        old, new = old.get(key, {}), new.get(key, {})
    if old.get("name") == "" and "name" in new:
        new = dict(new)
        new["name"] = ""
        after = {**after, "render": {**after["render"], "image_settings": {
            **after["render"]["image_settings"], "linear_colorspace_settings": new}}}
    td.assert_same(before, after, what)


def compare(out: Path, **kwargs) -> dict:
    """Run the operator (tiny defaults) and return report.json."""
    options = dict(output_dir=str(out), size=48, samples="1 4", reference_samples=8,
                   shadings={"PHONG"}, specular_models={"BLINN"})
    options.update(kwargs)
    assert bpy.ops.gl_lighting.compare(**options) == {"FINISHED"}
    return json.loads((out / "report.json").read_text(encoding="utf-8"))


def by_name(report: dict) -> dict[str, dict]:
    return {r["name"]: r for r in report["renders"]}


def read_exr(path: Path) -> np.ndarray:
    with OpenEXR.File(str(path), separate_channels=True) as exr:
        channels = exr.parts[0].channels
        return np.stack([np.asarray(channels[c].pixels, np.float64) for c in "RGBA"], -1)


def png_size(path: Path) -> tuple[int, int]:
    return _module("pixels").png_size(path)


# --- exactness ------------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["POINT", "SPOT", "SUN"])
def test_gl_look_equals_cycles_where_the_models_agree(gl, tmp_path, kind):
    """Lambert + one PHYSICAL light + direct light only: the compare feature's derived
    materials (a Diffuse BSDF) and lights render what the GL look renders. The GL look takes
    as many samples as the reference, so both average the same camera rays (a 0.01 px
    filter still moves them by up to 0.005 px)."""
    lambert_scene(kind)
    report = compare(tmp_path, size=96, samples="1", reference_samples=16, gl_samples=16,
                     max_bounces=0)
    renders = by_name(report)
    gl_look = renders["cycles-gl-phong-blinn"]
    assert gl_look["covered_pixels"] > 800
    assert gl_look["max_rel"] <= RELATIVE, gl_look
    assert gl_look["nonfinite"] == 0
    derived = report["mapping"]["materials"]
    assert {m["glossy_color"] == [0.0, 0.0, 0.0] for m in derived} == {True}  # Lambert only

    reference = read_exr(tmp_path / "cycles-pbr-ref-16.exr")
    image = read_exr(tmp_path / "cycles-gl-phong-blinn.exr")
    assert reference.shape == image.shape == (54, 96, 4)
    covered = (reference[..., 3] >= 0.999) & (image[..., 3] >= 0.999)
    lit = reference[..., :3].max(axis=-1) > 1e-3
    assert (covered & lit).sum() > 500  # the light reaches the spheres
    if kind == "SPOT":
        assert (covered & ~lit).sum() > 50  # and the cone cuts them
    error = np.abs(image[..., :3] - reference[..., :3])[covered]
    relative = error / np.maximum(np.abs(reference[..., :3][covered]), 1e-2)
    assert relative.max() <= RELATIVE
    assert relative.max() == pytest.approx(gl_look["max_rel"], rel=1e-3, abs=1e-9)


# --- report -----------------------------------------------------------------------------------

FIELDS = {"name": str, "label": str, "engine": str, "look": str, "role": str, "samples": int,
          "seconds": float, "prepare_seconds": float, "rmse": float, "psnr": float,
          "max_abs": float, "mean_abs": float, "nonfinite": int, "max_rel": float,
          "covered_pixels": int, "exr": str, "png": str}


def test_report_schema_files_and_sizes(gl, tmp_path):
    glossy_scene()
    report = compare(tmp_path, size=64, samples="1 4", reference_samples=8,
                     shadings={"FLAT", "GOURAUD", "PHONG"}, specular_models={"BLINN", "PHONG"})
    assert report["status"] == "completed" and report["message"] == ""
    width, height = report["resolution"]
    assert (width, height) == (64, 36)
    renders = report["renders"]
    assert len(renders) == 1 + 2 + 6
    assert len({r["name"] for r in renders}) == len(renders)
    assert report["reference"] == "cycles-pbr-ref-8"
    for r in renders:
        for key, kind in FIELDS.items():
            assert key in r, (r["name"], key)
            value = r[key]
            assert isinstance(value, kind) and not isinstance(value, bool), (r["name"], key)
            if isinstance(value, float):
                assert math.isfinite(value), (r["name"], key)
        assert r["seconds"] > 0 and r["rmse"] >= 0 and 0 <= r["psnr"] <= 200
        assert r["mean_abs"] <= r["max_abs"] and r["nonfinite"] == 0
        assert r["engine"] in ("CYCLES", "EEVEE") and r["look"] in ("PBR", "GL")
        assert png_size(tmp_path / r["png"]) == (width, height)
        assert read_exr(tmp_path / r["exr"]).shape == (height, width, 4)
        if r["role"] == "reference":
            assert r["rmse"] == 0.0 and r["heatmap"] is None
        else:
            bar = _module("images").colorbar_width(height)
            assert bar > 0 and png_size(tmp_path / r["heatmap"]) == (width + bar, height)
            assert r["heatmap_max"] > 0
    roles = [r["role"] for r in renders]
    assert roles == ["reference", "noise", "noise"] + ["model"] * 6
    gl_looks = [r for r in renders if r["look"] == "GL"]
    assert {(r["shading"], r["specular_model"]) for r in gl_looks} == {
        (s, m) for s in ("FLAT", "GOURAUD", "PHONG") for m in ("BLINN", "PHONG")}
    blinn, phong = (by_name(report)[f"cycles-gl-phong-{m}"]["rmse"] for m in ("blinn", "phong"))
    assert blinn != phong  # the specular model really changed

    assert len(report["speedups"]) == 6 * 2
    for s in report["speedups"]:
        assert math.isfinite(s["speedup"]) and s["speedup"] > 0
    assert report["skipped"] == [] and isinstance(report["warnings"], list)
    assert math.isfinite(report["total_seconds"])

    mapping = report["mapping"]
    assert any("sqrt(2/(s+2))" in note and "Walter" in note for note in mapping["notes"])
    lamp = next(li for li in mapping["lights"] if li["light"] == "Lamp")
    assert lamp["mode"] == "CLASSIC"
    assert lamp["energy"] == pytest.approx(4 * math.pi ** 2 / 0.04)  # pure k_q: exact
    glossy = next(m for m in mapping["materials"] if m["material"] == "Glossy 0")
    assert glossy["roughness"] == pytest.approx((2 / 42) ** 0.25)
    assert glossy["glossy_color"] == pytest.approx([0.8 * 8 / 42] * 3)

    sheet = _module("images").sheet_layout(len(renders), width, height)
    assert png_size(tmp_path / "sheet.png") == sheet[2:]
    assert report["files"]["sheet"] == "sheet.png"
    page = (tmp_path / "report.html").read_text(encoding="utf-8")
    for r in renders:
        assert f'src="{r["png"]}"' in page and f'href="{r["exr"]}"' in page
        if r["heatmap"]:
            assert f'src="{r["heatmap"]}"' in page
    assert 'src="sheet.png"' in page and "<svg" in page
    svg = page[page.index("<svg"):page.index("</svg>") + 6]
    ET.fromstring(svg)  # well-formed
    assert "faster than Cycles" in page and "Model difference" in page


def test_noise_falls_with_samples_and_the_gl_look_is_faster(gl, tmp_path):
    lambert_scene("POINT")  # bounces on: light between the spheres is Monte Carlo noise
    report = compare(tmp_path, size=96, samples="1 256", reference_samples=512)
    renders = by_name(report)
    one, many = renders["cycles-pbr-1"], renders["cycles-pbr-256"]
    assert many["rmse"] < one["rmse"] / 3
    gl_look = renders["cycles-gl-phong-blinn"]
    assert gl_look["seconds"] < many["seconds"]
    speedup = next(s for s in report["speedups"] if s["cycles_samples"] == 256)
    assert speedup["speedup"] == pytest.approx(many["seconds"] / gl_look["seconds"])
    assert speedup["speedup"] > 1


# --- restoring the scene ---------------------------------------------------------------------


@pytest.mark.parametrize("applied", [True, False], ids=["look_applied", "look_not_applied"])
def test_scene_is_restored_exactly(gl, tmp_path, applied):
    scene = glossy_scene()
    for key, material in td.interesting_materials(td.COMMON).items():
        td.add_mesh_object(f"User {key}", material, location=(0.0, 2.0, 0.0))
    if not applied:
        assert bpy.ops.gl_lighting.revert() == {"FINISHED"}
    scene.gl_lighting.shading = "GOURAUD"
    user_render_settings(scene)
    before = dump()
    report = compare(tmp_path, shadings={"FLAT", "PHONG"}, specular_models={"PHONG"})
    assert report["status"] == "completed"
    assert_restored(before, dump(), "the scene after compare")
    assert scene.gl_lighting.is_applied == applied


def test_own_materials_render_the_users_shaders_and_are_restored(gl, tmp_path):
    scene = glossy_scene()
    user_render_settings(scene)
    before = dump()
    report = compare(tmp_path, materials="OWN")
    assert {m.get("shader") for m in report["mapping"]["materials"]} == {"own"}
    reference = read_exr(tmp_path / "cycles-pbr-ref-8.exr")
    assert reference[..., :3].max() > 0.05  # the default Principled BSDFs, lit
    assert_restored(before, dump(), "the scene after compare")


def test_failure_midway_keeps_the_finished_files_and_restores(gl, tmp_path, monkeypatch):
    scene = glossy_scene()
    user_render_settings(scene)
    before = dump()
    render = _module("render")
    real = render.render_to_exr
    calls = []

    def failing(*args, **kwargs):
        calls.append(args)
        if len(calls) == 4:  # the first GL render, after the whole physically based side
            raise render.RenderFailed("simulated: the disk is full")
        return real(*args, **kwargs)

    monkeypatch.setattr(render, "render_to_exr", failing)
    with pytest.raises(RuntimeError, match="simulated: the disk is full"):
        bpy.ops.gl_lighting.compare(output_dir=str(tmp_path), size=48, samples="1 4",
                                    reference_samples=8)
    assert_restored(before, dump(), "the scene after a failed compare")
    report = json.loads((tmp_path / "report.json").read_text(encoding="utf-8"))
    assert report["status"] == "failed" and "disk is full" in report["message"]
    assert [r["name"] for r in report["renders"]] == ["cycles-pbr-ref-8", "cycles-pbr-1",
                                                      "cycles-pbr-4"]
    assert "cycles-gl-flat-blinn" in {s["name"] for s in report["skipped"]}
    for r in report["renders"]:
        assert (tmp_path / r["exr"]).is_file() and (tmp_path / r["png"]).is_file()
    assert (tmp_path / "sheet.png").is_file() and (tmp_path / "report.html").is_file()


@pytest.fixture
def sigint_disposition(request):
    """Run the test with SIGINT set to ``request.param`` (Python's handler unless told), and
    put back whatever the process inherited: ``./dev.sh test &``, nohup jobs and some CI
    runners start with SIGINT ignored, and the test must not depend on that."""
    wanted = getattr(request, "param", signal.default_int_handler)
    previous = signal.signal(signal.SIGINT, wanted)
    yield wanted
    signal.signal(signal.SIGINT, previous)


def _sigint_during(monkeypatch, how: str = "signal") -> None:
    """Interrupt while cycles-pbr-1 renders: a real SIGINT (which Cycles' callback would
    swallow) or a KeyboardInterrupt raised in our own code after it is written."""
    render = _module("render")
    real = render.render_to_exr

    def interrupted(*args, **kwargs):
        if args[2].name == "cycles-pbr-1.exr":
            if how == "signal":
                os.kill(os.getpid(), signal.SIGINT)
                return real(*args, **kwargs)
            real(*args, **kwargs)
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(render, "render_to_exr", interrupted)


@pytest.mark.parametrize("how", ["signal", "exception"])
def test_ctrl_c_stops_after_the_current_render_and_restores(gl, tmp_path, monkeypatch, how,
                                                            sigint_disposition):
    """A real SIGINT during a render stops the loop once that render is written; a
    KeyboardInterrupt in our own code does too."""
    scene = glossy_scene()
    before = dump()
    _sigint_during(monkeypatch, how)
    result = bpy.ops.gl_lighting.compare(output_dir=str(tmp_path), size=48, samples="1 4",
                                         reference_samples=8)
    assert result == {"CANCELLED"}
    assert_restored(before, dump(), "the scene after Ctrl-C")
    report = json.loads((tmp_path / "report.json").read_text(encoding="utf-8"))
    assert report["status"] == "cancelled" and "Ctrl-C" in report["message"]
    finished = ["cycles-pbr-ref-8"] + (["cycles-pbr-1"] if how == "signal" else [])
    assert [r["name"] for r in report["renders"]] == finished
    assert (tmp_path / "cycles-pbr-1.exr").is_file()  # written before the interrupt
    assert not (tmp_path / "cycles-pbr-4.exr").exists()
    assert scene.gl_lighting.is_applied
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


@pytest.mark.parametrize("sigint_disposition", [signal.SIG_IGN], indirect=True)
def test_ctrl_c_ignored_by_the_parent_stays_ignored(gl, tmp_path, monkeypatch,
                                                    sigint_disposition):
    """A process started with SIGINT ignored (a background job, nohup) was told by its parent
    not to stop on it, as Python itself honours at start-up: the comparison runs to the end
    and leaves the disposition as it found it."""
    glossy_scene()
    before = dump()
    _sigint_during(monkeypatch)
    result = bpy.ops.gl_lighting.compare(output_dir=str(tmp_path), size=48, samples="1",
                                         reference_samples=4, shadings={"PHONG"},
                                         specular_models={"BLINN"})
    assert result == {"FINISHED"}
    assert_restored(before, dump(), "the scene after an ignored Ctrl-C")
    report = json.loads((tmp_path / "report.json").read_text(encoding="utf-8"))
    assert report["status"] == "completed"
    assert "cycles-gl-phong-blinn" in [r["name"] for r in report["renders"]]
    assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN


def test_cancel_between_steps_restores(gl, tmp_path):
    """What the modal operator does on Esc: steps, then cancel; here in the GL phase, with
    the look switched to another variant and the derived materials put back already."""
    scene = glossy_scene()
    user_render_settings(scene)
    before = dump()
    plan, session_module = _module("plan"), _module("session")
    options = plan.Options(output_dir=str(tmp_path), samples=(1,), reference_samples=4,
                           size=48, shadings=("FLAT", "PHONG"), specular_models=("PHONG",))
    session = session_module.Session(scene, bpy.context.view_layer, options)
    assert session.step()  # the reference: derived materials and lights in place
    pbr = _module("pbr")
    tagged = [n for m in bpy.data.materials if m.node_tree for n in m.node_tree.nodes
              if pbr.NODE_TAG in n]
    assert tagged and any(n.name.startswith("Glossy") for n in tagged)
    assert bpy.data.lights["Lamp"].energy == pytest.approx(4 * math.pi ** 2 / 0.04)
    assert session.step() and session.step()  # cycles 1, then GL flat/phong
    assert scene.gl_lighting.shading == "FLAT" and scene.gl_lighting.specular_model == "PHONG"
    session.cancel()
    assert_restored(before, dump(), "the scene after cancel")
    report = json.loads((tmp_path / "report.json").read_text(encoding="utf-8"))
    assert report["status"] == "cancelled" and len(report["renders"]) == 3
    assert [s["name"] for s in report["skipped"]] == ["cycles-gl-phong-phong"]
    assert not session.step()  # finished: nothing more runs


# --- bad input ---------------------------------------------------------------------------------


def _no_camera():
    scene = glossy_scene()
    camera = scene.camera
    scene.camera = None
    bpy.data.objects.remove(camera)


def _no_lights():
    glossy_scene()
    for obj in [o for o in bpy.data.objects if o.type == "LIGHT"]:
        bpy.data.objects.remove(obj)


@pytest.mark.parametrize("case, setup, kwargs, words", [
    ("unwritable_output", glossy_scene, {"output_dir": "<file>/sub"}, ["output folder"]),
    ("output_is_a_file", glossy_scene, {"output_dir": "<file>"}, ["not a folder"]),
    ("no_camera", _no_camera, {}, ["no camera"]),
    ("no_lights", _no_lights, {}, ["no lights"]),
    ("no_objects", lambda: td.basic_scene(), {}, ["no mesh object"]),
    ("bad_ladder", glossy_scene, {"samples": "1 four 16"}, ["sample ladder"]),
    ("zero_samples", glossy_scene, {"samples": "0 4"}, ["at least 1"]),
    ("no_cycles", glossy_scene, {"engines": {"EEVEE"}}, ["Cycles must be among"]),
    ("no_shading", glossy_scene, {"shadings": set()}, ["shading"]),
])
def test_bad_input_is_refused_and_changes_nothing(gl, tmp_path, case, setup, kwargs, words):
    setup()
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    out = tmp_path / "out"
    options = dict(output_dir=str(out), size=32, samples="1", reference_samples=2)
    options.update({k: (v.replace("<file>", str(blocker)) if isinstance(v, str) else v)
                    for k, v in kwargs.items()})
    before = dump()
    with pytest.raises(RuntimeError) as error:
        bpy.ops.gl_lighting.compare(**options)
    for word in words:
        assert word.lower() in str(error.value).lower(), str(error.value)
    assert_restored(before, dump(), f"the scene after {case}")
    assert not (out / "report.json").exists()
    assert blocker.read_text() == "not a folder"


def test_unavailable_eevee_is_reported_and_the_rest_completes(gl, tmp_path, monkeypatch):
    glossy_scene()
    before = dump()
    render = _module("render")
    monkeypatch.setitem(render.ENGINE_IDS, "EEVEE", "NO_SUCH_ENGINE")
    report = compare(tmp_path, engines={"CYCLES", "EEVEE"})
    assert report["status"] == "completed"
    assert {r["engine"] for r in report["renders"]} == {"CYCLES"}
    assert {s["name"] for s in report["skipped"]} == {"eevee-pbr-16", "eevee-gl-phong-blinn"}
    assert any("EEVEE" in w and "left out" in w for w in report["warnings"])
    assert_restored(before, dump(), "the scene after compare")


class FakeModal:
    """The compare operator's modal methods on a plain object: Blender runs modal operators
    only with an event loop, which background mode lacks."""

    def __init__(self, session) -> None:
        cls = bpy.types.GL_LIGHTING_OT_compare
        self._session, self._timer, self.open_results = session, None, False
        self.reports: list[tuple[set, str]] = []
        for name in ("modal", "_stop", "_end", "cancel"):
            setattr(self, name, getattr(cls, name).__get__(self))

    def report(self, kind: set, text: str) -> None:
        self.reports.append((kind, text))


@pytest.mark.parametrize("esc_after", [None, 2], ids=["to_the_end", "esc"])
def test_modal_steps_on_timer_and_stops_on_esc(gl, tmp_path, esc_after):
    scene = glossy_scene()
    before = dump()
    plan, session_module, state = _module("plan"), _module("session"), _module("state")
    options = plan.Options(output_dir=str(tmp_path), samples=(1,), reference_samples=4,
                           size=32, shadings=("PHONG",), specular_models=("BLINN",))
    operator = FakeModal(session_module.Session(scene, bpy.context.view_layer, options))
    context = SimpleNamespace(window_manager=bpy.context.window_manager, scene=scene,
                              screen=None)
    state.RUNNING.add(scene.name_full)
    results, ticks = [], 0
    while not results or results[-1] == {"RUNNING_MODAL"}:
        event = "ESC" if ticks == esc_after else "TIMER"
        results.append(operator.modal(context, SimpleNamespace(type=event, value="PRESS")))
        ticks += 1
        if results[-1] == {"RUNNING_MODAL"}:  # other events are held back, not acted on
            other = operator.modal(context, SimpleNamespace(type="MOUSEMOVE", value="NOTHING"))
            assert other == {"RUNNING_MODAL"}
    report = json.loads((tmp_path / "report.json").read_text(encoding="utf-8"))
    if esc_after is None:
        assert results[-1] == {"FINISHED"} and report["status"] == "completed"
        assert len(report["renders"]) == 3
    else:
        assert results[-1] == {"CANCELLED"} and report["status"] == "cancelled"
        assert len(report["renders"]) == esc_after
    assert scene.name_full not in state.RUNNING
    assert state.SHOWN[scene.name_full].status == report["status"]
    assert_restored(before, dump(), "the scene after the modal comparison")


def test_invoke_without_a_window_runs_synchronously(gl, tmp_path):
    glossy_scene()
    result = bpy.ops.gl_lighting.compare("INVOKE_DEFAULT", output_dir=str(tmp_path), size=32,
                                         samples="1", reference_samples=2,
                                         shadings={"PHONG"}, specular_models={"BLINN"})
    assert result == {"FINISHED"}
    assert (tmp_path / "report.html").is_file()


@pytest.mark.eevee
def test_eevee_renders_the_gl_look(gl, tmp_path):
    glossy_scene()
    before = dump()
    report = compare(tmp_path, engines={"CYCLES", "EEVEE"})
    renders = by_name(report)
    assert {"eevee-pbr-16", "eevee-gl-phong-blinn"} <= set(renders)
    assert renders["eevee-gl-phong-blinn"]["rmse"] < 0.2
    assert_restored(before, dump(), "the scene after compare")


# --- the panel, From Principled, the mapping -----------------------------------------------


def test_panel_draws_compare_and_the_last_results(gl, tmp_path):
    import ui_fakes

    scene = glossy_scene()
    panel = ui_fakes.panel("SCENE_PT_gl_lighting")
    before = ui_fakes.draw(panel, ui_fakes.context_for(scene, None))
    ops = [c for c in before.operators if c.idname == "gl_lighting.compare"]
    assert ops and ops[0].properties.values["engines"] == {"CYCLES"}
    assert {"gl_lighting.materials_from_principled"} <= {c.idname for c in before.operators}
    ui_fakes.assert_names_exist("scene panel", before)
    compare(tmp_path)
    after = ui_fakes.draw(panel, ui_fakes.context_for(scene, None))
    texts = [c.text for c in after.labels]
    assert any("RMSE" in t for t in texts) and any("gl phong blinn" in t for t in texts)
    ui_fakes.assert_names_exist("scene panel after compare", after)


def _principled_material(name: str, **inputs) -> bpy.types.Material:
    material = td.new_material(name)
    bsdf = material.node_tree.nodes["Principled BSDF"]
    for key, value in inputs.items():
        bsdf.inputs[key].default_value = value
    return material


def test_materials_from_principled_inverts_the_mapping(gl):
    physical = importlib.import_module(
        f"{blender_utils.addon_module_name}.node_groups.equation.physical")
    td.basic_scene()
    plastic = _principled_material("Plastic", **{"Base Color": (0.5, 0.2, 0.1, 1.0),
                                                  "Roughness": 0.4, "Metallic": 0.0})
    gold = _principled_material("Gold", **{"Base Color": (1.0, 0.8, 0.3, 1.0),
                                           "Roughness": 0.3, "Metallic": 1.0,
                                           "Emission Color": (1.0, 0.5, 0.0, 1.0),
                                           "Emission Strength": 0.2})
    plain = td.make_no_nodes("Plain") if bpy.app.version >= (5, 0, 0) else None
    for i, material in enumerate(m for m in (plastic, gold, plain) if m is not None):
        td.add_mesh_object(f"Object {i}", material, location=(i, 0.0, 0.0))
    assert bpy.ops.gl_lighting.materials_from_principled() == {"FINISHED"}

    s = 2 / 0.4 ** 4 - 2
    assert plastic.gl_lighting.shininess == pytest.approx(s, rel=1e-5)
    assert tuple(plastic.gl_lighting.diffuse) == pytest.approx((0.5, 0.2, 0.1), rel=1e-5)
    assert tuple(plastic.gl_lighting.ambient) == pytest.approx((0.5, 0.2, 0.1), rel=1e-5)
    f0 = 0.04  # IOR 1.5, Specular IOR Level 0.5
    assert tuple(plastic.gl_lighting.specular) == pytest.approx([f0 / physical.lobe_scale(s)] * 3,
                                                         rel=1e-4)
    # The forward mapping gives the Principled roughness and reflectance back.
    assert physical.roughness_from_shininess(plastic.gl_lighting.shininess) == \
        pytest.approx(0.4, rel=1e-5)
    assert physical.glossy_color(tuple(plastic.gl_lighting.specular),
                                 plastic.gl_lighting.shininess) == pytest.approx([f0] * 3,
                                                                                 rel=1e-4)
    assert tuple(gold.gl_lighting.diffuse) == pytest.approx((0.0, 0.0, 0.0), abs=1e-7)
    assert gold.gl_lighting.shininess == pytest.approx(2 / 0.3 ** 4 - 2, rel=1e-5)
    assert tuple(gold.gl_lighting.emission) == pytest.approx((0.2, 0.1, 0.0), rel=1e-5)
    assert bpy.data.lights["Lamp"].gl_lighting.mode == "PHYSICAL"


def test_materials_from_principled_reads_through_an_applied_look(gl):
    scene = td.basic_scene()
    material = _principled_material("Plastic", **{"Base Color": (0.3, 0.6, 0.2, 1.0)})
    td.add_mesh_object("Object", material)
    assert bpy.ops.gl_lighting.apply() == {"FINISHED"}
    assert bpy.ops.gl_lighting.materials_from_principled(physical_lights=False) == \
        {"FINISHED"}
    assert tuple(material.gl_lighting.diffuse) == pytest.approx((0.3, 0.6, 0.2), rel=1e-5)
    assert bpy.data.lights["Lamp"].gl_lighting.mode == "CLASSIC"
    assert scene.gl_lighting.is_applied


def test_materials_from_principled_without_any_is_refused(gl):
    td.basic_scene()
    material = td.new_material("Diffuse")
    tree = material.node_tree
    tree.nodes.remove(tree.nodes["Principled BSDF"])
    tree.links.new(tree.nodes.new("ShaderNodeBsdfDiffuse").outputs[0],
                   tree.nodes["Material Output"].inputs["Surface"])
    td.add_mesh_object("Object", material)
    with pytest.raises(RuntimeError, match="Principled"):
        bpy.ops.gl_lighting.materials_from_principled()


def test_mapping_round_trips_and_limits(gl):
    physical = importlib.import_module(
        f"{blender_utils.addon_module_name}.node_groups.equation.physical")
    for s in (0.0, 1.0, 6.0, 10.0, 51.2, 128.0):
        r = physical.roughness_from_shininess(s)
        assert 0.0 < r <= 1.0
        assert physical.shininess_from_roughness(r) == pytest.approx(s, abs=1e-9)
        m = r * r  # Beckmann slope
        assert m == pytest.approx(math.sqrt(2 / (s + 2)))
    assert physical.shininess_from_roughness(0.0) == physical.MAX_SHININESS
    assert physical.lobe_scale(0.0) == 1.0 and physical.lobe_scale(38.0) == pytest.approx(0.2)
    color, energy = physical.light_power("SUN", (0.5, 1.0, 0.25), (1, 0, 0), 3.0)
    assert color == (0.5, 1.0, 0.25) and energy == pytest.approx(math.pi)
    color, energy = physical.light_power("POINT", (2.0, 1.0, 0.0), (1.0, 0.0, 0.0), 3.0)
    assert color == (1.0, 0.5, 0.0) and energy == pytest.approx(2 * 4 * math.pi ** 2 * 9)
    _, energy = physical.light_power("SPOT", (1.0, 1.0, 1.0), (1.0, 0.5, 0.25), 2.0)
    assert energy == pytest.approx(4 * math.pi ** 2 * 4 / (1 + 1 + 1))
    assert physical.light_power("POINT", (0.0, 0.0, 0.0), (1, 0, 0), 1.0)[1] == 0.0


# --- headless command ----------------------------------------------------------------------


def test_headless_command(gl, tmp_path):
    out = tmp_path / "report"
    env = {k: v for k, v in os.environ.items() if k != "BLENDER_USER_RESOURCES"}
    result = subprocess.run(
        [sys.executable, "-m", "sample_scenes.compare_main", "--scene", "lambert_spheres",
         "--out", str(out), "--size", "32", "--samples", "1", "--reference-samples", "2",
         "--shading", "PHONG", "--specular", "BLINN"],
        cwd=REPO_ROOT, env=env, capture_output=True, text=True, timeout=240)
    assert result.returncode == 0, result.stderr[-3000:]
    report = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert report["status"] == "completed" and len(report["renders"]) == 3
    assert "cycles-gl-phong-blinn" in result.stdout
    assert "3/3" in result.stderr  # the progress bar
    assert "Fra:" not in result.stdout  # Blender's render log is silenced

    bad = subprocess.run([sys.executable, "-m", "sample_scenes.compare_main", "--scene",
                          "nope"], cwd=REPO_ROOT, env=env, capture_output=True, text=True,
                         timeout=60)
    assert bad.returncode == 2 and "unknown scene" in bad.stderr
