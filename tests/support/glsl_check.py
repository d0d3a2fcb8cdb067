"""glslang, Khronos' reference GLSL front end, as a judge of GLSL and GLSL ES source.

Debian `glslang-tools` (`glslangValidator`, installed by ./dev.sh test). The language is the
one the source's `#version` names, as for a real compiler: `#version 100` is GLSL ES 1.00
(WebGL 1, three.js's ShaderMaterial; glslang then holds it to ES rules such as a default
float precision in fragment shaders), `#version 120` desktop GLSL 1.20; without a
`#version` glslang takes 100 (ES). It parses and type-checks; it runs nothing (Mesa's
run_glsl runs desktop GLSL).
"""

from __future__ import annotations

import shutil
import subprocess

STAGES = ("vert", "frag")


class JudgeMissing(RuntimeError):
    """glslangValidator is not installed."""


def _validator() -> str:
    found = shutil.which("glslangValidator")
    if found is None:
        raise JudgeMissing("glslangValidator is not installed: ./dev.sh test installs it "
                           "(apt-get install glslang-tools)")
    return found


def require() -> str:
    """glslang's version line; raises JudgeMissing if it cannot run (the `glslang` fixture
    calls it, so a test of a missing judge errors with the reason)."""
    done = subprocess.run([_validator(), "--version"], capture_output=True, text=True,
                          timeout=60)
    if done.returncode != 0:
        raise JudgeMissing(f"glslangValidator --version failed: {done.stderr}")
    return done.stdout.splitlines()[0]


def errors(source: str, stage: str) -> list[str]:
    """glslang's error lines for `source` as a `stage` ('vert' | 'frag') shader, such as
    "ERROR: 0:2: 'v' : undeclared identifier" (line 2 of the source); [] if it is valid."""
    if stage not in STAGES:
        raise ValueError(f"stage must be one of {STAGES}, got {stage!r}")
    done = subprocess.run([_validator(), "--stdin", "-S", stage], input=source,
                          capture_output=True, text=True, timeout=60)
    found = [line.strip() for line in done.stdout.splitlines()
             if line.startswith("ERROR:") and "compilation errors" not in line
             and "compilation terminated" not in line]
    if done.returncode != 0 and not found:
        raise RuntimeError(f"glslangValidator failed without an error line (exit "
                           f"{done.returncode}):\n{done.stdout}{done.stderr}")
    if done.returncode == 0 and found:
        raise RuntimeError(f"glslangValidator passed a shader it reported errors in:\n"
                           f"{done.stdout}")
    return found
