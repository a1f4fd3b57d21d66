#!/usr/bin/env bash
# Sets up everything fras needs on Debian bookworm: the Debian packages for building,
# testing and benchmarking, and clingo's C/C++ headers matching the installed libclingo.
#
# Idempotent and quick when everything is there: packages are installed only if missing,
# and the headers are fetched only if build-deps/clingo/ lacks them or their version differs.
#
# Debian's `gringo` ships libclingo.so without headers; we take clingo.h/clingo.hh from the
# Debian source package of the very same version, using a private apt configuration with a
# deb-src entry (the system's sources are never edited). They land in build-deps/ (git-ignored).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
deps="${root}/build-deps"

packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libsuitesparse-dev libopenblas-dev libtbb-dev libgoogle-perftools-dev
  gringo
  libopenmpi-dev openmpi-bin
  gnuplot-nox clang-format clang-tidy dpkg-dev
  libpugixml-dev zlib1g-dev libcpp-httplib-dev
  python3 python3-dev pybind11-dev python3-numpy python3-pytest python3-matplotlib python3-mypy
  clang libclang-rt-14-dev
  chromium nodejs libjs-three
  jq curl
  # ROS 1 (Debian's ros_comm): roscpp and the message headers for the ros module, genmsg/gencpp to
  # generate crtk_msgs, roscore (roslaunch, rosmaster, rosout) and rostopic for its tests.
  libroscpp-dev libstd-msgs-dev libgeometry-msgs-dev libsensor-msgs-dev python3-genmsg python3-gencpp
  python3-roslaunch python3-rosmaster rosout python3-rostopic python3-genpy python3-geometry-msgs python3-sensor-msgs
)

sudo_cmd=()
if [[ "$(id -u)" != 0 ]]; then sudo_cmd=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

# CHOLMOD's supernodal factorisation is several times faster on OpenBLAS than on the
# reference BLAS; make sure the BLAS alternative points at OpenBLAS.
blas_alt="libblas.so.3-$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)"
if update-alternatives --query "$blas_alt" >/dev/null 2>&1; then
  if ! update-alternatives --query "$blas_alt" | grep -q '^Value: .*openblas'; then
    best=$(update-alternatives --list "$blas_alt" | grep openblas | head -n1 || true)
    if [[ -n "$best" ]]; then "${sudo_cmd[@]}" update-alternatives --set "$blas_alt" "$best" >/dev/null; fi
  fi
fi

# --- clingo headers --------------------------------------------------------------------
lib_version="$(dpkg-query -W -f='${Version}' gringo)"       # e.g. 5.4.1-3.1+b1
upstream="${lib_version%%-*}"                                   # e.g. 5.4.1
upstream="${upstream#*:}"
hdr="${deps}/clingo/clingo.h"

header_version() {
  awk '/#define CLINGO_VERSION_(MAJOR|MINOR|REVISION)/ {v[$2]=$3}
       END {printf "%s.%s.%s", v["CLINGO_VERSION_MAJOR"], v["CLINGO_VERSION_MINOR"], v["CLINGO_VERSION_REVISION"]}' "$1"
}

if [[ ! -f "$hdr" || ! -f "${deps}/clingo/clingo.hh" || "$(header_version "$hdr")" != "$upstream" ]]; then
  echo "setup: fetching clingo ${upstream} headers from Debian source package gringo=${lib_version%%+b*}"
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
  mkdir -p "$work/etc/sources.list.d" "$work/etc/preferences.d" "$work/state/lists/partial" \
           "$work/cache/archives/partial"
  # A private deb-src entry mirroring the system's configured Debian sources (URIs and suites of
  # the first deb822 stanza, or of the first "deb" line of sources.list). No host is assumed.
  uris="" suites=""
  if [[ -f /etc/apt/sources.list.d/debian.sources ]]; then
    uris=$(awk '/^URIs:/ {print $2; exit}' /etc/apt/sources.list.d/debian.sources)
    suites=$(awk '/^Suites:/ {$1=""; print; exit}' /etc/apt/sources.list.d/debian.sources)
  elif [[ -f /etc/apt/sources.list ]]; then
    read -r uris suites < <(awk '$1 == "deb" && $2 !~ /^\[/ {print $2, $3; exit}' /etc/apt/sources.list) || true
  fi
  if [[ -z "$uris" || -z "$suites" ]]; then
    echo "setup: error: no Debian package source configured (/etc/apt/sources.list.d/debian.sources or /etc/apt/sources.list): needed to fetch the gringo source package for clingo's headers" >&2
    exit 1
  fi
  cat >"$work/etc/sources.list.d/src.sources" <<SRC
Types: deb-src
URIs: ${uris}
Suites: ${suites}
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
  apt_opts=(-o "Dir::Etc::SourceList=/dev/null" -o "Dir::Etc::SourceParts=$work/etc/sources.list.d"
            -o "Dir::Etc::Preferences=/dev/null" -o "Dir::Etc::PreferencesParts=$work/etc/preferences.d"
            -o "Dir::State=$work/state" -o "Dir::State::status=/var/lib/dpkg/status"
            -o "Dir::Cache=$work/cache" -o "APT::Sandbox::User=root")
  apt-get "${apt_opts[@]}" update -qq
  src_version="${lib_version%+b*}"   # binNMU suffix (+bN) is not part of the source version
  (cd "$work" && apt-get "${apt_opts[@]}" source -qq --download-only "gringo=${src_version}" >/dev/null)
  dsc=$(ls "$work"/gringo_*.dsc)
  (cd "$work" && dpkg-source -x --no-check "$dsc" src >/dev/null)
  mkdir -p "${deps}/clingo"
  cp "$work/src/libclingo/clingo.h" "$work/src/libclingo/clingo.hh" "${deps}/clingo/"
  rm -rf "$work"
  trap - EXIT
fi

# --- the console's browser test -----------------------------------------------------------
# puppeteer-core (it downloads no browser; the test drives Debian's chromium) from npm into the
# git-ignored tests/browser/node_modules, at the version tests/browser/package.json pins.
browser="${root}/tests/browser"
want="$(sed -n 's/.*"puppeteer-core": *"\([^"]*\)".*/\1/p' "${browser}/package.json")"
# (no node_modules yet, as on a fresh clone: sed fails, which must not end the script under pipefail)
have="$(sed -n 's/^ *"version": *"\([^"]*\)".*/\1/p' "${browser}/node_modules/puppeteer-core/package.json" 2>/dev/null | head -n1 || true)"
if [[ "$have" != "$want" ]]; then
  echo "setup: installing puppeteer-core ${want} into tests/browser/node_modules (npm)"
  (cd "$browser" && npm install --no-package-lock --no-audit --no-fund --loglevel=error >/dev/null)
fi

got="$(header_version "$hdr")"
if [[ "$got" != "$upstream" ]]; then
  echo "setup: error: clingo header version ${got} in ${hdr} does not match libclingo ${upstream} (package gringo ${lib_version})" >&2
  exit 1
fi
echo "setup: ok (clingo ${got}, puppeteer-core ${want}, packages present)"
