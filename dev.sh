#!/usr/bin/env bash
# GL Lighting development entry point.
#
#   ./dev.sh test [pytest args]   run tests/ under every bpy in ${GL_BPY_VERSIONS:-5.0.1 4.2.23}
#   ./dev.sh render [args]        python -m sample_scenes.compare_main [args]  (bpy 5.0.1)
#   ./dev.sh lint [ruff args]     ruff check, then mypy on addon/ and node_groups/ (bpy 5.0.1 venv)
#   ./dev.sh build [args]         build + validate the extension zip into dist/ (bpy 5.0.1)
#   ./dev.sh venv [version]       only create/update .venv/bpy-<version>; print its path
#   ./dev.sh bench-vertex [args]  numpy and Geometry Nodes per-vertex shading speed  (bpy 5.0.1)
#   ./dev.sh bench [args]         tools/benchmark.py: nodes, render targets, memory (bpy 5.0.1)
#   ./dev.sh bench-bake [args]    tools/benchmark_bake.py: corner and texture bake speed (bpy 5.0.1)
#                                 (each bench writes its sections of docs/numbers.md; --no-numbers)
#
# Each bpy version gets its own virtual environment, .venv/bpy-<version>, created with
# ${GL_PYTHON:-python3.11} and filled from tools/requirements-<version>.txt. It is reused as long
# as a stamp file says the requirements (and the Python) did not change.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$ROOT"

PYTHON="${GL_PYTHON:-python3.11}"
DEFAULT_BPY="5.0.1"
BPY_VERSIONS="${GL_BPY_VERSIONS:-5.0.1 4.2.23}"

say() { printf '%s\n' "dev.sh: $*" >&2; }
die() { say "ERROR: $*"; exit 1; }

usage() {
    sed -n '2,16p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'
}

# ensure_venv VERSION [EXTRA_REQUIREMENTS_FILE...]
# Create or reuse .venv/bpy-VERSION with tools/requirements-VERSION.txt (+ extras) installed.
ensure_venv() {
    local version="$1"
    shift
    local venv=".venv/bpy-${version}"
    local reqs=("tools/requirements-${version}.txt" "$@")
    local req
    for req in "${reqs[@]}"; do
        [[ -f "$req" ]] || die "no $req (supported bpy versions: $(supported_versions))"
    done
    command -v "$PYTHON" >/dev/null 2>&1 || die "$PYTHON not found (set GL_PYTHON to a Python 3.11)"

    # What the environment is made of: the Python and the requirement files' contents.
    local want
    want="$("$PYTHON" -c 'import sys; print(sys.version)' 2>/dev/null | head -n1)"
    for req in "${reqs[@]}"; do
        want+=$'\n'"$req $(sha256sum "$req" | cut -d' ' -f1)"
    done

    local stamp_name="gl-requirements.stamp"
    [[ $# -gt 0 ]] && stamp_name="gl-requirements$(printf -- '-%s' "${@##*/}").stamp"
    local stamp="$venv/$stamp_name"

    if [[ -x "$venv/bin/python" ]] && "$venv/bin/python" -c 'import sys' >/dev/null 2>&1; then
        if [[ -f "$stamp" && "$(cat "$stamp")" == "$want" ]]; then
            say "reusing $venv (requirements unchanged)"
            return 0
        fi
        say "updating $venv …"
    else
        say "setting up $venv …"
        rm -rf "$venv"
        mkdir -p .venv
        "$PYTHON" -m venv "$venv" || die "could not create $venv with $PYTHON"
    fi
    rm -f "$stamp"
    local args=()
    for req in "${reqs[@]}"; do args+=(-r "$req"); done
    say "installing ${reqs[*]} into $venv (bpy is a large download the first time) …"
    "$venv/bin/python" -m pip install -qq --disable-pip-version-check "${args[@]}" \
        || die "pip install failed for $venv"
    printf '%s' "$want" >"$stamp"
    say "$venv ready"
}

supported_versions() {
    local f out=""
    for f in tools/requirements-[0-9]*.txt; do
        f="${f#tools/requirements-}"
        out+="${f%.txt} "
    done
    printf '%s' "${out% }"
}

venv_python() { printf '%s' "$ROOT/.venv/bpy-$1/bin/python"; }

# The Debian packages of the test judges: Mesa's llvmpipe through OSMesa (tests/support/mesa.py),
# glslang (tests/support/glsl_check.py), Chromium for three.js (tests/support/threejs.py).
JUDGE_PACKAGES=(libosmesa6 glslang-tools chromium)

# Installs the missing ones with apt-get as root (CI); anyone else gets the command to run.
ensure_judge_packages() {
    command -v dpkg-query >/dev/null 2>&1 \
        || die "no dpkg-query: the test judges need the Debian packages ${JUDGE_PACKAGES[*]}"
    local package missing=()
    for package in "${JUDGE_PACKAGES[@]}"; do
        [[ "$(dpkg-query -W -f='${Status}' "$package" 2>/dev/null)" == "install ok installed" ]] \
            || missing+=("$package")
    done
    [[ ${#missing[@]} -eq 0 ]] && return 0
    if [[ "$(id -u)" != 0 ]]; then
        die "the test judges need Debian packages that are missing; run:
    sudo apt-get update && sudo apt-get install -y --no-install-recommends ${missing[*]}"
    fi
    say "installing the test judges' Debian packages: ${missing[*]} …"
    DEBIAN_FRONTEND=noninteractive apt-get update -qq >&2 || die "apt-get update failed"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        "${missing[@]}" >&2 || die "apt-get install ${missing[*]} failed"
}

# An npm tool of the tests, pinned by DIR/package-lock.json, reinstalled when the lockfile
# changes: the Khronos glTF Validator (tools/gltf_validator) for the bake's export tests,
# three.js and its browser driver (tools/threejs_viewer) for tests/support/threejs.py, Godot
# 4's shader compiler (a Godot web export, tools/godot_shader_check) for tests/support/godot.py.
# Arguments after DIR go to npm ci.
ensure_npm_tool() {
    local dir="$1"
    shift
    local stamp="$dir/node_modules/.gl-lock.sha256"
    local want
    want="$(sha256sum "$dir/package-lock.json" | cut -d' ' -f1)"
    if [[ -f "$stamp" && "$(cat "$stamp")" == "$want" ]]; then
        return 0
    fi
    command -v npm >/dev/null 2>&1 || die "npm not found ($dir needs node 20 and npm)"
    say "installing $dir/node_modules …"
    npm ci --prefix "$dir" --no-audit --no-fund --loglevel=error "$@" >&2 \
        || die "npm ci failed in $dir"
    printf '%s' "$want" >"$stamp"
}

cmd_test() {
    ensure_judge_packages
    ensure_npm_tool tools/gltf_validator
    ensure_npm_tool tools/threejs_viewer
    # its install script would copy the Godot export into a web project: not wanted
    ensure_npm_tool tools/godot_shader_check --ignore-scripts
    local version rc line
    local -a summary=()
    local total_passed=0 total_failed=0 total_skipped=0 failed_versions=0
    local report_dir
    report_dir="$(mktemp -d)"
    # shellcheck disable=SC2064
    trap "rm -rf '$report_dir'" EXIT

    # `tests` unless the arguments name test files or node ids themselves
    local arg
    local -a targets=(tests)
    for arg in "$@"; do
        if [[ "$arg" != -* && -e "${arg%%::*}" ]]; then
            targets=()
            break
        fi
    done

    for version in $BPY_VERSIONS; do
        say "=== bpy ${version} ==="
        if ! (ensure_venv "$version"); then
            summary+=("bpy ${version}: FAILED (could not set up .venv/bpy-${version})")
            failed_versions=$((failed_versions + 1))
            continue
        fi
        local report="$report_dir/junit-${version}.xml"
        set +e
        "$(venv_python "$version")" -m pytest "${targets[@]}" "$@" \
            --junitxml="$report" -o junit_family=xunit2
        rc=$?
        set -e

        local counts="" passed failed skipped
        if counts="$("$(venv_python "$version")" tools/junit_counts.py "$report" 2>/dev/null)"; then
            read -r passed failed skipped <<<"$counts"
            total_passed=$((total_passed + passed))
            total_failed=$((total_failed + failed))
            total_skipped=$((total_skipped + skipped))
            counts="${passed} passed, ${failed} failed, ${skipped} skipped"
        else
            counts="no report"
        fi
        case "$rc" in
            0) line="ok" ;;
            5) line="FAILED (pytest collected no tests, exit 5)" ;;
            *) line="FAILED (pytest exit ${rc})" ;;
        esac
        [[ "$rc" == 0 ]] || failed_versions=$((failed_versions + 1))
        summary+=("bpy ${version}: ${line} — ${counts}")
    done

    echo
    echo "==== dev.sh test summary ===="
    for line in "${summary[@]}"; do echo "$line"; done
    echo "total: ${total_passed} passed, ${total_failed} failed, ${total_skipped} skipped"
    [[ "$failed_versions" == 0 ]]
}

cmd_render() {
    # The main job: the default sample scene's GL look against Cycles -> out/<scene>/report.html
    ensure_venv "$DEFAULT_BPY"
    exec "$(venv_python "$DEFAULT_BPY")" -m sample_scenes.compare_main "$@"
}

cmd_lint() {
    ensure_venv "$DEFAULT_BPY" tools/requirements-lint.txt
    local venv="$ROOT/.venv/bpy-$DEFAULT_BPY"
    "$venv/bin/ruff" check "$@"
    # addon/ and node_groups/ import each other relatively, as subpackages of the installed
    # extension: mypy checks them as such through a package link to the checkout.
    local work
    work="$(mktemp -d)"
    # shellcheck disable=SC2064
    trap "rm -rf '$work'" EXIT
    ln -s "$ROOT" "$work/gl_lighting"
    (cd "$work" && "$venv/bin/python" -m mypy --config-file "$ROOT/pyproject.toml" \
        --cache-dir "$work/cache" -p gl_lighting.addon -p gl_lighting.node_groups)
}

cmd_build() {
    ensure_venv "$DEFAULT_BPY"
    exec "$(venv_python "$DEFAULT_BPY")" tools/build_extension.py "$@"
}

# run_bench COMMAND SCRIPT [ARGS...]: a benchmark under bpy 5.0.1. It writes its sections of
# docs/numbers.md with the command as given here (tools/numbers_doc.py reads GL_DEV_COMMAND).
run_bench() {
    local name="$1" script="$2"
    shift 2
    ensure_venv "$DEFAULT_BPY"
    local shown="./dev.sh $name"
    [[ $# -gt 0 ]] && shown+="$(printf ' %q' "$@")"
    GL_DEV_COMMAND="$shown" GL_DEV_SCRIPT="$script" \
        exec "$(venv_python "$DEFAULT_BPY")" "$script" "$@"
}

cmd_venv() {
    local version="${1:-$DEFAULT_BPY}"
    ensure_venv "$version"
    printf '%s\n' "$ROOT/.venv/bpy-$version"
}

main() {
    local cmd="${1:-}"
    [[ $# -gt 0 ]] && shift
    case "$cmd" in
        test) cmd_test "$@" ;;
        render) cmd_render "$@" ;;
        lint) cmd_lint "$@" ;;
        build) cmd_build "$@" ;;
        venv) cmd_venv "$@" ;;
        bench-vertex) run_bench bench-vertex tools/benchmark_vertex.py "$@" ;;
        bench) run_bench bench tools/benchmark.py "$@" ;;
        bench-bake) run_bench bench-bake tools/benchmark_bake.py "$@" ;;
        -h | --help | help) usage ;;
        "") usage; exit 2 ;;
        *) say "unknown command: $cmd"; usage >&2; exit 2 ;;
    esac
}

main "$@"
