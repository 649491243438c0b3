#!/usr/bin/env bash
# Build the site and screenshot three of its pages in headless Chromium (Debian's chromium
# package), into docs/screenshots/: the index, a user-guide page, the API reference and the
# executed notebook.
set -euo pipefail
cd "$(dirname "$0")/../.."
sphinx-build -W --keep-going -q -b html docs docs/_build/html
for page in index choosing-a-law api notebook-table3-fig8; do
    chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
        --disable-background-networking --disable-component-update --disable-sync \
        --user-data-dir="$(mktemp -d)" --hide-scrollbars --window-size=1280,900 \
        --screenshot="docs/screenshots/$page.png" "file://$PWD/docs/_build/html/$page.html" \
        >/dev/null 2>&1
done
