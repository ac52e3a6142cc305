# The default suite as a GitHub Actions matrix of 4 shards, merged and compared with the
# baseline (on demand). Each matrix job runs deploy/run-shard.sh with SHARD_INDEX; the merge
# job joins the shard directories with `artrack merge`.
name: sharded-suite

on:
  workflow_dispatch: {}

permissions:
  contents: read

jobs:
  shard:
    runs-on: ubuntu-latest
    strategy:
      fail-fast: false
      matrix:
        shard: [0, 1, 2, 3]
    env:
      SHARD_COUNT: 4
      SHARD_INDEX: ${{ matrix.shard }}
      ARTRACK: target/release/artrack
    steps:
      - uses: actions/checkout@v4
      - run: cargo build --release -p artrack
      - run: deploy/run-shard.sh
      - uses: actions/upload-artifact@v4
        with:
          name: shard-${{ matrix.shard }}
          path: results/shards/shard-${{ matrix.shard }}
  merge:
    needs: shard
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/download-artifact@v4
        with:
          pattern: shard-*
          path: results/shards
      - run: cargo build --release -p artrack
      - run: target/release/artrack merge results/shards/shard-* --out results/latest
      - run: target/release/artrack compare results/baseline.json results/latest/results.json --tolerances results/tolerances.toml --dashboard results/latest/dashboard.json --timing warn
      - if: always()
        uses: actions/upload-artifact@v4
        with:
          name: merged-results
          path: |
            results/latest/report.html
            results/latest/results.json
            results/latest/dashboard-smaller.json
            results/latest/dashboard-bigger.json
