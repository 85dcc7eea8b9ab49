#!/usr/bin/env bash
# Sets up what is missing, builds Anima, bakes the default content and runs the main job.
set -euo pipefail
source "$(dirname "$0")/scripts/setup.sh"
anima_install_missing
anima_build
"$ANIMA_BUILD/bin/anima-bake" build "$ANIMA_ROOT/content" -o "$ANIMA_BUILD/packs"
"$ANIMA_BUILD/bin/anima-embed" "$ANIMA_BUILD/packs/humanoid.anpk" "$@"
