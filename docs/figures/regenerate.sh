#!/usr/bin/env sh
# Regenerates every figure the README and docs/ show. tests/figures.rs runs each
# `fishturn` command below into a scratch directory and checks that the committed
# files are what it produces, byte for byte.
set -eu
cd "$(dirname "$0")/../.."
fishturn() { cargo run --release --quiet -- "$@" > /dev/null; }
fishturn paper --out docs/paper --plot docs/figures/fin-observations.svg
fishturn paper --free-fin --out docs/paper  # exhaustive tier: the free-swimming fin's study (minutes)
fishturn simulate --mass 0.3 --inertia 1e-3 --initial root=0 --duration 120 --plot docs/figures/simulate.svg
fishturn sweep --preset tan2010-exp --vary theta_b=0deg:40deg:0.25deg --plot docs/figures/sweep-tan2010-exp.svg
fishturn follow --preset tan2010-exp --mass 0.3 --inertia 1e-3 --heading 90 --duration 30 --plot docs/figures/follow-heading.svg
fishturn follow --preset tan2010-exp --mass 0.3 --inertia 1e-3 --heading 90 --duration 30 --no-feedforward --plot docs/figures/follow-heading-feedback-only.svg
fishturn follow --preset tan2010-exp --mass 0.3 --inertia 1e-3 --circle 0.5 --duration 300 --sideslip S_lat=0.004,C_lat=1.2 --plot docs/figures/follow-circle-sideslip.svg
fishturn follow --preset tan2010-exp --mass 0.3 --inertia 1e-3 --waypoints docs/examples/square.csv --plot docs/figures/follow-square.svg
# the calibration the band figure uses: fit --json of four turns (tests/cli.rs checks it is current)
cargo run --release --quiet -- fit --preset tan2010-exp --data docs/calibration/few-turns.csv --free Cd,gamma --json > docs/calibration/few-turns-fit.json
fishturn sweep --preset tan2010-exp --uncertainty docs/calibration/few-turns-fit.json --vary theta_b=5deg:40deg:0.25deg --plot docs/figures/sweep-bands.svg
# docs/figures/sensitivity-T1.svg and docs/campaigns/sensitivity-T1.json come from the Python
# package (fishturn[campaign] and matplotlib installed): python3 docs/figures/sensitivity.py
# (python/tests checks the JSON's indices are current; the SVG's bytes depend on matplotlib)
