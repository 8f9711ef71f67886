#!/bin/sh
# Compiles capture/libcamera/libcamera_camera.cpp against the public headers of other libcamera versions than the
# installed one: the libcamera API changes between releases (Debian 12 has 0.0.3, Ubuntu 22.04 a snapshot from
# before 0.0.1, Raspberry Pi OS later releases). For each revision of a libcamera git clone it extracts include/,
# generates what meson would (version.h, control_ids.h, formats.h) with libcamera's own generators, and compiles the
# file with the build's flags and -Werror. Needs a configured build tree (make) and python3 with yaml and jinja2.
#
#   check-libcamera-api.sh BUILD LIBCAMERA_GIT_DIR REVISION...     e.g. build ~/libcamera v0.0.1 v0.3.2 v0.7.2
# Prints "REVISION (version): OK" or "FAIL" with the first errors; exits 1 when any failed.
set -u
build=$1
repo=$2
shift 2
[ -f "$build/config.mk" ] || { echo "check-libcamera-api: no $build/config.mk: run make first" >&2; exit 2; }
work=$build/libcamera-api
flags=$(sed -n 's/^DEP_CFLAGS := //p' "$build/config.mk" | sed 's|-isystem [^ ]*/include/libcamera||')
status=0
for revision in "$@"; do
    tree=$work/$revision
    rm -rf "$tree"
    mkdir -p "$tree/src" "$tree/include/libcamera"
    if ! git -C "$repo" archive "$revision" include src/libcamera utils | tar -x -C "$tree/src"; then
        echo "$revision: FAIL: not a revision of $repo with include/, src/libcamera/ and utils/"
        status=1
        continue
    fi
    src=$tree/src
    out=$tree/include/libcamera
    cp -r "$src/include/libcamera/." "$out/"
    version=$(sed -n "s/.*version : '\([0-9.]*\)',.*/\1/p" "$src/../meson.build" 2>/dev/null | head -n 1)
    [ -n "$version" ] || version=$(git -C "$repo" show "$revision:meson.build" | sed -n "s/.*version : '\([0-9.]*\)',.*/\1/p" | head -n 1)
    major=${version%%.*}
    rest=${version#*.}
    sed -e "s/@LIBCAMERA_VERSION_MAJOR@/$major/" -e "s/@LIBCAMERA_VERSION_MINOR@/${rest%%.*}/" \
        -e "s/@LIBCAMERA_VERSION_PATCH@/${rest#*.}/" "$src/include/libcamera/version.h.in" > "$out/version.h"
    # The generators moved to utils/codegen/ in 0.4; the controls came in one file until 0.2, then one per vendor.
    generators=$src/utils
    [ -d "$src/utils/codegen" ] && generators=$src/utils/codegen
    log=$tree/generate.log
    if [ -f "$src/src/libcamera/control_ids.yaml" ]; then
        PYTHONPATH=$generators python3 "$generators/gen-controls.py" -o "$out/control_ids.h" \
            "$src/src/libcamera/control_ids.yaml" "$src/include/libcamera/control_ids.h.in" > "$log" 2>&1
    else
        # shellcheck disable=SC2046
        PYTHONPATH=$generators python3 "$generators/gen-controls.py" -o "$out/control_ids.h" --mode controls \
            -t "$src/include/libcamera/control_ids.h.in" -r "$src/src/libcamera/control_ranges.yaml" \
            "$src/src/libcamera/control_ids_core.yaml" $(ls "$src/src/libcamera/control_ids_debug.yaml" 2>/dev/null) \
            "$src/src/libcamera/control_ids_draft.yaml" > "$log" 2>&1
    fi &&
        PYTHONPATH=$generators python3 "$generators/gen-formats.py" -o "$out/formats.h" \
            "$src/src/libcamera/formats.yaml" "$src/include/libcamera/formats.h.in" "$src/include/linux/drm_fourcc.h" \
            >> "$log" 2>&1
    if [ $? -ne 0 ]; then
        echo "$revision ($version): FAIL: its headers could not be generated: $(tail -n 2 "$log")"
        status=1
        continue
    fi
    # shellcheck disable=SC2086
    if g++ -std=c++20 -Wall -Wextra -Wpedantic -Werror -I. -I"$build/generated" $flags -isystem "$tree/include" \
        -fsyntax-only capture/libcamera/libcamera_camera.cpp > "$tree/compile.log" 2>&1; then
        echo "$revision ($version): OK"
    else
        echo "$revision ($version): FAIL"
        grep -m 3 'error' "$tree/compile.log"
        status=1
    fi
done
exit $status
