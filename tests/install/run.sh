#!/usr/bin/env bash
# Install test: `cmake --install` the build into a fresh prefix, configure and build a
# consumer with find_package(hinfdob CONFIG REQUIRED), design the example's DOB with it,
# and compare gamma with the CLI's (same library, same spec: identical to the last digit).
# usage: run.sh BUILD_DIR SOURCE_DIR [FLAGS]  (FLAGS: compile and link flags of the
# consumer, e.g. the sanitizers the libraries were built with)
set -euo pipefail
build=$1 src=$2 flags=${3:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
for f in include/hinfdob/synth/design.h include/hinfdob/lft/state_space.h include/hinfdob/lmi/sdp_solver.h \
         include/hinfdob/io/format/spec.h include/hinfdob/io/codegen/c_header.h lib/cmake/hinfdob/hinfdobConfig.cmake lib/cmake/hinfdob/hinfdobConfigVersion.cmake bin/hinfdob; do
  [ -e "$work/prefix/$f" ] || { echo "install test: $f not installed"; exit 1; }
done
cmake -S "$src/tests/install/consumer" -B "$work/consumer" -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" \
      > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/consumer" -j 2 > "$work/build.log" || { cat "$work/build.log"; exit 1; }
read -r gamma lb < <("$work/consumer/consumer" "$src/examples/tailsitter_xc.json")
cli=$("$work/prefix/bin/hinfdob" synth "$src/examples/tailsitter_xc.json" --out "$work/out" --json |
      python3 -c 'import json, sys; print(repr(json.load(sys.stdin)["gamma"]))')
python3 - "$gamma" "$lb" "$cli" <<'PY'
import sys
g, lb, cli = map(float, sys.argv[1:])
assert lb > 0 and lb <= g, (g, lb)
assert abs(g - cli) <= 1e-12 * cli, (g, cli)
print(f"installed package: gamma {g:.9f} (CLI {cli:.9f}), lower bound {lb:.9f}")
PY
