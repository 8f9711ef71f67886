# Sourced by build-image.sh and package-test.sh: sets $sources to this machine's apt source files (the mirrors
# mmdebstrap builds from, as apt here is configured), or exits when there is none.
sources=""
[ -f /etc/apt/sources.list ] && grep -q '^[[:space:]]*deb' /etc/apt/sources.list && sources="/etc/apt/sources.list"
for file in /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
    [ -f "$file" ] && sources="$sources $file"
done
if [ -z "$sources" ]; then
    echo "system-test: this machine has no apt sources to build from" >&2
    exit 1
fi
