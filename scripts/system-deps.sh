#!/usr/bin/env bash
# System packages: a C compiler and the Python headers (the scanner's C module; without them
# the install goes on and the scanner uses numpy), urdfdom's check_urdf, PCL's point-cloud
# tools, CloudCompare (its command line reads the exported PLY) and libusb (open3d links it;
# the pip package libusb-package is the fallback). Installed with apt-get when missing and
# running as root (without recommended extras); otherwise a note says what to install.
set -u
need=()
command -v cc >/dev/null 2>&1 || command -v gcc >/dev/null 2>&1 || need+=(gcc libc6-dev)
"${PYTHON:-python3}" -c 'import os, sysconfig, sys; sys.exit(not os.path.exists(
    os.path.join(sysconfig.get_paths()["include"], "Python.h")))' 2>/dev/null \
  || need+=(python3-dev)
command -v check_urdf >/dev/null 2>&1 || need+=(liburdfdom-tools)
command -v pcl_pcd2ply >/dev/null 2>&1 || need+=(pcl-tools)
command -v CloudCompare >/dev/null 2>&1 || need+=(cloudcompare)
ldconfig -p 2>/dev/null | grep -q 'libusb-1.0.so.0' || need+=(libusb-1.0-0)
[ ${#need[@]} -eq 0 ] && exit 0
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "installing system packages: ${need[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq >/dev/null \
    && apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null \
    || echo "warning: could not install ${need[*]}; the tests that use them will be skipped"
else
  echo "note: install ${need[*]} (e.g. sudo apt-get install ${need[*]}) for the scanner's C"
  echo "      module and the URDF and point-cloud interoperability checks"
fi
exit 0
