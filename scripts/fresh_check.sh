#!/usr/bin/env bash
# The set-up check a new user's machine would give: a bare Debian 12 root (debootstrap
# --variant=minbase: no compiler, cmake, git or sudo), a clean clone of this repository's
# committed HEAD in it, and the README's two commands run there as root (main, then test), each
# timed.
#
#   bash run.sh fresh-check [--keep] [--only test|main] [DIR]
#
# Needs root and the network access to the Debian mirror that apt already uses on this machine
# (the mirror is read from apt's own sources, so nothing here names a host). DIR defaults to
# /var/tmp/aa-fresh-root; it is created anew (an existing one is removed) and removed at the
# end unless --keep is given. The log of each command is kept in DIR/../aa-fresh-logs/.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)

keep=0
only=""
dir=/var/tmp/aa-fresh-root
while [ $# -gt 0 ]; do
    case "$1" in
    --keep) keep=1 ;;
    --only) only=$2; shift ;;
    -*) echo "fresh-check: unknown option '$1'" >&2; exit 2 ;;
    *) dir=$1 ;;
    esac
    shift
done
case "$only" in "" | test | main) ;; *) echo "fresh-check: --only takes test or main" >&2; exit 2 ;; esac
[ "$(id -u)" -eq 0 ] || { echo "fresh-check: needs root (debootstrap and chroot)" >&2; exit 2; }
command -v debootstrap >/dev/null || {
    echo "fresh-check: installing debootstrap" >&2
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap >/dev/null
}

# The first mirror apt is configured with (deb822 sources or the one-line format).
mirror=$(sed -n 's/^URIs:[[:space:]]*\([^[:space:]]*\).*/\1/p' /etc/apt/sources.list.d/*.sources \
    2>/dev/null | grep -v security | head -n 1 || true)
if [ -z "$mirror" ] && [ -f /etc/apt/sources.list ]; then
    mirror=$(awk '$1 == "deb" && $3 == "bookworm" { print $2; exit }' /etc/apt/sources.list)
fi
[ -n "$mirror" ] || { echo "fresh-check: no bookworm mirror found in apt's sources" >&2; exit 2; }

logs=$(dirname "$dir")/aa-fresh-logs
mkdir -p "$logs"
mounted=()
cleanup() {
    for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do umount -l "${mounted[i]}" 2>/dev/null || true; done
    [ "$keep" -eq 1 ] || rm -rf "$dir"
}
trap cleanup EXIT

rm -rf "$dir"
echo "[fresh-check] debootstrap --variant=minbase bookworm $dir ($mirror)" >&2
t0=$(date +%s)
debootstrap --variant=minbase bookworm "$dir" "$mirror" >"$logs/debootstrap.log" 2>&1 ||
    { tail -n 20 "$logs/debootstrap.log" >&2; exit 1; }
echo "[fresh-check] root ready in $(($(date +%s) - t0)) s" >&2
# Same package sources as this machine (including security updates), so apt in the root sees
# what a real Debian 12 install would.
cp /etc/apt/sources.list.d/*.sources "$dir/etc/apt/sources.list.d/" 2>/dev/null || true
[ -f /etc/apt/sources.list ] && cp /etc/apt/sources.list "$dir/etc/apt/sources.list"
cp /etc/resolv.conf "$dir/etc/resolv.conf" 2>/dev/null || true

for m in proc dev dev/pts sys; do
    case "$m" in
    proc) mount -t proc proc "$dir/proc" ;;
    sys) mount -t sysfs sys "$dir/sys" ;;
    *) mount --bind "/$m" "$dir/$m" ;;
    esac
    mounted+=("$dir/$m")
done

# A clean clone of what is committed: the working tree's uncommitted changes are not in it.
git clone -q "$ROOT" "$dir/root/aa-suite"
echo "[fresh-check] cloned $(git -C "$ROOT" rev-parse --short HEAD)" >&2

# main first: it installs fewer packages than test, so run first it shows that main alone on a
# bare root installs all it needs; test installs its own list (a superset) after it.
status=0
for cmd in main test; do
    [ -z "$only" ] || [ "$only" = "$cmd" ] || continue
    echo "[fresh-check] bash run.sh $cmd (log: $logs/$cmd.log)" >&2
    t0=$(date +%s)
    if chroot "$dir" /usr/bin/env -i HOME=/root PATH=/usr/sbin:/usr/bin:/sbin:/bin \
        /bin/bash -c "cd /root/aa-suite && bash run.sh $cmd" >"$logs/$cmd.log" 2>&1; then
        rc=0
    else
        rc=$?
    fi
    echo "[fresh-check] bash run.sh $cmd: exit $rc after $(($(date +%s) - t0)) s" >&2
    tail -n 5 "$logs/$cmd.log" >&2
    [ "$rc" -eq 0 ] || status=1
done
exit "$status"
