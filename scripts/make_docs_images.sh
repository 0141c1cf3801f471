#!/usr/bin/env bash
# The pictures at the top of README.md, made from scenarios/seed-slam.json with the slamlab
# given: a frame from the middle of the run, the final comparison figure and the EKF's error
# plot, scaled to 640 px wide by ffmpeg.
# Usage: scripts/make_docs_images.sh [path/to/slamlab]
set -euo pipefail
cd "$(dirname "$0")/.."
exe=$(realpath "${1:-build/slamlab}")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$exe" run scenarios/seed-slam.json --out "$tmp/run" --progress never >/dev/null
frames=("$tmp"/run/frames/ekf/frame_*.png)
middle=${frames[$(( ${#frames[@]} / 2 ))]}
mkdir -p docs
scale() { ffmpeg -nostdin -loglevel error -y -i "$1" -vf scale=640:-2:flags=lanczos "$2"; }
scale "$middle" docs/frame.png
scale "$tmp/run/figures/comparison.png" docs/figure.png
scale "$tmp/run/figures/errors_ekf.png" docs/errors.png
ls -l docs/*.png
