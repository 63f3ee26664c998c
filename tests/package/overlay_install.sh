#!/bin/sh
# Installs, reinstalls, removes and purges a tnr .deb with dpkg as on a robot, but in an overlay of
# this machine's root inside a private mount namespace: every write goes to SCRATCH/upper, the
# real root is never touched, and the mounts vanish with the namespace. A network namespace of
# its own too, so the postinst's sysctl cannot raise this machine's net.core.rmem_max (only the
# initial namespace has it). Prints one `key=value` line per fact the package test checks
# (test_deb.cpp). Exit 77: no overlay here (no root, no unshare, or a kernel or container that
# refuses the namespaces or the mounts).
#   overlay_install.sh DEB SCRATCH PCAP
set -eu
deb=$1 scratch=$2 pcap=$3
[ "$(id -u)" = 0 ] && command -v unshare >/dev/null && unshare --mount --net true 2>/dev/null || exit 77
mkdir -p "$scratch/upper" "$scratch/work" "$scratch/root"
cp "$(dirname "$0")/overlay_steps.sh" "$scratch/steps.sh"
exec unshare --mount --net --propagation private sh -eu -c '
  s=$1
  mount -t overlay overlay -o "lowerdir=/,upperdir=$s/upper,workdir=$s/work" "$s/root" 2>/dev/null || exit 77
  mount -t proc proc "$s/root/proc" && mount --bind /dev "$s/root/dev" || exit 77
  mkdir -p "$s/root/tnr-test" && cp "$2" "$s/root/tnr-test/tnr.deb" && cp "$3" "$s/root/tnr-test/capture.pcap"
  cp "$s/steps.sh" "$s/root/tnr-test/steps.sh"
  exec chroot "$s/root" sh -eu /tnr-test/steps.sh
' sh "$scratch" "$deb" "$pcap"
