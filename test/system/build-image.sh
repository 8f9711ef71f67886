#!/bin/sh
# The system test's VM image (test/system/run-system-test.sh): a minimal Debian 12 root file system with the
# Debian kernel, systemd, the runtime libraries of kuupvod and its tools, and v4l2loopback built for that kernel,
# made by mmdebstrap from the Debian mirror this machine's apt is configured with. Built once per cache key, which
# hashes everything that goes into it: this script, the package list, the suite and the apt sources.
#
#   build-image.sh CACHE_DIR BINARY...    prints the image folder (CACHE_DIR/image-KEY) holding base.img (a raw
#                                         ext4 disk), vmlinuz, initrd.img and packages.txt
set -eu
cache=$1
shift
suite=bookworm
arch=amd64

# The packages that hold the shared libraries the binaries load (ldd resolves the whole closure on this host,
# which runs the same Debian release as the image); a library no package holds is listed as "UNOWNED path".
runtime_packages() {
    libs=$(for binary in "$@"; do ldd "$binary" | awk '/=> \// { print $3 }'; done | sort -u)
    # Debian's merged /usr: dpkg knows a file by the path its package ships, under /lib or /usr/lib; a library
    # chosen by update-alternatives (libblas) is known by the path the alternative points to.
    paths_of() {
        for path in "$1" "$(realpath "$1")"; do
            case "$path" in
                /usr/*) echo "$path" "${path#/usr}" ;;
                *) echo "$path" "/usr$path" ;;
            esac
        done
    }
    # shellcheck disable=SC2046
    owners=$(dpkg-query -S $(for lib in $libs; do paths_of "$lib"; done) 2>/dev/null || true)
    for lib in $libs; do
        found=""
        for path in $(paths_of "$lib"); do
            echo "$owners" | grep -q ": $path\$" && found=yes && break
        done
        [ -n "$found" ] || echo "UNOWNED $lib"
    done
    echo "$owners" | sed 's/: \/.*//' | tr ',' '\n' | sed 's/^ *//; s/:.*//' | grep . | sort -u
}

# What boots and what the test uses in the VM besides the libraries: kernel and initramfs, systemd with udev,
# kmod for modprobe, iproute2 for the multicast route, procps for pgrep; dkms with the kernel headers builds
# v4l2loopback for the image's kernel.
base_packages="linux-image-amd64 linux-headers-amd64 initramfs-tools systemd systemd-sysv udev dbus kmod iproute2 \
procps v4l2loopback-dkms"

runtime=$(runtime_packages "$@")
if echo "$runtime" | grep -q '^UNOWNED'; then
    echo "system-test: no Debian package holds $(echo "$runtime" | sed -n 's/^UNOWNED //p' | paste -sd' ' -)" \
        "(needed by $*)" >&2
    exit 1
fi
packages=$(printf '%s\n' $base_packages $runtime | sort -u)

# The apt sources of this machine: the mirror the image is built from.
sources=""
[ -f /etc/apt/sources.list ] && grep -q '^[[:space:]]*deb' /etc/apt/sources.list && sources="/etc/apt/sources.list"
for file in /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
    [ -f "$file" ] && sources="$sources $file"
done
[ -n "$sources" ] || { echo "system-test: this machine has no apt sources to build the image from" >&2; exit 1; }

key=$( { cat "$0"; echo "$suite $arch"; echo "$packages"; for s in $sources; do cat "$s"; done; } |
       sha256sum | cut -c1-16)
image=$cache/image-$key
if [ -f "$image/complete" ]; then
    echo "$image"
    exit 0
fi

echo "system-test: building the VM image $image (Debian $suite, $(echo "$packages" | wc -l) packages)" >&2
rm -rf "$image"
mkdir -p "$image"
echo "$packages" > "$image/packages.txt"
root=$image/root
# The initramfs holds only what mounts a virtio disk: it is built twice during the install and unpacked at every
# boot, which under TCG costs tens of seconds for Debian's default one of every module.
# shellcheck disable=SC2086
mmdebstrap --mode=root --variant=apt --arch=$arch --format=directory \
    --include="$(echo "$packages" | paste -sd, -)" \
    --essential-hook='mkdir -p "$1"/etc/initramfs-tools/conf.d "$1"/usr/share/initramfs-tools/modules.d &&
        echo MODULES=list > "$1"/etc/initramfs-tools/conf.d/kuupvo-vm.conf &&
        printf "virtio_pci\nvirtio_blk\next4\n" > "$1"/usr/share/initramfs-tools/modules.d/kuupvo-vm' \
    --customize-hook='chroot "$1" sh -ec "
        kver=\$(ls /lib/modules | sort -V | tail -n 1)
        # dkms builds for the kernels it sees when the package is configured; make sure of the image kernel.
        ls /lib/modules/\$kver/updates/dkms/v4l2loopback.ko* >/dev/null 2>&1 || dkms autoinstall -k \$kver
        ls /lib/modules/\$kver/updates/dkms/v4l2loopback.ko* >/dev/null
        find /lib/modules/\$kver -name vivid.ko\* | grep -q . || { echo no vivid module in \$kver >&2; exit 1; }
        echo kuupvo-vm > /etc/hostname
        passwd -d root
    "' \
    --customize-hook='cp "$1"/boot/vmlinuz-* "'"$image"'/vmlinuz" && cp "$1"/boot/initrd.img-* "'"$image"'/initrd.img"' \
    $suite "$root" $sources >&2
# A raw ext4 disk with room to spare; each run boots a sparse copy of it.
size_mb=$(( $(du -sm "$root" | cut -f1) + 1024 ))
mkfs.ext4 -q -F -L kuupvo-vm -d "$root" "$image/base.img" "${size_mb}M"
rm -rf "$root"
touch "$image/complete"
echo "$image"
