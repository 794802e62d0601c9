#!/usr/bin/env bash
# Installs what dkff_localization needs on Debian 12, idempotently: the Debian packages listed in
# tools/debian-packages.txt (only the missing ones) and the lanelet2 wheel into .build/pydeps.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"
sudo_cmd=""
if [ "$(id -u)" -ne 0 ]; then sudo_cmd="sudo"; fi

mapfile -t pkgs < <(grep -vE '^\s*(#|$)' "$here/debian-packages.txt")
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# lanelet2 from PyPI (no Debian package); on the rospy nodes' path through the package's catkin env hook.
pydeps="$root/.build/pydeps"
lanelet2_version="$(cat "$here/lanelet2-version.txt")"
if ! PYTHONPATH="$pydeps" /usr/bin/python3 -c "import lanelet2" 2>/dev/null; then
  echo "setup: installing lanelet2==$lanelet2_version into $pydeps"
  /usr/bin/python3 -m pip install -q --disable-pip-version-check --root-user-action=ignore \
    --target "$pydeps" "lanelet2==$lanelet2_version"
fi
