#!/bin/sh
# The system test's VM image (test/system/run-system-test.sh): a minimal Debian 12 root file system with the
# Debian kernel, systemd and v4l2loopback built for that kernel, made by mmdebstrap from the Debian mirror this
# machine's apt is configured with. Built once per cache key, which hashes everything that goes into it: this
# script, the package lists, the suite and the apt sources.
#
#   build-image.sh CACHE_DIR     prints the image folder (CACHE_DIR/image-KEY) holding base.img (a raw ext4 disk),
#                                vmlinuz, initrd.img, kernel-version and packages.txt
#
# Kept small because it is built on every fresh CI machine: the runtime libraries of kuupvod and its tools are not
# installed from packages here (OpenCV's package closure alone is over 200 packages: gdal, ffmpeg, gstreamer) but
# copied from this machine into each run's disk (run-system-test.sh), and v4l2loopback is compiled here against the
# image kernel's headers instead of by dkms inside the image, which would need gcc and the headers in it.
set -eu
# Absolute: kbuild runs in the headers' folder, so M= must not be relative.
mkdir -p "$1"
cache=$(cd "$1" && pwd)
suite=bookworm
arch=amd64

# What boots and what the test uses in the VM: kernel and initramfs, systemd with udev, kmod for modprobe, iproute2
# for the multicast route, procps for pgrep.
base_packages="linux-image-amd64 initramfs-tools systemd systemd-sysv udev dbus kmod iproute2 procps"
# The source of the out-of-tree module, from the same mirror.
module_package=v4l2loopback-dkms
packages=$(printf '%s\n' $base_packages | sort -u)

fail() {
    echo "system-test: $*" >&2
    exit 1
}

# The apt sources of this machine: the mirror the image is built from.
# shellcheck source=apt-sources.sh
. "$(dirname "$0")/apt-sources.sh"

key=$( { cat "$0" "$(dirname "$0")/apt-sources.sh"; echo "$suite $arch"; echo "$packages"; echo "$module_package"; for s in $sources; do cat "$s"; done; } |
       sha256sum | cut -c1-16)
image=$cache/image-$key
if [ -f "$image/complete" ]; then
    echo "$image"
    exit 0
fi

echo "system-test: building the VM image $image (Debian $suite, $(echo "$packages" | wc -l) packages and their dependencies)" >&2
rm -rf "$image"
mkdir -p "$image"
echo "$packages" > "$image/packages.txt"
root=$image/root
# The initramfs holds only what mounts a virtio disk: it is built during the install and unpacked at every boot,
# which under TCG costs tens of seconds for Debian's default one of every module.
# shellcheck disable=SC2086
mmdebstrap --mode=root --variant=apt --arch=$arch --format=directory \
    --include="$(echo "$packages" | paste -sd, -)" \
    --essential-hook='mkdir -p "$1"/etc/initramfs-tools/conf.d "$1"/usr/share/initramfs-tools/modules.d &&
        echo MODULES=list > "$1"/etc/initramfs-tools/conf.d/kuupvo-vm.conf &&
        printf "virtio_pci\nvirtio_blk\next4\n" > "$1"/usr/share/initramfs-tools/modules.d/kuupvo-vm' \
    --customize-hook='chroot "$1" sh -ec "
        echo kuupvo-vm > /etc/hostname
        passwd -d root
    "' \
    --customize-hook='cp "$1"/boot/vmlinuz-* "'"$image"'/vmlinuz" && cp "$1"/boot/initrd.img-* "'"$image"'/initrd.img"' \
    $suite "$root" $sources >&2

kver=$(ls "$root/lib/modules")
[ "$(echo "$kver" | wc -l)" -eq 1 ] || fail "expected one kernel in the image, found: $kver"
echo "$kver" > "$image/kernel-version"
find "$root/lib/modules/$kver" -name 'vivid.ko*' | grep -q . || fail "the image kernel $kver has no vivid module"

# v4l2loopback for the image kernel, built here with this machine's gcc (Debian 12's, the one the kernel was built
# with) against that kernel's headers.
headers=/usr/src/linux-headers-$kver
if [ ! -f "$headers/Makefile" ]; then
    # The mirror moved to a newer kernel since this machine's package lists were read (install-deps.sh then found
    # linux-headers-amd64 installed, for the older one): the image's kernel names the headers it needs.
    echo "system-test: installing linux-headers-$kver for the image kernel" >&2
    if [ "$(id -u)" -eq 0 ]; then sudo=""; else sudo="sudo"; fi
    { $sudo apt-get update -q && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q "linux-headers-$kver"; } >&2 ||
        true
fi
[ -f "$headers/Makefile" ] || fail "building v4l2loopback for the image kernel $kver needs its headers on this machine:
  apt-get install linux-headers-$kver   (tools/build/install-deps.sh --system-test installs those of the mirror's current kernel)"
module_work=$image/v4l2loopback
mkdir -p "$module_work"
# apt downloads as its unprivileged user, which must be able to write the folder.
chown _apt "$module_work" 2>/dev/null || true
(cd "$module_work" && apt-get download -q "$module_package") >&2 || fail "cannot download $module_package from the mirror"
dpkg-deb -x "$module_work"/"$module_package"_*.deb "$module_work/extracted"
module_source=$(ls -d "$module_work"/extracted/usr/src/v4l2loopback-*)
make -C "$headers" M="$module_source" modules > "$module_work/build.log" 2>&1 ||
    fail "v4l2loopback did not build against $headers: $(tail -n 5 "$module_work/build.log")"
mkdir -p "$root/lib/modules/$kver/updates"
cp "$module_source/v4l2loopback.ko" "$root/lib/modules/$kver/updates/"
chroot "$root" depmod "$kver"
basename "$(ls "$module_work"/"$module_package"_*.deb)" >> "$image/packages.txt"
rm -rf "$module_work"

# A raw ext4 disk with room for the runtime libraries, the installed tree and the run's files; each run boots a
# sparse copy of it.
size_mb=$(( $(du -sm "$root" | cut -f1) + 2048 ))
mkfs.ext4 -q -F -L kuupvo-vm -d "$root" "$image/base.img" "${size_mb}M" >&2
rm -rf "$root"
touch "$image/complete"
echo "$image"
