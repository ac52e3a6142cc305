# The nightly regression job: build, run the default suite, compare with the committed
# baseline, keep the report, the results and the dashboard JSON as artifacts. The commands
# are the `nightly` recipe of the justfile, one step each (a test checks that they agree).
# It fails on accuracy regressions and failed runs; timing regressions (judged in units of the
# run's own calibration when the machine is not the baseline's) are printed as warnings.
name: nightly

on:
  schedule:
    - cron: "17 3 * * *"
  workflow_dispatch: {}

permissions:
  contents: read

jobs:
  suite:
    runs-on: ubuntu-latest
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4
      - name: build
        run: cargo build --release -p artrack
      - name: run the default suite
        run: cargo run --release -p artrack -- run --out results/latest --quiet
      - name: compare with the baseline
        run: cargo run --release -p artrack -- compare results/baseline.json results/latest/results.json --tolerances results/tolerances.toml --dashboard results/latest/dashboard.json --timing warn
      - name: keep the report, results and dashboard
        if: always()
        uses: actions/upload-artifact@v4
        with:
          name: nightly-results
          path: |
            results/latest/report.html
            results/latest/report.md
            results/latest/results.json
            results/latest/dashboard.json
            results/latest/dashboard-smaller.json
            results/latest/dashboard-bigger.json
