#!/bin/sh
# make system-test: kuupvod on a real kernel, a real V4L2 device and a real systemd. Builds (once, cached) a minimal
# Debian 12 VM image (build-image.sh), copies the binaries' shared libraries from this machine and the `make install`
# tree with its unit into a copy of it and enables the unit, renders a synthetic sequence with ground truth, boots the VM under qemu with systemd as PID 1 (KVM where
# it boots, TCG otherwise) and lets inside.sh run the checks there; the results come back through a 9p share, and
# the ATE of the poses received inside the VM is computed here against the sequence's ground truth.
#
#   run-system-test.sh BUILD INSTALL_TREE     (the Makefile passes build/ and build/system-test/install)
#
# Environment: KUUPVO_VM_ACCEL=kvm|tcg forces the accelerator; KUUPVO_VM_CACHE is the image cache
# (default BUILD/system-test/cache); KUUPVO_SYSTEM_TEST_ATE_PERCENT bounds the ATE RMSE as a percentage of the path
# (default 3: see README, measured under TCG where kuupvod drops frames).
set -eu
build=$1
install_tree=$2
here=$(dirname "$0")
work=$build/system-test
cache=${KUUPVO_VM_CACHE:-$work/cache}
run=$work/run
ate_percent=${KUUPVO_SYSTEM_TEST_ATE_PERCENT:-3}
# The sequence: a slow square drive at 10 frames a second, small enough that kuupvod keeps up in part under TCG.
width=320
height=180
fps=10
frames_a=200
frames_b=300
t0=$(date +%s)

say() { echo "system-test [$(( $(date +%s) - t0 )) s]: $*"; }
fail() {
    echo "system-test: FAILED: $*" >&2
    exit 1
}

[ "$(id -u)" -eq 0 ] || fail "needs root (mmdebstrap --mode=root, and the image's files keep their owners): run it as root or under sudo"
command -v qemu-system-x86_64 >/dev/null || fail "qemu-system-x86_64 is missing (tools/build/install-deps.sh --system-test installs it)"
command -v mmdebstrap >/dev/null || fail "mmdebstrap is missing (tools/build/install-deps.sh --system-test installs it)"
qemu-system-x86_64 -version >/dev/null 2>&1 || fail "qemu-system-x86_64 does not run on this machine: $(qemu-system-x86_64 -version 2>&1 | head -n 1)"

bin=$build/bin
sequence=$work/sequence-${width}x$height-${fps}hz-$((frames_a + frames_b))
if [ ! -f "$sequence/params.json" ]; then
    say "rendering the sequence (square drive, ${width}x$height fisheye, $fps Hz, $((frames_a + frames_b)) frames)"
    rm -rf "$sequence"
    "$bin/kuupvo-synth" --trajectory square --set trajectory.side_m=1 --frames $((frames_a + frames_b)) --fps $fps \
        --width $width --height $height --out "$sequence" > "$work/synth.log" 2>&1 ||
        fail "kuupvo-synth failed: $(tail -n 3 "$work/synth.log")"
fi

say "VM image"
image=$("$here/build-image.sh" "$cache") ||
    fail "the VM image could not be built (see the messages above)"
say "VM image ready: $image"

# KVM when it boots this kernel; some machines have a /dev/kvm that cannot (a software one), so a short probe boot
# decides unless KUUPVO_VM_ACCEL says.
boot() {  # ACCEL TIMEOUT_S CONSOLE_LOG [EXTRA KERNEL ARGS] [EXTRA DRIVE OPTIONS]
    cpu=max
    [ "$1" = kvm ] && cpu=host
    timeout "$2" qemu-system-x86_64 -machine q35,accel="$1" -cpu $cpu -smp 2 -m 2048 -nodefaults -no-reboot \
        -display none -serial file:"$3" -kernel "$image/vmlinuz" -initrd "$image/initrd.img" \
        -append "root=/dev/vda rw console=ttyS0 panic=-1 quiet ${4:-}" \
        -drive file="$disk",format=raw,if=virtio,cache=unsafe${5:-} \
        -virtfs local,path="$run/share",mount_tag=kuupvo,security_model=none,id=kuupvo \
        -device virtio-rng-pci -nic none
}
accel=${KUUPVO_VM_ACCEL:-}
mkdir -p "$run/share"  # the probe's qemu needs the share's folder
if [ -z "$accel" ]; then
    accel=tcg
    if [ -r /dev/kvm ] && [ -w /dev/kvm ]; then
        say "probing KVM: booting the kernel with it to an init that exits at once (20 s at most)"
        # On the cached image itself, read-only (snapshot=on): the run's disk is not made yet.
        disk=$image/base.img
        boot kvm 20 "$work/kvm-probe.log" "init=/bin/true" ",snapshot=on" >/dev/null 2>&1 || true
        # The initramfs mounted the root file system and ran the init, whose exit the kernel reports.
        grep -q "Attempted to kill init" "$work/kvm-probe.log" && accel=kvm
        [ "$accel" = kvm ] || say "KVM does not boot this kernel here ($(grep -c . "$work/kvm-probe.log") console lines): TCG"
    fi
fi
# A fresh disk: a sparse copy of the cached image with kuupvod installed and enabled in it, as an operator would.
rm -rf "$run"
mkdir -p "$run/root" "$run/share/in" "$run/share/out"
cp --sparse=always "$image/base.img" "$run/disk.img"
mount -o loop "$run/disk.img" "$run/root" || fail "cannot loop-mount the VM disk (no loop devices here?)"
trap 'umount "$run/root" 2>/dev/null || true' EXIT
cp -a "$install_tree/." "$run/root/"
# The shared libraries the binaries load, copied from this machine (the same Debian release as the image) where the
# image has no file of that name: ldd resolves the whole closure here. The image's own copies (libc, libstdc++,
# systemd's) are kept.
copied=0
for library in $(ldd "$bin/kuupvod" "$bin/kuupvo-feed" "$bin/kuupvo-listen" "$bin/kuupvo-tests" |
                 awk '/=> \// { print $3 }' | sort -u); do
    [ -e "$run/root$library" ] && continue
    mkdir -p "$run/root$(dirname "$library")"
    cp -L "$library" "$run/root$library"
    copied=$((copied + 1))
done
ldconfig -r "$run/root"
for binary in kuupvod kuupvo-feed kuupvo-listen; do
    missing=$(chroot "$run/root" ldd "/usr/local/bin/$binary" 2>&1 | grep "not found" || true)
    [ -z "$missing" ] || fail "$binary cannot load its libraries in the image: $missing"
done
python3 - "$sequence/camera.json" "$run/root/etc/kuupvo/kuupvod.json" $width $height $fps <<'EOF'
import json, sys
camera_file, config_file, width, height, fps = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), float(sys.argv[5])
config = {
    "camera": json.load(open(camera_file))["camera"],
    "capture": {"kind": "v4l2", "device": "/dev/video0", "width": width, "height": height, "pixel_format": "GREY",
                "fps": fps, "stall_timeout_s": 1.5, "retry": {"initial_s": 0.2, "max_s": 1.0}},
}
json.dump(config, open(config_file, "w"), indent=2)
EOF
cp "$here/units/"*.service "$run/root/etc/systemd/system/"
if [ "$accel" = tcg ]; then
    # Emulated, the VM runs 10 to 50 times slower than the host, and one frame (an initialisation with bundle
    # adjustment) has been seen to take over the unit's 5 s between two pings on a loaded machine.
    mkdir -p "$run/root/etc/systemd/system/kuupvod.service.d"
    printf '[Service]\nWatchdogSec=30\n' > "$run/root/etc/systemd/system/kuupvod.service.d/tcg-watchdog.conf"
fi
echo "kuupvo /mnt/kuupvo 9p trans=virtio,version=9p2000.L,msize=1048576 0 0" >> "$run/root/etc/fstab"
mkdir -p "$run/root/mnt/kuupvo"
systemd-sysusers --root="$run/root" >/dev/null
systemctl --root="$run/root" enable kuupvod.service kuupvo-lcm-route.service kuupvo-system-test.service \
    > "$work/enable.log" 2>&1 || fail "systemctl enable in the image failed: $(cat "$work/enable.log")"
umount "$run/root"
trap - EXIT

cp "$here/inside.sh" "$run/share/in/"
cp -r "$sequence" "$run/share/in/sequence"
# Without its debug information the test binary loads over 9p in seconds rather than minutes under TCG.
strip --strip-debug -o "$run/share/in/kuupvo-tests" "$bin/kuupvo-tests"
printf 'FRAMES_A=%s\nFRAMES_B=%s\n' $frames_a $frames_b > "$run/share/in/params.env"
say "disk ready ($copied shared libraries copied in)"

disk=$run/disk.img
say "booting the VM under $accel (qemu $(qemu-system-x86_64 -version | head -n 1 | sed 's/.*version //'))"
boot_start=$(date +%s)
boot "$accel" 900 "$run/console.log" || true
boot_end=$(date +%s)
say "the VM powered off after $((boot_end - boot_start)) s"

out=$run/share/out
[ -f "$out/finished" ] || fail "the checks did not finish in the VM (console: $run/console.log; last lines:
$(tail -n 15 "$run/console.log"))"

# The ATE of the first part: each pose is paired with the frame the feeder wrote just before its capture time.
ate_status=0
if [ -s "$out/poses-a.tum" ]; then
    python3 "$here/poses_to_sequence_time.py" "$out/feed-a.log" "$out/poses-a.tum" "$run/estimate-a.tum" \
        > "$run/pairing.txt" || ate_status=1
    "$bin/kuupvo-eval" --ref "$sequence/groundtruth.txt" --est "$run/estimate-a.tum" --format tum --align sim3 \
        --json "$run/ate.json" > "$run/eval.txt" 2>&1 || ate_status=1
    python3 - "$run/ate.json" "$ate_percent" "$frames_a" >> "$out/checks.txt" <<'EOF' || ate_status=1
import json, sys
result = json.load(open(sys.argv[1]))
ate, path = result["ape"]["translation_m"]["rmse"], result["reference_path_length_m"]
percent, bound = 100.0 * ate / path, float(sys.argv[2])
verdict = "PASS" if percent <= bound else "FAIL"
print(f"{verdict} ate: RMSE {ate:.4f} m on a {path:.2f} m path ({percent:.2f} % <= {bound} %), "
      f"{result['poses']['paired']} of {sys.argv[3]} frames with a pose (Sim(3))")
EOF
else
    echo "FAIL ate: no tracked pose came back from the VM" >> "$out/checks.txt"
fi

echo
cat "$out/checks.txt"
cat "$out/finished"
passed=$(grep -c '^PASS' "$out/checks.txt" || true)
failed=$(grep -c '^FAIL' "$out/checks.txt" || true)
say "$passed checks passed, $failed failed; accelerator $accel; VM run $((boot_end - boot_start)) s; results in $out"
[ "$failed" -eq 0 ] && [ "$ate_status" -eq 0 ] || exit 1
