#!/usr/bin/env bash
# Build the ROS 2 interface package rotor_rig_msgs (msg/) with the pip-installed
# Jazzy toolchain of the venv made by setup-ros-venv.sh, and install it INTO the
# venv, so that `import rotor_rig_msgs.msg` works in the venv's python.
#
# Idempotent: re-running rebuilds only when a .msg / CMakeLists.txt / package.xml
# changed (ninja decides); pass --clean to wipe the build dir first.
#
# Environment:
#   ROTOR_RIG_VENV        venv to use and install into (default: $REPO/.venv)
#   ROTOR_RIG_MSGS_BUILD  cmake build dir (default: $VENV/.build/rotor_rig_msgs, so that
#                         each venv has its own build and git never sees it)
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${ROTOR_RIG_VENV:-$REPO/.venv}"
BUILD="${ROTOR_RIG_MSGS_BUILD:-$VENV/.build/rotor_rig_msgs}"
SRC="$REPO/msg"
PY="$VENV/bin/python"

if [[ "${1:-}" == "--clean" ]]; then
  rm -rf "$BUILD"
fi

if [[ ! -x "$PY" ]]; then
  echo "build-msgs: no venv at $VENV; run launch-scripts/setup-ros-venv.sh first" >&2
  exit 1
fi

# The ROS wheels' bootstrapper (a .pth file) re-execs every venv python once
# with LD_LIBRARY_PATH set; that is harmless here but makes PATH order matter:
# put the venv's bin (pip cmake / ninja wheels) first.
export PATH="$VENV/bin:$PATH"

# Trap 1: ament / CMake must search the venv prefix, which is laid out like
# /opt/ros/jazzy (share/<pkg>/cmake, lib/, include/).
export AMENT_PREFIX_PATH="$VENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
export CMAKE_PREFIX_PATH="$VENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"

# Trap 2: the wheels' export_<pkg>__rosidl_generator_pyExport.cmake files carry
# the wheel builder's include paths (/opt/python/cp311-cp311/include/python3.11
# and its numpy). Repoint them at this venv's Python and numpy headers.
PY_INCLUDE="$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')"
NP_INCLUDE="$("$PY" -c 'import numpy; print(numpy.get_include())')"
if [[ ! -f "$PY_INCLUDE/Python.h" ]]; then
  echo "build-msgs: Python.h not found in $PY_INCLUDE (install the python3.11 dev headers)" >&2
  exit 1
fi
"$PY" - "$VENV" "$PY_INCLUDE" "$NP_INCLUDE" <<'PYEOF'
import glob, os, re, sys
venv, py_inc, np_inc = sys.argv[1:4]
pat = re.compile(r'(INTERFACE_INCLUDE_DIRECTORIES\s+")([^"]*)(")')
fixed = 0
for f in glob.glob(os.path.join(venv, "share", "*", "cmake", "*rosidl_generator_pyExport.cmake")):
    text = open(f).read()
    def repl(m):
        dirs = m.group(2).split(";")
        out = []
        for d in dirs:
            if re.search(r"include/python3\.\d+$", d):
                d = py_inc
            elif re.search(r"numpy/(_core/|core/)?include$", d):
                d = np_inc
            out.append(d)
        return m.group(1) + ";".join(out) + m.group(3)
    new = pat.sub(repl, text)
    if new != text:
        open(f, "w").write(new)
        fixed += 1
print(f"build-msgs: repointed python include dirs in {fixed} rosidl_generator_py export file(s)")
PYEOF

# A C/C++ compiler is needed for the C/C++ typesupport and the python extension.
if ! command -v c++ >/dev/null 2>&1 || ! command -v cc >/dev/null 2>&1; then
  echo "build-msgs: no C/C++ compiler; install one (apt-get install -y g++)" >&2
  exit 1
fi

# A build dir configured for another venv or source dir (e.g. a moved clone) is stale.
if [[ -f "$BUILD/CMakeCache.txt" ]] && ! { grep -qx "CMAKE_INSTALL_PREFIX:PATH=$VENV" "$BUILD/CMakeCache.txt" \
     && grep -qx "CMAKE_HOME_DIRECTORY:INTERNAL=$SRC" "$BUILD/CMakeCache.txt"; }; then
  echo "build-msgs: $BUILD was configured elsewhere; starting it afresh"
  rm -rf "$BUILD"
fi
mkdir -p "$BUILD"
if [[ ! -f "$BUILD/build.ninja" ]]; then
  cmake -S "$SRC" -B "$BUILD" -G Ninja \
    -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_INSTALL_PREFIX="$VENV" \
    -DCMAKE_PREFIX_PATH="$VENV" \
    -DPython3_EXECUTABLE="$PY" \
    -DPython3_FIND_VIRTUALENV=ONLY \
    -DPYTHON_EXECUTABLE="$PY" \
    -DBUILD_TESTING=OFF
fi
cmake --build "$BUILD" -j "${ROTOR_RIG_MSGS_JOBS:-2}"
cmake --install "$BUILD" >/dev/null

# Smoke check: the generated Python module imports and the type support loads.
"$PY" - <<'PYEOF'
from rotor_rig_msgs.msg import SampleBlock, SpeedCommand, SfdEnable, DefectCommand, RigState
from rclpy.serialization import serialize_message, deserialize_message
m = SampleBlock(sample_rate_hz=1.0, channel_names=["x"], unit="m", samples_per_channel=2, data=[1.0, 2.0])
assert deserialize_message(serialize_message(m), SampleBlock).data.tolist() == [1.0, 2.0]
print("build-msgs: rotor_rig_msgs OK:", ", ".join(t.__name__ for t in (SampleBlock, SpeedCommand, SfdEnable, DefectCommand, RigState)))
PYEOF
