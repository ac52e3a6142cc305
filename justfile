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

# Nightly: what .github/workflows/nightly.yml runs, step by step (a test keeps them equal):
# build, run the suite, compare with the committed baseline (fails on accuracy regressions and
# failed runs; timing regressions are warnings), write the dashboard JSON
nightly:
    cargo build --release -p artrack
    cargo run --release -p artrack -- run --out results/latest --quiet
    cargo run --release -p artrack -- compare results/baseline.json results/latest/results.json --tolerances results/tolerances.toml --dashboard results/latest/dashboard.json --timing warn

# Rewrite results/baseline.json from results/latest and print which metrics moved (commit it
# in a reviewed pull request)
baseline-update:
    cargo run --release -p artrack -- baseline update --results results/latest/results.json --baseline results/baseline.json --tolerances results/tolerances.toml

# Run shard I of N (e.g. `just shard 0 4`) into results/shard-I; join them with `just merge N`
shard I N:
    cargo run --release -p artrack -- run --shard {{I}}/{{N}} --out results/shard-{{I}} --quiet

merge N:
    cargo run --release -p artrack -- merge $(seq -f 'results/shard-%g' 0 $(({{N}} - 1))) --out results/latest
