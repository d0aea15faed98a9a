#!/usr/bin/env bash
# aa-suite's one entry point. On a fresh Debian 12 machine (as root, or a user with sudo):
#   bash run.sh main   # install what is missing, build, run every sample, write out/report/
#   bash run.sh test   # install what is missing, build, run the whole test suite (CTest)
# Other verbs: build (install + build only), report (main without rebuilding), sanitize (ASan+UBSan
# build + tests), fuzz [seconds] (libFuzzer on the scene parser), goldens (regenerate
# reference_images/), figures (regenerate the sample pages' figures and tables), deps (install
# only), fresh-check (the two commands on a bare debootstrap root: scripts/fresh_check.sh).
set -euo pipefail
cd "$(dirname "$0")"
ROOT=$(pwd)
BUILD=${AA_BUILD_DIR:-$ROOT/build}
JOBS=${AA_JOBS:-$(nproc 2>/dev/null || echo 2)}

log() { printf '[aa-suite] %s\n' "$*" >&2; }
# The system's Python 3, which sees Debian's python3-openimageio (a python3 earlier on PATH,
# pyenv's or a venv's, may not); the tests' CMake makes the same choice.
py() { if [ -x /usr/bin/python3 ]; then /usr/bin/python3 "$@"; else python3 "$@"; fi; }

# Debian packages the suite needs, by purpose. Each is installed only if missing.
BUILD_PKGS="g++ make cmake pkg-config"
LIB_PKGS="libosmesa6-dev libegl-dev libgl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri libglm-dev
  libopenimageio-dev openimageio-tools catch2 nlohmann-json3-dev libcli11-dev zlib1g-dev"
REPORT_PKGS="gnuplot-nox python3 python3-openimageio python3-numpy python3-cairo"
FIGURES_PKGS="python3-openimageio python3-numpy"
TEST_PKGS="chromium python3-openimageio python3-numpy"
FUZZ_PKGS="clang libclang-rt-14-dev"

install_missing() {
    local missing=()
    for p in "$@"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
            missing+=("$p")
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    local sudo=()
    if [ "$(id -u)" -ne 0 ]; then
        command -v sudo >/dev/null || { log "need root or sudo to install: ${missing[*]}"; exit 2; }
        sudo=(sudo)
    fi
    log "installing: ${missing[*]}"
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
        "${missing[@]}" >/dev/null
}

build() { # build [extra cmake args...]
    local dir=$1; shift
    cmake -S "$ROOT" -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
    cmake --build "$dir" -j "$JOBS"
}

verb=${1:-main}
shift || true
case "$verb" in
deps)
    install_missing $BUILD_PKGS $LIB_PKGS $REPORT_PKGS $TEST_PKGS ;;
build)
    install_missing $BUILD_PKGS $LIB_PKGS
    build "$BUILD" ;;
main)
    install_missing $BUILD_PKGS $LIB_PKGS $REPORT_PKGS
    build "$BUILD"
    # The hard cases first: the report renders their results (out/report/hard_cases.json).
    mkdir -p "$ROOT/out/report"
    backend=egl # the samples' default: OSMesa where it is built and works
    "$BUILD/bin/aa_caps" --backend osmesa --json >/dev/null 2>&1 && backend=osmesa
    log "hard cases on $backend"
    report_all() {
        # Failed cases do not stop the report (it shows them); a crash is said, not hidden.
        local rc=0
        py "$ROOT/tests/hard_cases.py" --bin "$BUILD/bin" --backend "$backend" \
            --report "$ROOT/out/report/hard_cases.json" >"$ROOT/out/report/hard_cases.log" 2>&1 ||
            rc=$?
        tail -n 1 "$ROOT/out/report/hard_cases.log"
        [ "$rc" -eq 0 ] || log "hard cases exited $rc: see out/report/hard_cases.log"
        py "$ROOT/scripts/report.py" --bin "$BUILD/bin" --out "$ROOT/out" "$@"
    }
    report_all "$@" ;;
report)
    py "$ROOT/scripts/report.py" --bin "$BUILD/bin" --out "$ROOT/out" "$@" ;;
test)
    install_missing $BUILD_PKGS $LIB_PKGS $REPORT_PKGS $TEST_PKGS
    build "$BUILD"
    ctest --test-dir "$BUILD" --output-on-failure -j "$JOBS" "$@" ;;
test-fast)
    # The fast tier (label "fast"): unit tests and one smoke run of each sample per backend.
    install_missing $BUILD_PKGS $LIB_PKGS $REPORT_PKGS $TEST_PKGS
    build "$BUILD"
    ctest --test-dir "$BUILD" --output-on-failure -j "$JOBS" -L fast "$@" ;;
sanitize)
    install_missing $BUILD_PKGS $LIB_PKGS $REPORT_PKGS
    build "$ROOT/build-asan" -DAA_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
    ASAN_OPTIONS=detect_leaks=0 ctest --test-dir "$ROOT/build-asan" --output-on-failure \
        -j "$JOBS" -LE slow "$@" ;;
fuzz)
    install_missing $BUILD_PKGS $LIB_PKGS $FUZZ_PKGS
    # Only the fuzz target: clang 14 with libstdc++ 12 lacks std::source_location (GL layer).
    cmake -S "$ROOT" -B "$ROOT/build-fuzz" -DAA_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ \
        -DCMAKE_BUILD_TYPE=Release >/dev/null
    cmake --build "$ROOT/build-fuzz" -j "$JOBS" --target fuzz_scene
    mkdir -p "$ROOT/build-fuzz/corpus"
    "$ROOT/build-fuzz/bin/fuzz_scene" -max_total_time="${1:-600}" -timeout=10 \
        "$ROOT/build-fuzz/corpus" "$ROOT/tests/fuzz_corpus" ;;
goldens)
    install_missing $BUILD_PKGS $LIB_PKGS $REPORT_PKGS
    build "$BUILD"
    # The stored images are aa_regress's baselines of scenes/ (reference_images/README.md):
    # the tests that have none on this renderer get theirs ("$@": more flags, e.g. --filter).
    "$BUILD/bin/aa_regress" "$ROOT/scenes" --baselines "$ROOT/reference_images/baselines" \
        --out "$BUILD/regress-goldens" --update missing "$@" ;;
figures)
    install_missing $BUILD_PKGS $LIB_PKGS $REPORT_PKGS $FIGURES_PKGS
    build "$BUILD"
    py "$ROOT/scripts/figures.py" --bin "$BUILD/bin" "$@" ;;
fresh-check)
    exec bash "$ROOT/scripts/fresh_check.sh" "$@" ;;
*)
    log "unknown verb '$verb' (expected main, test, build, report, sanitize, fuzz, goldens, figures, deps, fresh-check)"
    exit 2 ;;
esac
