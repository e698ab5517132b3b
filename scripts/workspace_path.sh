#!/usr/bin/env bash
# Prints the catkin workspace of this checkout: $AGILE_CELL_WS if set, else a folder under
# ~/.cache named after the checkout's path. It lies outside the source tree on purpose: a
# workspace inside it would link back to its parent and loop rosrun's search of the package.
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ -n "${AGILE_CELL_WS:-}" ]; then
  echo "$AGILE_CELL_WS"
else
  echo "${XDG_CACHE_HOME:-$HOME/.cache}/agile_cell/ws-$(printf '%s' "$root" | sha1sum | cut -c1-10)"
fi
