#!/bin/sh
# Installs the Debian packages kuupvo builds and tests with. With --if-missing it only acts when one is absent,
# so `make test` can call it every time a fresh build tree is configured. With --system-test it installs what
# `make system-test` needs instead (qemu, mmdebstrap, mke2fs, the headers of the mirror's current kernel, against
# which the VM image's v4l2loopback is built), which the other targets never ask for; with --fuzz what `make fuzz`
# needs (clang and its libFuzzer).
# With --browser-test it installs Chromium, which only the dashboard's browser test uses.
# With --cross, what `make cross-arm64` and `make cross-test` need: the arm64 cross toolchain, the user-mode
# emulator, mmdebstrap.
# Works as root, uses sudo otherwise.
set -eu
if [ "${1:-}" = "--package" ]; then
    # make deb and make package-test: Debian's packaging tools, and mmdebstrap for the package test's chroot.
    PACKAGES="dpkg-dev debhelper help2man lintian mmdebstrap"
    shift
    set -- --if-missing
elif [ "${1:-}" = "--system-test" ]; then
    PACKAGES="qemu-system-x86 mmdebstrap e2fsprogs linux-headers-amd64"
    shift
    set -- --if-missing
elif [ "${1:-}" = "--browser-test" ]; then
    # Debian's Chromium, for the dashboard's test in a real browser (test/tools/dashboard/); it is skipped without.
    PACKAGES="chromium"
elif [ "${1:-}" = "--cross" ]; then
    PACKAGES="crossbuild-essential-arm64 qemu-user-static mmdebstrap"
elif [ "${1:-}" = "--fuzz" ]; then
    # make fuzz: libFuzzer comes with clang's runtime libraries.
    PACKAGES="clang-14 libclang-rt-14-dev"
    shift
    set -- --if-missing
else
PACKAGES="g++ make pkg-config libopencv-dev libopencv-contrib-dev libeigen3-dev nlohmann-json3-dev doctest-dev \
liblcm-dev liblcm-bin liblcm-java libjchart2d-java libglib2.0-dev libcamera-dev libv4l-dev libsystemd-dev \
python3 python3-matplotlib python3-numpy iproute2 libcpp-httplib-dev"
# libopencv-contrib-dev: the ArUco headers (ChArUco boards) of OpenCV 4.5 and 4.6.
fi
# lcm-spy's types are compiled to a jar: any JDK will do, Debian's default one when none is there.
case "$PACKAGES" in
    *liblcm-java*) command -v javac >/dev/null 2>&1 || PACKAGES="$PACKAGES default-jdk-headless" ;;
esac

missing=""
for p in $PACKAGES; do
    status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
    case "$status" in
        *" installed") ;;
        *) missing="$missing $p" ;;
    esac
done

if [ -z "$missing" ]; then
    [ "${1:-}" = "--if-missing" ] || echo "deps: all packages present"
    exit 0
fi

echo "deps: installing:$missing"
if [ "$(id -u)" -eq 0 ]; then SUDO=""; else SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q || { echo "deps: apt-get update failed" >&2; exit 1; }
# shellcheck disable=SC2086
$SUDO apt-get install -y -q --no-install-recommends $missing || { echo "deps: could not install:$missing" >&2; exit 1; }
