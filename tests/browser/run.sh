#!/usr/bin/env bash
# The HTML pages in a real browser (`make test-browser`; `.ci/run` runs it when
# SWIMOPT_BROWSER_TEST=1):
#   1. installs Debian's headless-capable Chromium (package `chromium`) when it is missing
#      (needs root and the package registry),
#   2. runs the ignored test `pages_render_in_a_real_browser` (tests/all/results/browser.rs): the quick
#      profile in a temporary project, its figures/quick/index.html, and the diff page of a
#      seeds-only change (every figure redrawn), each loaded in Chromium over the DevTools
#      protocol (--remote-debugging-pipe, no network); it fails on any console error, failed
#      load, broken or blank image, and saves screenshots of the top of each page and of every
#      figure.
# SWIMOPT_BROWSER_SHOTS: where the screenshots go [default: target/browser-screenshots].
# SWIMOPT_BROWSER_PAGES: check these pages (paths separated by `:`) instead of generating them.
set -euo pipefail

repo="$(cd "$(dirname "$0")/../.." && pwd)"
say() { echo "test-browser: $*" >&2; }
die() { say "FAILED: $*"; exit 1; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

t0=$(now)
if ! command -v chromium >/dev/null; then
    [ "$(id -u)" = 0 ] || die "chromium is not installed and installing it needs root"
    say "installing chromium"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y --no-install-recommends chromium >/dev/null ||
        { apt-get update >/dev/null && apt-get install -y --no-install-recommends chromium >/dev/null; } ||
        die "apt-get install chromium failed"
fi
SWIMOPT_CHROMIUM="$(command -v chromium)"
export SWIMOPT_CHROMIUM
say "browser ready in $(since "$t0") s ($("$SWIMOPT_CHROMIUM" --version 2>/dev/null | head -1))"

export SWIMOPT_BROWSER_SHOTS="${SWIMOPT_BROWSER_SHOTS:-${CARGO_TARGET_DIR:-$repo/target}/browser-screenshots}"
t1=$(now)
cd "$repo"
cargo test --release --locked pages_render_in_a_real_browser -- --ignored --nocapture ||
    die "the pages did not render cleanly (see above; Chromium's log: $SWIMOPT_BROWSER_SHOTS/chromium.log)"
say "ok in $(since "$t0") s (test $(since "$t1") s); screenshots in $SWIMOPT_BROWSER_SHOTS"
