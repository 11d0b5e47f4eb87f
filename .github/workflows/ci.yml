name: CI
on:
  push:
    branches: [main]
  pull_request:
jobs:
  check:
    runs-on: ubuntu-latest
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@1.95.0
        with:
          components: rustfmt, clippy
      - uses: Swatinem/rust-cache@v2
        with:
          # The root workspace, and the Zenoh transport's own workspace in
          # its own target directory (as .ci/run builds it).
          workspaces: |
            . -> target
            crates/coopnav-zenoh -> ../../target/zenoh
      - name: fmt, clippy, tests, Zenoh transport (same as .ci/run)
        run: .ci/run
      - name: main job (quick)
        run: cargo xtask reproduce-figures --quick --out figures-ci
