# Convenience recipes (`cargo install just`); every recipe is plain cargo underneath.

# Run the default suite and write results/latest/
run *ARGS:
    cargo run --release -p artrack -- run {{ARGS}}

# All tests (the command README.md and .ci/run use)
test:
    cargo test --workspace

# Criterion benchmarks (kinematics, renderer, trackers)
bench *ARGS:
    cargo bench -p artrack-benches {{ARGS}}

# What CI runs: formatting, lints, tests
ci:
    cargo fmt --all -- --check
    cargo clippy --workspace --all-targets -- -D warnings
    cargo test --workspace

# Nightly: run the suite, compare with the committed baseline, write dashboard JSON
nightly:
    cargo run --release -p artrack -- run --out results/latest
    cargo run --release -p artrack -- compare results/baseline.json results/latest/results.json --tolerances results/tolerances.toml --dashboard results/latest/dashboard.json
