#!/bin/sh
# Checks that every tracked *.cpp and *.hpp is formatted as .clang-format says, with the clang-format 14 that
# Debian 12 ships: lists the files that differ and exits 1 when any does. With --fix it reformats those files instead.
# Installs Debian's clang-format package when no clang-format is there (as root, with sudo otherwise), as
# tools/build/install-deps.sh does. CLANG_FORMAT=BINARY picks the binary; it has to be version 14 as well, since
# other versions format the same .clang-format differently.
# Exit status: 0 all files match (or --fix made them match), 1 some differ, 2 the check could not run.
set -eu
cd "$(dirname "$0")/../.."

REQUIRED_MAJOR=14
fix=false
case "${1:-}" in
    "") ;;
    --fix) fix=true ;;
    -h|--help) sed -n '2,7s/^# \{0,1\}//p' "$0"; exit 0 ;;
    *) echo "usage: tools/build/check-format.sh [--fix]" >&2; exit 2 ;;
esac

die() { echo "format: $*" >&2; exit 2; }

[ -f .clang-format ] || die "no .clang-format at the top of the tree: without it clang-format would check another style"
git rev-parse --is-inside-work-tree >/dev/null 2>&1 || die "not a git checkout: the files to check are git's tracked ones"

# The binary: $CLANG_FORMAT, else clang-format-14 (where several versions are installed), else clang-format.
if [ -n "${CLANG_FORMAT:-}" ]; then
    command -v "$CLANG_FORMAT" >/dev/null 2>&1 || die "CLANG_FORMAT=$CLANG_FORMAT: no such program"
fi
find_clang_format() {
    if [ -n "${CLANG_FORMAT:-}" ]; then
        command -v "$CLANG_FORMAT"
    elif command -v "clang-format-$REQUIRED_MAJOR" >/dev/null 2>&1; then
        command -v "clang-format-$REQUIRED_MAJOR"
    elif command -v clang-format >/dev/null 2>&1; then
        command -v clang-format
    fi
}
CF=$(find_clang_format)
if [ -z "$CF" ]; then
    echo "format: installing: clang-format"
    if [ "$(id -u)" -eq 0 ]; then SUDO=""; else SUDO="sudo"; fi
    export DEBIAN_FRONTEND=noninteractive
    $SUDO apt-get update -q || die "apt-get update failed"
    $SUDO apt-get install -y -q --no-install-recommends clang-format || die "could not install: clang-format"
    CF=$(find_clang_format)
    [ -n "$CF" ] || die "the clang-format package is installed but no clang-format is on PATH"
fi

# "Debian clang-format version 14.0.6" or "clang-format version 14.0.6 (...)".
version=$("$CF" --version 2>/dev/null || true)
major=$(printf '%s\n' "$version" | sed -n 's/.*clang-format version \([0-9][0-9]*\)\..*/\1/p' | head -n 1)
if [ "$major" != "$REQUIRED_MAJOR" ]; then
    die "$CF is ${version:-not a clang-format that says its version}; kuupvo's .clang-format is checked with" \
        "clang-format $REQUIRED_MAJOR (Debian 12's clang-format package), and other versions format the same" \
        "options differently. Install clang-format $REQUIRED_MAJOR and put it on PATH as clang-format-$REQUIRED_MAJOR" \
        "or clang-format, or name it with CLANG_FORMAT=..."
fi

# A .clang-format this clang-format cannot read (an option of a later version, a typo) fails here, once.
"$CF" --style=file --dump-config >/dev/null || die ".clang-format is not valid for $CF (its message above)"

results=$(mktemp)
trap 'rm -f "$results"' EXIT INT TERM

# One clang-format per file, several at a time. A file that differs prints "differs FILE"; any other failure of
# clang-format (a file it cannot parse, a bad .clang-format) prints "failed FILE" and shows clang-format's words.
# shellcheck disable=SC2016
check_files='
cf=$1; shift
for f in "$@"; do
    [ -f "$f" ] || continue
    if out=$("$cf" --style=file --dry-run --Werror "$f" 2>&1); then
        echo "checked $f"
    else
        case "$out" in
            *clang-format-violations*) echo "differs $f" ;;
            *) echo "failed $f"; printf "%s\n" "$out" >&2 ;;
        esac
    fi
done'
jobs=$(nproc 2>/dev/null || echo 2)
git ls-files -z -- '*.cpp' '*.hpp' | xargs -0 -r -n 16 -P "$jobs" sh -c "$check_files" sh "$CF" > "$results"

checked=$(grep -c '' "$results" || true)
differing=$(sed -n 's/^differs //p' "$results" | sort)
failed=$(sed -n 's/^failed //p' "$results" | sort)

if [ -n "$failed" ]; then
    echo "format: clang-format failed on:" >&2
    printf '%s\n' "$failed" | sed 's/^/  /' >&2
    exit 2
fi
if [ -z "$differing" ]; then
    echo "format: all $checked files match .clang-format ($("$CF" --version))"
    exit 0
fi

count=$(printf '%s\n' "$differing" | grep -c '')
if $fix; then
    printf '%s\n' "$differing" | tr '\n' '\0' | xargs -0 -n 16 -P "$jobs" "$CF" --style=file -i
    echo "format: reformatted $count of $checked files:"
    printf '%s\n' "$differing" | sed 's/^/  /'
    exit 0
fi
echo "format: $count of $checked files differ from .clang-format:"
printf '%s\n' "$differing" | sed 's/^/  /'
echo "format: fix them with tools/build/check-format.sh --fix (or clang-format -i FILE), clang-format $REQUIRED_MAJOR"
exit 1
