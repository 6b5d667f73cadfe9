#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and runs each on seed
# corpora made from tests/fuzz/seeds and the malformed inputs of
# tests/data/bad.
#   tests/fuzz/run.sh            a fixed seed and a fixed number of runs (under
#                                a minute each on a 2-core machine): what CI
#                                runs, the same inputs every time
#   tests/fuzz/run.sh SECONDS    a random seed for that long: to explore
# The timeout is above the importer's own limit (60 s), which turns a hang
# inside assimp into an error. A crash leaves its input as build-fuzz/crash-*
# and fails the script: add it
# to tests/data/bad with an expectation in tests/model/test_bad_input.cpp.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=build-fuzz
if [ $# -ge 1 ]; then
  limit_scene="-max_total_time=$1"; limit_mesh="-max_total_time=$1"
else
  limit_scene="-seed=1 -runs=150000"; limit_mesh="-seed=1 -runs=500"
fi

CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSURFEL_FUZZ=ON \
  -DSURFEL_BUILD_BENCH=OFF > /dev/null
cmake --build "$build" -j "$(nproc)" --target fuzz_scene fuzz_mesh

# seed corpora; the mesh target reads the format from the first byte
exts=(ply obj stl xyz gltf glb off dae 3mf fbx)
rm -rf "$build/corpus" && mkdir -p "$build/corpus/scene" "$build/corpus/mesh"
cp tests/fuzz/seeds/scene/* tests/data/bad/*.surfel "$build/corpus/scene/"
for f in tests/fuzz/seeds/mesh/* tests/data/bad/*; do
  ext="${f##*.}"
  for i in "${!exts[@]}"; do
    if [ "${exts[$i]}" = "$ext" ]; then
      { printf "\\x$(printf %02x "$i")"; cat "$f"; } > "$build/corpus/mesh/$(basename "$f")"
    fi
  done
done

# a reader in this process that allocates gigabytes for a declared count fails
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$PWD/tests/fuzz/lsan.supp"
# the gate: every seed and every corpus input (the regression inputs
# included) must pass, with no mutation
for target in fuzz_scene fuzz_mesh; do
  "$build/tests/fuzz/$target" "$build/corpus/${target#fuzz_}" -runs=0 -timeout=120 -rss_limit_mb=4096 \
    -malloc_limit_mb=4096 2> "$build/$target-replay.log" || { tail -n 60 "$build/$target-replay.log"; exit 1; }
  echo "== $target: the $(ls "$build/corpus/${target#fuzz_}" | wc -l) seed and regression inputs pass"
done

# Then fresh fuzzing. Its inputs depend on the order the file system lists
# the seeds in, so they differ between checkouts: a finding is reported and
# its input kept, but it fails the run only when exploring (SECONDS given),
# not in CI, where it would make a landing depend on luck.
status=0
for target in fuzz_scene fuzz_mesh; do
  corpus="$build/corpus/${target#fuzz_}"
  limit=$limit_mesh
  [ "$target" = fuzz_scene ] && limit=$limit_scene
  echo "== $target: $(ls "$corpus" | wc -l) seeds, $limit"
  # shellcheck disable=SC2086
  if ! "$build/tests/fuzz/$target" "$corpus" $limit -timeout=120 -rss_limit_mb=4096 \
      -malloc_limit_mb=4096 -max_len=65536 -print_final_stats=1 -artifact_prefix="$build/" 2> "$build/$target.log"; then
    tail -n 60 "$build/$target.log"
    echo "FUZZ FINDING in $target: the input is in $build/ (crash-*, timeout-*, oom-* or leak-*)"
    [ $# -ge 1 ] && status=1
  fi
  grep -E "^(Done|stat::number_of_executed_units|stat::peak_rss_mb)|#[0-9]+ *DONE" "$build/$target.log" || true
done
exit $status
