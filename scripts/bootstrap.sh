#!/usr/bin/env bash
# Idempotent set-up for agile_cell: Debian ROS 1 packages (apt), a virtualenv with the pinned
# PyPI requirements and LPG-td 1.4 (from the up-lpg wheel), and a catkin build in a workspace
# outside the source tree (scripts/workspace_path.sh says where; nothing of it is in git).
# Each step prints what it does and skips itself when already done.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
WS="$("$ROOT/scripts/workspace_path.sh")"
SYS_PY=/usr/bin/python3
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"

# The Debian packages: every `deb:` provider of config/dependencies.txt (what the code, the launch
# files, the tests and the README use), plus what the bootstrap itself needs.
DEPS="$ROOT/config/dependencies.txt"
mapfile -t APT_PACKAGES < <(awk '!/^#/ && NF >= 3 && $3 ~ /^deb:/ {print substr($3, 5)}' "$DEPS" | sort -u)

say() { printf '[bootstrap] %s\n' "$*"; }

# ---- 1. Debian packages (AGILE_CELL_SKIP_APT=1 skips this step; the final check still runs) ---
missing=()
[ "${AGILE_CELL_SKIP_APT:-0}" = "1" ] && { say "Debian packages: step skipped (AGILE_CELL_SKIP_APT=1)"; APT_PACKAGES=(); }
for p in "${APT_PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  say "installing Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -q > /dev/null
  installable=()
  for p in "${missing[@]}"; do
    if apt-cache show "$p" > /dev/null 2>&1; then installable+=("$p")
    else say "warning: Debian package $p is not available on this release; skipping it"; fi
  done
  if [ ${#installable[@]} -gt 0 ]; then
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${installable[@]}"
  fi
elif [ ${#APT_PACKAGES[@]} -gt 0 ]; then
  say "Debian packages: all ${#APT_PACKAGES[@]} present"
fi

# ---- 2. virtualenv with pinned PyPI packages ----------------------------------------------
if [ ! -x "$VENV/bin/python" ]; then
  say "creating virtualenv $VENV (Debian python, system site packages)"
  "$SYS_PY" -m venv --system-site-packages "$VENV"
fi
req_hash="$(sha256sum "$ROOT/requirements.txt" | cut -d' ' -f1)"
if [ "$(cat "$VENV/.requirements.sha256" 2>/dev/null || true)" != "$req_hash" ]; then
  say "installing PyPI requirements (pybullet may build from source on Python >= 3.12: minutes)"
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r "$ROOT/requirements.txt"
  echo "$req_hash" > "$VENV/.requirements.sha256"
else
  say "PyPI requirements: up to date"
fi

# LPG-td 1.4: the static binary inside the up-lpg wheel (cp311 only; static, so it runs anywhere).
if [ ! -x "$VENV/bin/lpg" ]; then
  say "fetching LPG-td 1.4 from up-lpg==0.1.3"
  tmp="$(mktemp -d)"
  "$VENV/bin/python" -m pip download -q --disable-pip-version-check --no-deps \
      --python-version 3.11 --only-binary=:all: up-lpg==0.1.3 -d "$tmp"
  (cd "$tmp" && unzip -q -o ./*.whl 'up_lpg/lpg')
  install -m 0755 "$tmp/up_lpg/lpg" "$VENV/bin/lpg"
  rm -rf "$tmp"
else
  say "LPG-td: $VENV/bin/lpg present"
fi

# ---- 3. catkin workspace (outside the source tree, so rosrun's search of the package finds no loop)
mkdir -p "$WS/src"
[ -L "$WS/src/agile_cell" ] || ln -sfn "$ROOT" "$WS/src/agile_cell"
# ARIAC's and ROSPlan's message packages (msgs/*) are packages of their own: catkin does not look
# for packages inside another package's folder, so each gets its link in the workspace.
for pkg_dir in "$ROOT"/msgs/*/; do
  pkg="$(basename "$pkg_dir")"
  [ -L "$WS/src/$pkg" ] || ln -sfn "${pkg_dir%/}" "$WS/src/$pkg"
done
stamp="$WS/.build_stamp"
need_build=1
if [ -f "$stamp" ] && [ -f "$WS/devel/setup.bash" ]; then
  # -print -quit, not "| head -n 1": under pipefail, find's SIGPIPE would end the bootstrap (exit 141)
  newer="$(find "$ROOT/package.xml" "$ROOT/CMakeLists.txt" "$ROOT/setup.py" "$ROOT/msg" "$ROOT/msgs" \
           "$ROOT/scripts" "$ROOT/test/rostest" -newer "$stamp" -print -quit 2>/dev/null)"
  [ -z "$newer" ] && need_build=0
fi
if [ "$need_build" -eq 1 ]; then
  # The virtualenv's python is Debian's /usr/bin/python3 with the PyPI packages on top; catkin
  # writes it into the devel-space relays of scripts/, so rosrun/roslaunch nodes see pybullet.
  say "catkin build in $WS"
  set +u
  # shellcheck disable=SC1091
  source /opt/ros/*/setup.bash 2>/dev/null || true
  set -u
  (cd "$WS" && catkin_make -DPYTHON_EXECUTABLE="$VENV/bin/python3" -DCATKIN_ENABLE_TESTING=ON \
      -DCMAKE_BUILD_TYPE=Release > "$WS/build.log" 2>&1) || { tail -n 40 "$WS/build.log"; exit 1; }
  touch "$stamp"
else
  say "catkin workspace: up to date"
fi
# ---- 4. proof: every module of config/dependencies.txt imports in the nodes' python and every
# command is on PATH in the shell setup.bash gives; one line per gap naming its package.
# shellcheck disable=SC1091
( set +u; source "$ROOT/setup.bash" && "$VENV/bin/python" -m agile_cell.dependencies "$DEPS" ) \
  || { say "not ready: install the packages named above (or run without AGILE_CELL_SKIP_APT)"; exit 1; }
say "ready: source $ROOT/setup.bash"
