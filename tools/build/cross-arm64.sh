#!/usr/bin/env bash
# The rover's architecture on an x86-64 machine: kuupvo cross-compiled for aarch64 with Debian's cross toolchain
# (crossbuild-essential-arm64) against an arm64 sysroot of the same Debian 12 packages, and its tests run under
# user-mode emulation (qemu-aarch64-static -L SYSROOT; binfmt_misc is not needed).
#
#   cross-arm64.sh sysroot BUILD            the sysroot's path (unpacked once, cached under BUILD/cross/)
#   cross-arm64.sh build BUILD [TARGETS]    every binary and the test binary into BUILD/arm64 (make's -j from MAKEFLAGS)
#   cross-arm64.sh run BUILD PROGRAM ARGS   an arm64 program under emulation
#   cross-arm64.sh test BUILD [ARGS]        the arm64 test binary under emulation (doctest ARGS, default the cross
#                                           subset below); then that no self-checked kernel fell back to OpenCV,
#                                           and arm64's trajectories against x86-64's (BUILD/bin's)
#
# The sysroot is only unpacked (mmdebstrap --variant=extract): no maintainer script runs, so no arm64 program runs
# while it is made. liblcm-dev and libopencv-dev are not Multi-Arch: same, so they cannot be installed beside the
# machine's own; a sysroot keeps them apart. Its packages come from this machine's apt sources.
set -euo pipefail
cd "$(dirname "$0")/../.."
command=${1:?usage: cross-arm64.sh sysroot|build|run|test BUILD ...}
build=${2:?usage: cross-arm64.sh $command BUILD ...}
shift 2

fail() {
    echo "cross-arm64: $*" >&2
    exit 1
}

suite=bookworm
# What kuupvo builds against (tools/build/install-deps.sh's libraries), arm64's; libstdc++ and libc for the link;
# OpenBLAS, the BLAS behind OpenCV's LAPACK calls on a Debian machine with kuupvo's packages.
packages="libopencv-dev libopencv-contrib-dev libeigen3-dev nlohmann-json3-dev doctest-dev liblcm-dev liblcm-java
libglib2.0-dev libcamera-dev libv4l-dev libsystemd-dev libopenblas0-pthread libstdc++-12-dev libc6-dev"

# Unpacks the sysroot into $1. Only unpacked: links that maintainer scripts would make are made here.
make_sysroot() {
    local root=$1 sources=$2 link name
    # --mode=unshare works without root; as root, plain root mode needs no user namespaces.
    local mode=unshare
    [ "$(id -u)" -eq 0 ] && mode=root
    # shellcheck disable=SC2086
    mmdebstrap --mode=$mode --variant=extract --arch=arm64 --format=directory \
        --include="$(echo $packages | tr ' ' ,)" "$suite" "$root" $sources >&2 ||
        fail "mmdebstrap could not unpack the sysroot"
    root=$(cd "$root" && pwd)
    # Absolute links (libfoo.so -> /lib/...) would point into this machine's root: the linker and the emulator must
    # find the sysroot's own files.
    # (/dev's links into /proc stay: the emulator reads this machine's.)
    find "$root" -path "$root/dev" -prune -o -type l -lname '/*' -print | while read -r link; do
        ln -sfnr "$root$(readlink "$link")" "$link"
    done
    # BLAS and LAPACK are chosen by update-alternatives, which never ran: OpenBLAS, as kuupvo's packages bring it.
    for name in libblas.so.3 liblapack.so.3 libopenblas.so.0; do
        [ -e "$root/usr/lib/aarch64-linux-gnu/openblas-pthread/$name" ] || fail "the sysroot has no OpenBLAS $name"
        ln -sfn "openblas-pthread/$name" "$root/usr/lib/aarch64-linux-gnu/$name"
    done
}

sysroot_path() {
    local sources="" file key
    [ -f /etc/apt/sources.list ] && grep -q '^[[:space:]]*deb' /etc/apt/sources.list && sources="/etc/apt/sources.list"
    for file in /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
        [ -f "$file" ] && sources="$sources $file"
    done
    [ -n "$sources" ] || fail "this machine has no apt sources to unpack the sysroot from"
    # shellcheck disable=SC2086
    key=$( { echo "$suite arm64"; echo "$packages"; declare -f make_sysroot; cat $sources; } | sha256sum | cut -c1-16)
    local root=$build/cross/sysroot-arm64-$key
    if [ ! -f "$root/.complete" ]; then
        command -v mmdebstrap >/dev/null ||
            fail "mmdebstrap is missing (tools/build/install-deps.sh --cross installs it)"
        echo "cross-arm64: unpacking the arm64 sysroot $root (Debian $suite: $(echo $packages | wc -w) packages and" \
            "their dependencies)" >&2
        # An older sysroot goes: objects built against its headers then name missing files, so make rebuilds them.
        rm -rf "$build"/cross/sysroot-arm64-*
        mkdir -p "$root"
        make_sysroot "$root" "$sources"
        echo "$packages" > "$root/.packages"
        touch "$root/.complete"
    fi
    (cd "$root" && pwd)
}

cross_build=$build/arm64
# The tests run under emulation by default (many times slower than natively): the kernels with their own
# vector paths (Hamming, the exact resize, the undistortion shift, ORB's corners and the grid bucketing, all checked
# against OpenCV to the bit), the camera models, the config, the frame ring, the replay readers, and one KITTI and
# one short rendered pipeline run with their accuracy bounds.
cross_subset="hamming*,matching:*,exact linear resize*,undistort*,features:*,camera:*,config:*,kuupvod config:*,\
frame ring:*,replay:*,pipeline: kitti-mini-straight has a pose*,pipeline: fast in-place turns*"

# x86-64's and arm64's kuupvod on the same frames, kitti-mini-straight (config/kitti.json) and a short rendered
# drive (the default config), one thread each, the VO's own trajectory (no metric scale). Bit for bit they cannot be
# the same: Eigen's NEON matrix kernels and Debian's arm64 OpenCV fuse multiply-adds, which -ffp-contract=off does not
# reach. So the tolerance is each sequence's pipeline test's: arm64 poses as many frames (one fewer at most) and its
# ATE RMSE (Sim(3)) is within the test's bound (KITTI 0.10 m, the drive 1 % of its path); the difference between the
# two trajectories is printed.
compare_trajectories() {
    local host_bin=$build/bin data=${KUUPVO_DATA:-../shared/data} work=$build/cross/compare name
    [ -x "$host_bin/kuupvod" ] && [ -x "$host_bin/kuupvo-synth" ] && [ -x "$host_bin/kuupvo-eval" ] ||
        fail "the x86-64 build is missing ($host_bin/kuupvod, kuupvo-synth, kuupvo-eval: make binaries)"
    rm -rf "$work"
    mkdir -p "$work"
    "$host_bin/kuupvo-synth" --trajectory square --set trajectory.side_m=0.4 --set trajectory.turn_rate_deg_s=60 \
        --frames 60 --width 640 --height 360 --out "$work/drive" > "$work/synth.log" 2>&1 ||
        fail "kuupvo-synth failed: $(tail -n 3 "$work/synth.log")"
    for name in kitti drive; do
        local sequence config reference
        if [ $name = kitti ]; then
            sequence=$data/kitti-mini-straight
            config=config/kitti.json
            reference=$sequence/groundtruth.tum
            if [ ! -d "$sequence" ]; then
                echo "cross-arm64: SKIPPED the KITTI comparison: $sequence is absent"
                continue
            fi
        else
            sequence=$work/drive
            config=""
            reference=$sequence/groundtruth.txt
        fi
        /usr/bin/python3 - "$config" "$work/$name.json" "/kuupvo-cross-$$" <<'PY'
import json, sys
source, target, ring = sys.argv[1:4]
config = json.load(open(source)) if source else {}
config.setdefault("vo", {}).setdefault("scale", {})["enabled"] = False
config.setdefault("loop", {})["threads"] = 1
config["lcm"] = {"enabled": False}
config["frame_ring"] = {"name": ring}
json.dump(config, open(target, "w"), indent=2)
PY
        local arch
        for arch in x86_64 arm64; do
            local runner="" bin=$host_bin
            if [ $arch = arm64 ]; then
                runner="$qemu -L $sysroot"
                bin=$cross_build/bin
            fi
            # shellcheck disable=SC2086
            $runner "$bin/kuupvod" --config "$work/$name.json" --replay "$sequence" --no-progress \
                --trajectory "$work/$name-$arch.tum" > "$work/$name-$arch.log" 2>&1 ||
                fail "$arch kuupvod failed on $sequence: $(tail -n 3 "$work/$name-$arch.log")"
            "$host_bin/kuupvo-eval" --ref "$reference" --est "$work/$name-$arch.tum" --align sim3 \
                --json "$work/$name-$arch-eval.json" > /dev/null 2>&1 ||
                fail "kuupvo-eval failed on $work/$name-$arch.tum"
        done
        if cmp -s "$work/$name-x86_64.tum" "$work/$name-arm64.tum"; then
            echo "cross-arm64: $sequence: arm64's trajectory is x86-64's to the bit"
            continue
        fi
        "$host_bin/kuupvo-eval" --ref "$work/$name-x86_64.tum" --est "$work/$name-arm64.tum" \
            --json "$work/$name-difference.json" > /dev/null 2>&1 || fail "kuupvo-eval failed on the two trajectories"
        if ! /usr/bin/python3 - "$name" "$sequence" "$work" <<'PY'
import json, sys
name, sequence, work = sys.argv[1:4]
x86, arm = (json.load(open("%s/%s-%s-eval.json" % (work, name, a))) for a in ("x86_64", "arm64"))
difference = json.load(open("%s/%s-difference.json" % (work, name)))["ape"]["translation_m"]
bound = 0.10 if name == "kitti" else 0.01 * arm["reference_path_length_m"]
ate = lambda e: e["ape"]["translation_m"]["rmse"]
print("cross-arm64: %s: arm64 differs from x86-64 by up to %.4f m (RMSE %.4f m); posed %d against %d frames, "
      "ATE RMSE (Sim(3)) %.4f against %.4f m, bound %.4f m"
      % (sequence, difference["max"], difference["rmse"], arm["poses"]["estimate"], x86["poses"]["estimate"],
         ate(arm), ate(x86), bound))
sys.exit(0 if arm["poses"]["estimate"] >= x86["poses"]["estimate"] - 1 and ate(arm) <= bound else 1)
PY
        then
            fail "the arm64 trajectory of $sequence is out of bounds"
        fi
    done
}

case "$command" in
sysroot)
    sysroot_path
    ;;
build)
    command -v aarch64-linux-gnu-g++ >/dev/null ||
        fail "aarch64-linux-gnu-g++ is missing (tools/build/install-deps.sh --cross installs it)"
    sysroot=$(sysroot_path)
    # pkg-config reads the sysroot's .pc files and prefixes their paths with it.
    export PKG_CONFIG_LIBDIR=$sysroot/usr/lib/aarch64-linux-gnu/pkgconfig:$sysroot/usr/share/pkgconfig
    export PKG_CONFIG_SYSROOT_DIR=$sysroot
    # ... and leaves out its /usr/include, which the compiler searches already (as a -isystem it would come before
    # libstdc++'s own headers, whose #include_next then fails).
    export PKG_CONFIG_SYSTEM_INCLUDE_PATH=$sysroot/usr/include
    export PKG_CONFIG_SYSTEM_LIBRARY_PATH=$sysroot/usr/lib/aarch64-linux-gnu:$sysroot/lib/aarch64-linux-gnu
    # The probed flags name the sysroot: probed again when it is another.
    grep -qF "$sysroot/" "$cross_build/config.mk" 2>/dev/null || rm -f "$cross_build/config.mk"
    cxx="aarch64-linux-gnu-g++ --sysroot=$sysroot"
    command -v ccache >/dev/null && cxx="ccache $cxx"
    [ $# -gt 0 ] || set -- binaries
    # Without debug information: these programs are for the emulator's tests, and -g only adds compile time (the
    # rover builds natively, with it).
    make --no-print-directory BUILD="$cross_build" CXX="$cxx" AR=aarch64-linux-gnu-ar OPT=-O2 "$@"
    ;;
run)
    sysroot=$(sysroot_path)
    exec "$qemu" -L "$sysroot" "$@"
    ;;
test)
    command -v "$qemu" >/dev/null || fail "$qemu is missing (tools/build/install-deps.sh --cross installs it)"
    [ -x "$cross_build/bin/kuupvo-tests" ] || fail "no arm64 build in $cross_build (make cross-arm64)"
    sysroot=$(sysroot_path)
    # Programs the tests start (fork + exec) run under the emulator too: test/support/child_process.cpp puts
    # this runner before them.
    export KUUPVO_PROGRAM_RUNNER="$(command -v "$qemu") -L $sysroot"
    [ $# -gt 0 ] || set -- "-tc=$cross_subset"
    mkdir -p "$build/cross"
    # run-tests.sh starts the test binary itself: through the emulator.
    tests=$build/cross/kuupvo-tests-arm64
    printf '#!/bin/sh\nexec %s "%s" "$@"\n' "$KUUPVO_PROGRAM_RUNNER" "$PWD/$cross_build/bin/kuupvo-tests" > "$tests"
    chmod +x "$tests"
    log=$build/cross/test.log
    status=0
    KUUPVO_SOURCE_DIR=$PWD KUUPVO_BUILD=$cross_build tools/build/run-tests.sh "$tests" "$@" 2>&1 | tee "$log" ||
        status=$?
    # A kernel that checked itself against OpenCV and fell back would still pass every test, only slower: on the
    # rover's architecture each must run its own path.
    if grep 'falls back to OpenCV' "$log"; then
        fail "a self-checked kernel fell back to OpenCV on arm64 (above)"
    fi
    echo "cross-arm64: no self-checked kernel fell back to OpenCV (exact resize, undistortion shift)"
    [ "$status" -eq 0 ] || exit "$status"
    compare_trajectories
    ;;
*)
    fail "unknown command '$command' (sysroot, build, run or test)"
    ;;
esac
