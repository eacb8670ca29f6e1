#!/bin/sh
# Build venv_interfaces/control_msgs into the venv prefix: usage  venv_interfaces/build.sh VENV
#
# Run by `make` (the venv stamp) once, and again only when the interface files change. Plain
# CMake, not colcon: one package, installed straight into the venv's prefix (lib/, share/,
# site-packages/), where the ROS wheels already live, so rclpy finds it with no setup script.
set -eu
venv=$(cd "$1" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
py="$venv/bin/python"

# The distribution's compilers and CMake, installed if missing (a fresh machine).
missing=""
for tool in cmake gcc g++; do command -v "$tool" >/dev/null || missing="$missing $tool"; done
if ! "$py" -c 'import os, sysconfig, sys; sys.exit(not os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h")))'; then
    missing="$missing python3.11-dev"
fi
if [ -n "$missing" ]; then
    echo "installing from the distribution:$missing"
    if [ "$(id -u)" != 0 ]; then
        echo "error: need$missing (run: sudo apt-get install$missing)" >&2
        exit 1
    fi
    apt-get update -qq && apt-get install -y -qq $missing >/dev/null
fi

"$py" -m pip install --quiet -r "$here/../requirements-interfaces.txt"

build="$venv/build/control_msgs"
rm -rf "$build" && mkdir -p "$build"
# The generators run the venv's Python (rosidl's CMake looks for python3 on PATH too).
PATH="$venv/bin:$PATH" cmake -S "$here/control_msgs" -B "$build" \
    -DCMAKE_INSTALL_PREFIX="$venv" -DCMAKE_PREFIX_PATH="$venv" \
    -DPython3_EXECUTABLE="$py" -DBUILD_TESTING=OFF -DCMAKE_BUILD_TYPE=Release >"$build.log" 2>&1 \
    || { tail -40 "$build.log" >&2; exit 1; }
PATH="$venv/bin:$PATH" cmake --build "$build" -j 2 >>"$build.log" 2>&1 || { tail -40 "$build.log" >&2; exit 1; }
cmake --install "$build" >>"$build.log" 2>&1 || { tail -40 "$build.log" >&2; exit 1; }
echo "control_msgs (GripperCommand) built into $venv"
