#!/usr/bin/env bash
# System packages, installed with apt-get when missing and running as root (without
# recommended extras); otherwise a note says what to install.
# - build: a C compiler and the headers of the Python that builds the project ($PYTHON,
#   default python3), for the C modules of the scanner and the route search (without them
#   the install goes on and both make the same steps in numpy and Python; a test then fails
#   for each, naming the module);
# - checks: urdfdom's check_urdf, PCL's point-cloud tools, CloudCompare (its command line
#   reads the exported PLY) and libusb (open3d links it; the pip package libusb-package is
#   the fallback); the tests that use them are skipped without them;
# - browser (optional): chromium, the headless browser the book's test screenshots a page with;
# - display (optional): xvfb, the virtual display the classroom demo's GUI test runs under.
# Each group is its own apt-get call, so a package one machine lacks does not keep the other.
set -u
py="${PYTHON:-python3}"
build=()
command -v cc >/dev/null 2>&1 || command -v gcc >/dev/null 2>&1 || build+=(gcc libc6-dev)
if ! "$py" -c 'import os, sysconfig, sys; sys.exit(not os.path.exists(
    os.path.join(sysconfig.get_paths()["include"], "Python.h")))' 2>/dev/null; then
  # the headers of this interpreter's version (python3-dev is the distribution default's)
  ver=$("$py" -c 'import sys; print("%d.%d" % sys.version_info[:2])' 2>/dev/null) || ver=
  [ -n "$ver" ] && build+=("python$ver-dev")
fi
checks=()
command -v check_urdf >/dev/null 2>&1 || checks+=(liburdfdom-tools)
command -v pcl_pcd2ply >/dev/null 2>&1 || checks+=(pcl-tools)
command -v CloudCompare >/dev/null 2>&1 || checks+=(cloudcompare)
ldconfig -p 2>/dev/null | grep -q 'libusb-1.0.so.0' || checks+=(libusb-1.0-0)
browser=()
command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1 \
  || browser+=(chromium)
display=()
command -v xvfb-run >/dev/null 2>&1 || display+=(xvfb)
[ ${#build[@]} -eq 0 ] && [ ${#checks[@]} -eq 0 ] && [ ${#browser[@]} -eq 0 ] \
  && [ ${#display[@]} -eq 0 ] && exit 0

install() {  # install GROUP-NAME "what it is for" PACKAGES...
  local group=$1 why=$2
  shift 2
  [ $# -eq 0 ] && return 0
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "installing system packages ($group): $*"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "$@" \
      >/dev/null || echo "warning: could not install $*; $why"
  else
    echo "note: install $* (e.g. sudo apt-get install $*); $why"
  fi
}

if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  apt-get update -qq >/dev/null || echo "warning: apt-get update failed"
fi
install build "without them the C modules of the scanner and the route search are not built" "${build[@]}"
install checks "without them the URDF and point-cloud interoperability tests are skipped" \
  "${checks[@]}"
install browser "without it the book's browser test is skipped" "${browser[@]}"
install display "without it the classroom demo's GUI test is skipped" "${display[@]}"
exit 0
