#!/usr/bin/env bash
# Copies the shipped files of each format into fuzz/corpus/<target>/ as seed corpora.
set -euo pipefail
cd "$(dirname "$0")/.."
# (the oversized link-count files are left out: libFuzzer would mutate megabyte inputs)
seed() { mkdir -p "fuzz/corpus/$1"; shift; for f in "$@"; do [ -f "$f" ] && [[ "$f" != *too-many-links* ]] && cp "$f" "fuzz/corpus/$target/$(echo "$f" | tr / _)"; done; }
target=scenario; seed $target scenarios/*.toml tests/bad-inputs/scenario/*.toml
target=suite; seed $target scenarios/default-suite.toml tests/bad-inputs/suite/*.toml
target=urdf; seed $target robots/*.urdf tests/bad-inputs/urdf/*.urdf
target=dh; seed $target robots/*.dh.toml tests/bad-inputs/dh/*.dh.toml
target=estimates; seed $target tests/bad-inputs/estimates/*.json
target=results; seed $target tests/bad-inputs/results/*.json
target=tolerances; seed $target results/tolerances.toml tests/bad-inputs/tolerances/*.toml
target=png; seed $target tests/bad-inputs/png/*.png
# the mesh target reads its format from the first byte: 0 STL, 1 OBJ, 2 Collada
mkdir -p fuzz/corpus/mesh
for f in tests/bad-inputs/mesh/*.stl; do { printf '\x00'; cat "$f"; } > "fuzz/corpus/mesh/$(basename "$f")"; done
for f in tests/bad-inputs/mesh/*.obj; do { printf '\x01'; cat "$f"; } > "fuzz/corpus/mesh/$(basename "$f")"; done
for f in tests/bad-inputs/mesh/*.dae; do { printf '\x02'; cat "$f"; } > "fuzz/corpus/mesh/$(basename "$f")"; done
