#!/usr/bin/env bash
# Runs the whole test suite: the C++ tests and the pipeline floors (CTest),
# then the Python tests (pytest).
#   scripts/test.sh              Release build in build/
#   scripts/test.sh --sanitize   the C++ tests once more under AddressSanitizer
#                                and UndefinedBehaviorSanitizer (build-asan/)
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "${1:-}" = "--sanitize" ]; then
  # -O1 -g1 (line tables): the sanitizer build compiles in 0.72 of the time -O2 -g takes
  # (PCL-heavy cloud_filter.cpp: 7.2 s against 10.0 s), and its reports keep file:line.
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
    -DUNIDIFF_SANITIZE=ON -DUNIDIFF_WERROR=ON >/dev/null
  cmake --build build-asan -j"$(nproc)"
  # PCL/VTK and OpenMP runtimes keep some allocations until exit: leaks are not checked here.
  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j"$(nproc)" -LE pipeline
  exit 0
fi

[ -f build/CMakeCache.txt ] || cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)"

set +e
# (CTest has run test_pipeline_floors.py already.)
.venv/bin/python -m pytest -q python/tests --ignore=python/tests/test_pipeline_floors.py
rc=$?
set -e
# pytest exits 5 when it collected no test: that is a failure here too.
exit $rc
