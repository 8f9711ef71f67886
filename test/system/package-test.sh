#!/bin/sh
# make package-test: the Debian packages of `make deb` as an operator meets them, in a fresh Debian 12 chroot made by
# mmdebstrap from this machine's apt sources:
#   1. apt installs kuupvo and kuupvo-tools from their .debs, their dependencies from the mirror (kuupvo-lcmtypes
#      with its Java runtime is resolved, not installed); the files, the user, the enabled unit and the conffile are
#      there, and the programs load their libraries and read the installed config;
#   2. an upgrade whose kuupvod.json changed replaces the operator's untouched one; after the operator edits it, an
#      upgrade that changes it again keeps the edit (the new one beside it as .dpkg-dist), and the unit stays enabled;
#   3. purging removes every file the packages and their scripts made (the chroot's file list must equal the one
#      taken once the dependencies were in); the user kuupvo stays, as Debian policy has it.
# The newer versions are the built .debs with a higher version and a changed kuupvod.json, so that no second build
# is needed. Each check is a PASS or FAIL line; any FAIL fails the run.
#
#   package-test.sh BUILD DEB_DIR     (the Makefile passes build/ and build/deb)
set -u
build=$1
debs=$(cd "$2" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
work=$build/package-test
root=$work/chroot
checks=$work/checks.txt
t0=$(date +%s)

say() { echo "package-test [$(( $(date +%s) - t0 )) s]: $*"; }
fail() {
    echo "package-test: FAILED: $*" >&2
    exit 1
}
check() {  # NAME OK(0|1) DETAIL
    if [ "$2" -eq 0 ]; then verdict=PASS; else verdict=FAIL; fi
    echo "$verdict $1: $3" | tee -a "$checks"
}
in_root() { chroot "$root" "$@"; }

[ "$(id -u)" -eq 0 ] || fail "needs root (mmdebstrap --mode=root and chroot): run it as root or under sudo"
command -v mmdebstrap >/dev/null || fail "mmdebstrap is missing (tools/build/install-deps.sh --package installs it)"
version=$(dpkg-deb -f "$debs"/kuupvo_*.deb Version)
arch=$(dpkg-deb -f "$debs"/kuupvo_*.deb Architecture)
# shellcheck source=apt-sources.sh
. "$here/apt-sources.sh"

# Only /proc is mounted into it (mmdebstrap made its /dev nodes); --one-file-system keeps a rm from going further.
unmount_all() { umount "$root/proc" 2>/dev/null || true; }
trap unmount_all EXIT
unmount_all
rm -rf --one-file-system "$work"
mkdir -p "$work" || fail "cannot make $work"
: > "$checks"

# systemd is there as on any Debian 12 rover computer or laptop (its systemctl enables the unit; nothing runs in
# the chroot, so nothing is started).
say "a fresh Debian 12 ($arch) chroot"
# shellcheck disable=SC2086
# The package lists are kept (--skip) for apt in the chroot.
# dpkg's unsafe I/O: no fsync for a chroot thrown away after, which halves the time of the installs.
mmdebstrap --mode=root --variant=apt --arch="$arch" --format=directory --include=systemd,systemd-sysv \
    --skip=cleanup/apt/lists --dpkgopt=force-unsafe-io \
    bookworm "$root" $sources > "$work/mmdebstrap.log" 2>&1 ||
    fail "mmdebstrap failed: $(tail -n 5 "$work/mmdebstrap.log")"
mount -t proc proc "$root/proc" || fail "cannot mount /proc in the chroot"
mkdir -p "$root/debs" && cp "$debs"/*.deb "$root/debs/" || fail "cannot copy the packages into the chroot"

# The dependencies first, as apt resolves the packages' Depends (Recommends left out: OpenCV's bring a desktop's
# worth of libraries), so that the file list taken next is what the purge must restore.
say "the packages' dependencies from the mirror"
depends="$(dpkg-deb -f "$debs/kuupvo_${version}_$arch.deb" Depends), $(dpkg-deb -f "$debs/kuupvo-tools_${version}_$arch.deb" Depends)"
in_root env DEBIAN_FRONTEND=noninteractive apt-get satisfy -y -q --no-install-recommends "$depends" \
    > "$work/dependencies.log" 2>&1 || fail "apt cannot satisfy the dependencies: $(tail -n 5 "$work/dependencies.log")"
check dependencies-from-debian 0 "$(grep -E '^[0-9]+ upgraded' "$work/dependencies.log")"

# The chroot's files, for the purge: everything but what apt, dpkg and the logs keep for themselves.
list_files() {
    (cd "$root" && find . \( -path ./proc -o -path ./sys -o -path ./dev -o -path ./debs -o -path ./var/cache \
        -o -path ./var/lib/apt -o -path ./var/lib/dpkg -o -path ./var/log -o -path ./tmp -o -path ./run \) -prune \
        -o -print | sort)
}
list_files > "$work/files-before.txt"
cp "$root/etc/passwd" "$work/passwd-before"
[ -s "$work/files-before.txt" ] || fail "cannot list the chroot's files"

apt_install() {  # LOG ARGS...: apt-get install as an unattended upgrade does it (the operator's conffiles kept)
    log=$1
    shift
    in_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
        -o Dpkg::Options::=--force-confdef \
        -o Dpkg::Options::=--force-confold "$@" > "$work/$log" 2>&1
}

# 1. Install.
say "apt-get install kuupvo kuupvo-tools $version"
apt_install install.log "/debs/kuupvo_${version}_$arch.deb" "/debs/kuupvo-tools_${version}_$arch.deb"
check install $? "$(grep -E '^[0-9]+ upgraded' "$work/install.log")"
missing=""
for path in /usr/bin/kuupvod /usr/bin/kuupvo-listen /usr/bin/kuupvo-calibrate /usr/bin/kuupvo-synth \
    /usr/bin/kuupvo-eval /usr/bin/kuupvo-feed /lib/systemd/system/kuupvod.service /usr/lib/sysusers.d/kuupvod.conf \
    /usr/lib/modules-load.d/kuupvod.conf /etc/kuupvo/kuupvod.json /usr/share/kuupvo/config/imx219-160.json \
    /usr/share/kuupvo/plot_trajectory.py /usr/share/doc/kuupvo/copyright; do
    [ -e "$root$path" ] || missing="$missing $path"
done
[ -z "$missing" ]
if [ -n "$missing" ]; then detail="missing:$missing"; else detail="daemon, tools, unit, sysusers, modules-load, conffile, examples"; fi
check files $? "$detail"
grep -q "^ExecStart=/usr/bin/kuupvod --config /etc/kuupvo/kuupvod.json$" "$root/lib/systemd/system/kuupvod.service"
check unit-execstart $? "$(grep '^ExecStart=' "$root/lib/systemd/system/kuupvod.service")"
unresolved=$(for program in kuupvod kuupvo-listen kuupvo-calibrate kuupvo-synth kuupvo-eval kuupvo-feed; do
                 in_root ldd "/usr/bin/$program" > "$work/ldd.txt" 2>&1 || echo "$program: ldd failed"
                 grep "not found" "$work/ldd.txt" | sed "s|^|$program: |"
             done)
[ -z "$unresolved" ]
check libraries-resolved $? "${unresolved:-every program loads its libraries from the packages apt chose}"
in_root /usr/bin/kuupvod --config /etc/kuupvo/kuupvod.json --print-config > "$work/print-config.json" 2>&1
rc=$?
[ "$rc" -eq 0 ] && cmp -s "$work/print-config.json" "$root/etc/kuupvo/kuupvod.json"
check daemon-reads-conffile $? "kuupvod --print-config exit $rc; $(cmp "$work/print-config.json" \
    "$root/etc/kuupvo/kuupvod.json" 2>&1 || true)"
in_root /usr/bin/kuupvo-eval --help > "$work/eval-help.txt" 2>&1
check tools-run $? "kuupvo-eval --help: $(head -n 1 "$work/eval-help.txt")"
user=$(in_root getent passwd kuupvo || true)
in_root id -nG kuupvo 2>/dev/null | grep -qw video && [ "$(echo "$user" | cut -d: -f6)" = /var/lib/kuupvo ] &&
    [ "$(echo "$user" | cut -d: -f3)" -lt 1000 ]
check user $? "$user; groups: $(in_root id -nG kuupvo 2>&1)"
enabled=$(in_root systemctl is-enabled kuupvod.service 2>&1 || true)
[ "$enabled" = enabled ] && [ -L "$root/etc/systemd/system/multi-user.target.wants/kuupvod.service" ]
check unit-enabled $? "systemctl is-enabled: $enabled"
conffiles=$(in_root dpkg-query -W -f='${Conffiles}' kuupvo)
[ "$(echo "$conffiles" | awk 'NF { print $1 }')" = /etc/kuupvo/kuupvod.json ]
check conffile $? "$(echo "$conffiles" | awk 'NF { print $1 }' | paste -sd' ')"
in_root env DEBIAN_FRONTEND=noninteractive apt-get install -s -q "/debs/kuupvo-lcmtypes_${version}_all.deb" \
    > "$work/lcmtypes-simulated.log" 2>&1
check lcmtypes-installable $? "apt-get -s: $(grep -c '^Inst ' "$work/lcmtypes-simulated.log") packages to install"

# 2. Upgrades: the same package at a higher version with kuupvod.json changed, as a new release ships it.
repack() {  # VERSION SED_EXPRESSION: kuupvo_VERSION with the packaged kuupvod.json edited
    tree=$work/repack-$1
    rm -rf "$tree"
    dpkg-deb -R "$debs/kuupvo_${version}_$arch.deb" "$tree"
    sed -i "$2" "$tree/etc/kuupvo/kuupvod.json"
    sed -i "s/^Version: .*/Version: $1/" "$tree/DEBIAN/control"
    sum=$(cd "$tree" && md5sum etc/kuupvo/kuupvod.json)
    sed -i "s|^[0-9a-f]*  etc/kuupvo/kuupvod.json$|$sum|" "$tree/DEBIAN/md5sums"
    dpkg-deb --root-owner-group -b "$tree" "$root/debs/kuupvo_$1_$arch.deb" > /dev/null
}
second="$version+packagetest1"
third="$version+packagetest2"
repack "$second" 's/"fps": 20.0/"fps": 15.0/'
repack "$third" 's/"fps": 15.0/"fps": 10.0/; s/"fps": 20.0/"fps": 10.0/'

say "upgrade to $second (kuupvod.json changed, the operator's untouched)"
apt_install upgrade-1.log "/debs/kuupvo_${second}_$arch.deb"
rc=$?
[ "$rc" -eq 0 ] && grep -q '"fps": 15.0' "$root/etc/kuupvo/kuupvod.json" && [ ! -e "$root/etc/kuupvo/kuupvod.json.dpkg-dist" ]
check upgrade-replaces-untouched-conffile $? "exit $rc, $(in_root dpkg-query -W -f='${Version}' kuupvo), \
$(grep -o '"fps": [0-9.]*' "$root/etc/kuupvo/kuupvod.json" | head -n 1)"

say "the operator edits kuupvod.json; upgrade to $third (kuupvod.json changed again)"
sed -i 's/"level": "info"/"level": "debug"/' "$root/etc/kuupvo/kuupvod.json"
apt_install upgrade-2.log "/debs/kuupvo_${third}_$arch.deb"
rc=$?
[ "$rc" -eq 0 ] && [ "$(in_root dpkg-query -W -f='${Version}' kuupvo)" = "$third" ] &&
    grep -q '"level": "debug"' "$root/etc/kuupvo/kuupvod.json" && grep -q '"fps": 15.0' "$root/etc/kuupvo/kuupvod.json" &&
    grep -q '"fps": 10.0' "$root/etc/kuupvo/kuupvod.json.dpkg-dist"
check upgrade-keeps-edited-conffile $? "exit $rc, $(in_root dpkg-query -W -f='${Version}' kuupvo); kept: \
$(grep -o '"level": "[a-z]*"' "$root/etc/kuupvo/kuupvod.json"), beside it: \
$(ls "$root/etc/kuupvo" | paste -sd' ')"
enabled=$(in_root systemctl is-enabled kuupvod.service 2>&1 || true)
[ "$enabled" = enabled ] && in_root getent passwd kuupvo > /dev/null
check enabled-after-upgrade $? "systemctl is-enabled: $enabled; user kuupvo: $(in_root getent passwd kuupvo | cut -d: -f1-3)"
in_root /usr/bin/kuupvod --config /etc/kuupvo/kuupvod.json --print-config > "$work/print-config-2.json" 2>&1
rc=$?
[ "$rc" -eq 0 ] && grep -q '"level": "debug"' "$work/print-config-2.json"
check daemon-reads-edited-conffile $? "kuupvod --print-config exit $rc, $(grep -o '"level": "[a-z]*"' \
    "$work/print-config-2.json")"

# 3. Purge.
say "apt-get purge kuupvo kuupvo-tools"
in_root env DEBIAN_FRONTEND=noninteractive apt-get purge -y -q kuupvo kuupvo-tools > "$work/purge.log" 2>&1
check purge $? "$(grep -E '^[0-9]+ upgraded' "$work/purge.log")"
list_files > "$work/files-after.txt"
left=$(comm -13 "$work/files-before.txt" "$work/files-after.txt" | paste -sd' ')
gone=$(comm -23 "$work/files-before.txt" "$work/files-after.txt" | paste -sd' ')
[ -z "$left" ] && [ -z "$gone" ] && [ ! -e "$root/usr/bin/kuupvod" ] && in_root getent passwd kuupvo > /dev/null
check purge-leaves-no-file $? "${left:+left: $left }${gone:+gone: $gone}${left:-${gone:-the file list equals the one before the install}}"
added_users=$(diff "$work/passwd-before" "$root/etc/passwd" | sed -n 's/^> //p' | cut -d: -f1 | paste -sd' ')
[ "$added_users" = kuupvo ]
check purge-keeps-user $? "users added by the packages and kept: ${added_users:-none}"

passed=$(grep -c '^PASS' "$checks" || true)
failed=$(grep -c '^FAIL' "$checks" || true)
say "$passed checks passed, $failed failed (logs in $work)"
unmount_all
trap - EXIT
[ "$failed" -eq 0 ] || exit 1
rm -rf --one-file-system "$root"
