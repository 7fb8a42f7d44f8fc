#!/usr/bin/env bash
# uav_fusion_nav — one-script setup on Debian 12 (bookworm).
#
# Installs the Debian packages, creates the trainer venv, creates a catkin workspace that links this
# package into its src/, configures catkin-tools with Debian's Python and runs `catkin build`.
# Idempotent: rerunning on a machine that has everything changes nothing and finishes quickly.
#
# Usage: bash catkin_ws_setup.sh [--no-build] [--skip-apt]
# Environment (all optional):
#   UFN_WS    catkin workspace location       (default: <repo>/.catkin_ws, ignored by git)
#   UFN_VENV  trainer virtual environment     (default: <repo>/.venv, ignored by git)
#   UFN_BUILD_TYPE  CMAKE_BUILD_TYPE          (default: Release)
#   UFN_JOBS  parallel build jobs             (default: nproc)
set -eo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
WS="${UFN_WS:-$REPO/.catkin_ws}"
VENV="${UFN_VENV:-$REPO/.venv}"
BUILD_TYPE="${UFN_BUILD_TYPE:-Release}"
JOBS="${UFN_JOBS:-$(nproc)}"
PY=/usr/bin/python3   # Debian's ROS and torch modules import only under Debian's own Python.
DO_BUILD=1
DO_APT=1
for arg in "$@"; do
  case "$arg" in
    --no-build) DO_BUILD=0 ;;
    --skip-apt) DO_APT=0 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "catkin_ws_setup.sh: unknown argument '$arg' (try --help)" >&2; exit 2 ;;
  esac
done

stage() { printf '\n==> [setup] %s\n' "$*"; }
die() { printf '\n!!! [setup] %s\n' "$*" >&2; exit 1; }
trap 'die "step failed at line $LINENO: $BASH_COMMAND"' ERR

# ---------------------------------------------------------------------------------------------------
stage "checking the platform"
[ -r /etc/os-release ] || die "cannot read /etc/os-release; this script supports Debian 12 only"
. /etc/os-release
if [ "${ID:-}" != debian ] || [ "${VERSION_ID:-}" != 12 ]; then
  die "this script supports Debian 12 (bookworm); found '${PRETTY_NAME:-unknown}'"
fi
if [ "$(id -u)" -eq 0 ]; then SUDO=""; elif command -v sudo >/dev/null; then SUDO="sudo"; else
  die "run as root or install sudo: installing Debian packages needs root"; fi

# One explicit list: every Debian package the project builds, runs or tests with.
APT_PACKAGES=(
  # build tools
  build-essential cmake git pkg-config clang-format
  # fuzzing (scripts/run_fuzz.sh): clang 14 and its sanitizer / libFuzzer runtimes
  clang libclang-rt-14-dev
  # catkin and ROS 1 (Debian's own packages; nothing under /opt/ros)
  catkin catkin-tools python3-catkin-pkg python3-osrf-pycommon
  libroscpp-dev libroslib-dev libnodeletlib-dev libnodeletlib-tools pluginlib-dev
  libtf2-ros-dev libtf2-eigen-dev libtf2-geometry-msgs-dev libtf2-sensor-msgs-dev
  libmessage-filters-dev librosbag-dev libdiagnostic-updater-dev libdiagnostic-msgs-dev
  libpcl-conversions-dev libpcl-ros-dev libcv-bridge-dev libimage-transport-dev
  libstd-msgs-dev libsensor-msgs-dev libgeometry-msgs-dev libnav-msgs-dev libstd-srvs-dev
  libros-rosgraph-msgs-dev
  ros-std-msgs ros-sensor-msgs ros-geometry-msgs ros-nav-msgs ros-std-srvs ros-rosgraph-msgs
  ros-diagnostic-msgs
  ros-message-generation ros-message-runtime python3-genmsg python3-gencpp python3-genpy
  librostest-dev python3-rostest python3-rosunit python3-roslaunch python3-rosmaster rosout
  python3-rospy python3-rosnode python3-rostopic python3-rospkg python3-roslib python3-rosbag
  python3-rosgraph python3-rosgraph-msgs python3-std-msgs python3-sensor-msgs
  python3-geometry-msgs python3-nav-msgs python3-diagnostic-msgs python3-tf2-ros rosbash
  rospack-tools
  # core libraries
  liboctomap-dev libode-dev libtorch-dev libopenblas0-pthread libeigen3-dev
  libyaml-cpp-dev nlohmann-json3-dev libgtest-dev pybind11-dev
  # Python side (trainer)
  python3-torch python3-pybind11 python3-venv python3-dev python3-numpy python3-yaml
  python3-pytest python3-tqdm python3-matplotlib python3-pandas
)

# Pinned pip packages for the venv. Debian's torch reports 1.13.0a0 (a pre-release to pip), so
# packages that require torch are installed with --no-deps and their other needs are listed here.
PIP_NO_DEPS=(
  "gymnasium==1.0.0" "cloudpickle==3.1.0" "farama-notifications==0.0.4"
  "stable-baselines3==2.4.1"
)
# These resolve their own dependencies (none of which is torch); numpy stays Debian's 1.24.
# ray: Ray core for uav-fusion-sweep (not ray[default], whose extras serve the dashboard UI and
# cluster launcher); it brings click, filelock, jsonschema, msgpack and a newer packaging, never
# torch or numpy.
PIP_WITH_DEPS=("tensorboard==2.18.0" "ruff==0.8.4" "numpy<2" "ray==2.60.0")

# ---------------------------------------------------------------------------------------------------
if [ "$DO_APT" = 1 ]; then
  stage "Debian packages (${#APT_PACKAGES[@]} named)"
  missing=()
  for p in "${APT_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  if [ "${#missing[@]}" -eq 0 ]; then
    echo "all installed"
  else
    echo "installing ${#missing[@]}: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    $SUDO apt-get update -q
    $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
  fi
fi

# ---------------------------------------------------------------------------------------------------
stage "trainer venv at $VENV (on $PY, with Debian's site packages)"
if [ ! -x "$VENV/bin/python" ]; then
  "$PY" -m venv --system-site-packages "$VENV"
fi
stamp="$VENV/.ufn-pip-stamp"
want="$(printf '%s\n' "${PIP_NO_DEPS[@]}" "${PIP_WITH_DEPS[@]}" | sha1sum | cut -c1-12)"
want="$want-$(sha1sum "$REPO/trainer/pyproject.toml" 2>/dev/null | cut -c1-12)"
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  pip=("$VENV/bin/python" -m pip install -q --disable-pip-version-check)
  "${pip[@]}" --no-deps "${PIP_NO_DEPS[@]}"
  "${pip[@]}" "${PIP_WITH_DEPS[@]}"
  if [ -f "$REPO/trainer/pyproject.toml" ]; then
    "${pip[@]}" --no-deps --no-build-isolation -e "$REPO/trainer"
  fi
  "$VENV/bin/python" -c "import torch, gymnasium, stable_baselines3, ray; print('torch', torch.__version__, '| gymnasium', gymnasium.__version__, '| sb3', stable_baselines3.__version__, '| ray', ray.__version__)"
  echo "$want" > "$stamp"
else
  echo "up to date"
fi

# ---------------------------------------------------------------------------------------------------
stage "catkin workspace at $WS"
mkdir -p "$WS/src"
link="$WS/src/uav_fusion_nav"
if [ -L "$link" ] && [ "$(readlink -f "$link")" = "$REPO" ]; then
  echo "src/uav_fusion_nav -> $REPO (already linked)"
else
  [ -e "$link" ] && [ ! -L "$link" ] && die "$link exists and is not a link to this repository"
  ln -sfn "$REPO" "$link"
  echo "linked src/uav_fusion_nav -> $REPO"
fi
if [ ! -d "$WS/.catkin_tools" ]; then
  (cd "$WS" && catkin init >/dev/null)
fi
want_args="-DCMAKE_BUILD_TYPE=$BUILD_TYPE -DPYTHON_EXECUTABLE=$PY -DPython3_EXECUTABLE=$PY -DCATKIN_ENABLE_TESTING=ON -DUFN_VENV_PYTHON=$VENV/bin/python"
if ! (cd "$WS" && catkin config 2>/dev/null | grep -qF -- "-DUFN_VENV_PYTHON=$VENV/bin/python"); then
  (cd "$WS" && catkin config --cmake-args $want_args >/dev/null)
  echo "configured: $want_args"
else
  echo "already configured"
fi

# ---------------------------------------------------------------------------------------------------
if [ "$DO_BUILD" = 1 ]; then
  stage "catkin build (jobs: $JOBS)"
  (cd "$WS" && catkin build --no-status --summarize -j "$JOBS" -p 1 uav_fusion_nav)
fi
stage "done. Source the workspace with:  source $WS/devel/setup.bash"
