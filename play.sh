#!/usr/bin/env bash
# Sets up what is missing, builds Anima, bakes the default content and starts the sample game:
# in a window when a display exists, otherwise a short headless demo that writes a screenshot and
# prints its path (samples/game/play-game.sh). Extra arguments go to anima-game, e.g.
# `./play.sh --crowd 30` or `./play.sh --frames 600`. When the game could not be built (its
# Vulkan/GLFW/ImGui packages are missing) it falls back to anima-embed, the text demo of the
# runtime, with the same arguments.
set -euo pipefail
source "$(dirname "$0")/scripts/setup.sh"
anima_install_missing
# The build bakes content/ into build/packs (the anima_content target, one Ninja edge per step).
anima_build
# The game target exists only when CMake found its packages; a binary left from an older
# configuration does not count.
if grep -q '^build bin/anima-game:' "$ANIMA_BUILD/build.ninja" 2>/dev/null &&
   [ -x "$ANIMA_BUILD/bin/anima-game" ]; then
  exec "$ANIMA_ROOT/samples/game/play-game.sh" "$ANIMA_BUILD" "$@"
fi
echo "play: anima-game was not built (see the CMake warning); running anima-embed instead" >&2
exec "$ANIMA_BUILD/bin/anima-embed" "$ANIMA_BUILD/packs/humanoid.anpk" "$@"
