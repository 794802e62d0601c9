#!/usr/bin/env bash
# The install space on its own: copies INSTALL_DIR (catkin_make install's install/) to a temporary folder and,
# in a clean environment (no devel space, cwd outside the repository, lanelet2 from PYDEPS_DIR on PYTHONPATH as
# a `pip install --user` would provide it), runs every installed executable's --help through rosrun, a short
# headless demo (demo.launch), evaluate on its bag and the installed rostest test/install/install_check.test.
# With `unshare` (root or user namespaces) the repository is also hidden under an empty tmpfs. INSTALL_DIR may
# also be a colcon install/ (the package in install/dkff_localization); MODE `help` runs the --help part only.
#   tools/check_install.sh INSTALL_DIR PYDEPS_DIR [full|help]
set -euo pipefail
install_dir="$(cd "$1" && pwd)"
pydeps="$(cd "$2" && pwd)"
mode="${3:-full}"
repo="$(cd "$(dirname "$0")/.." && pwd)"

if [ "${DKFF_INSTALL_CHECK_INNER:-}" != "1" ]; then
  tmp="$(mktemp -d /tmp/dkff_install_check.XXXXXX)"
  trap 'rm -rf "$tmp"' EXIT
  cp -a "$install_dir" "$tmp/install"
  cp -a "$pydeps" "$tmp/pydeps"
  cp "$0" "$tmp/check_install.sh"
  mkdir -p "$tmp/home"
  inner=(env -i HOME="$tmp/home" PATH=/usr/bin:/bin:/usr/sbin:/sbin LANG=C.UTF-8 DKFF_INSTALL_CHECK_INNER=1
         DKFF_REPO="$repo" bash "$tmp/check_install.sh" "$tmp/install" "$tmp/pydeps" "$mode")
  if unshare -m --propagation private true 2>/dev/null; then
    echo "check_install: the repository $repo is hidden (tmpfs)"
    unshare -m --propagation private bash -c 'mount -t tmpfs -o size=1m none "$1" && shift && exec "$@"' \
      _ "$repo" "${inner[@]}"
  else
    echo "check_install: unshare unavailable; the repository stays visible, nothing below may refer to it"
    "${inner[@]}"
  fi
  exit $?
fi

# --- inside the clean environment -----------------------------------------------------------------------------
cd "$(dirname "$install_dir")"
export PYTHONPATH="$pydeps" ROS_HOME="$PWD/ros_home"
set +u  # the ROS environment hooks read unset variables
# shellcheck disable=SC1091
if [ -f "$install_dir/setup.bash" ]; then
  source "$install_dir/setup.bash"
else  # colcon without colcon-bash: the POSIX setup.sh, told where it now is
  COLCON_CURRENT_PREFIX="$install_dir" . "$install_dir/setup.sh"
fi
set -u
for var in ROS_PACKAGE_PATH CMAKE_PREFIX_PATH PYTHONPATH LD_LIBRARY_PATH PATH; do
  value="${!var:-}"
  value="${value//$DKFF_REPO\/.build\/pydeps/}"  # the hook's DKFF_PYDEPS_DIR (empty under the tmpfs)
  case ":$value:" in
    *":$DKFF_REPO"/*|*":$DKFF_REPO:"*)
      echo "check_install: $var refers to the repository: ${!var}"; exit 1 ;;
  esac
done
prefix="$install_dir"
[ -d "$install_dir/dkff_localization/share" ] && prefix="$install_dir/dkff_localization"  # colcon (isolated)
pkg="$(rospack find dkff_localization)"
[ "$pkg" = "$prefix/share/dkff_localization" ] || { echo "check_install: rospack finds $pkg"; exit 1; }
echo "check_install: package at $pkg"

for exe in "$prefix"/lib/dkff_localization/*; do
  [ -f "$exe" ] && [ -x "$exe" ] || continue
  name="$(basename "$exe")"
  out="$(ROS_MASTER_URI=http://127.0.0.1:9 timeout 60 rosrun dkff_localization "$name" --help </dev/null 2>&1)" || {
    echo "check_install: rosrun dkff_localization $name --help failed:"; echo "$out"; exit 1; }
  case "$out" in
    *non-unique*) echo "check_install: $name is not unique:"; echo "$out"; exit 1 ;;
  esac
done
echo "check_install: every installed executable answers --help through rosrun"
/usr/bin/python3 -c "import lanelet2, dkff_localization.hd_map.lanelet2_loader" || {
  echo "check_install: lanelet2 or the package's Python modules do not import"; exit 1; }
[ "$mode" = "help" ] && { echo "check_install: OK (help)"; exit 0; }

timeout 300 rosrun dkff_localization run_demo --duration 20 --out "$PWD/demo" </dev/null
test -s demo/demo.bag
timeout 120 rosrun dkff_localization evaluate --bag demo/demo.bag --out "$PWD/evaluation" </dev/null
test -s evaluation/summary.json
echo "check_install: demo and evaluate ran from the install space"

timeout 300 rostest --text dkff_localization install_check.test </dev/null
echo "check_install: OK"
