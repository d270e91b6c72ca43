#!/usr/bin/env bash
# The prior-map loader's fuzzer alone; scripts/fuzz.sh runs every target.
exec "$(dirname "$0")/fuzz.sh" map_io
