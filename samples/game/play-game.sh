#!/usr/bin/env bash
# Starts anima-game: in a window when a display exists, otherwise a short headless demo that
# writes a screenshot and prints its path. Usage: samples/game/play-game.sh [BUILD_DIR] [ARGS...]
# (play.sh calls this after building; extra ARGS go to anima-game).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="${1:-$here/../../build}"
[ $# -gt 0 ] && shift
game="$build/bin/anima-game"
if [ ! -x "$game" ]; then
  echo "play-game: $game is missing; build the anima-game target first" >&2
  exit 1
fi
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  export XDG_RUNTIME_DIR="${TMPDIR:-/tmp}/anima-runtime-$(id -u)"
  mkdir -p "$XDG_RUNTIME_DIR" && chmod 700 "$XDG_RUNTIME_DIR"
fi
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then
  exec "$game" --crowd 12 "$@"
fi
shot="$build/anima-game-demo.png"
echo "play-game: no display; running a short headless demo (8 s of game time)"
"$game" --headless --frames 480 --crowd 12 --input "$here/scripts/demo.txt" --screenshot "$shot" "$@" >/dev/null
echo "screenshot: $shot"
