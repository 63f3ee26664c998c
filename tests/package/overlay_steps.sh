#!/bin/sh
# Run by overlay_install.sh inside the overlay root: dpkg's whole path through the package's
# maintainer scripts, printing what it left (`key=value`, one a line).
set -eu
export DEBIAN_FRONTEND=noninteractive
# man-db's trigger (index the man page) is most of dpkg's time here and no part of tnr's scripts.
rm -f /var/lib/man-db/auto-update
dpkg -i /tnr-test/tnr.deb >/dev/null
echo "passwd=$(getent passwd tnr | cut -d: -f6,7)"
echo "group=$(getent group tnr | cut -d: -f1)"
for d in /var/lib/tnr /var/lib/tnr/maps /var/lib/tnr/teach /var/lib/tnr/runs /run/tnr; do
  echo "dir $d=$(stat -c '%U:%G %a' "$d")"
done

# Without TNR_CONFIG_DIR the installed tnr reads /etc/tnr: a key added there is refused, naming it.
cp /etc/tnr/hdl32e.yaml /tnr-test/hdl32e.yaml
echo "bogus_key: 1" >>/etc/tnr/hdl32e.yaml
echo "decode with a bad /etc/tnr=$(env -u TNR_CONFIG_DIR tnr decode /tnr-test/capture.pcap --out /tnr-test/scans 2>&1 >/dev/null || true)"
cp /tnr-test/hdl32e.yaml /etc/tnr/hdl32e.yaml

# An operator's edits: a conffile and a folder's mode. Installing again runs the scripts again.
echo "# an operator's line" >>/etc/tnr/tnr.env
chmod 0770 /var/lib/tnr/maps
dpkg -i /tnr-test/tnr.deb >/dev/null
echo "tnr.env after reinstall=$(tail -n 1 /etc/tnr/tnr.env)"
echo "maps mode after reinstall=$(stat -c '%a' /var/lib/tnr/maps)"

touch /var/lib/tnr/maps/route.tnrmap
dpkg -r tnr >/dev/null
echo "removed: binary=$(command -v tnr || echo none)"
echo "removed: etc=$(ls /etc/tnr | tr '\n' ' ')"
dpkg -P tnr >/dev/null
echo "purged: etc=$(ls -d /etc/tnr 2>/dev/null || echo none)"
echo "purged: maps=$(ls /var/lib/tnr/maps | tr '\n' ' ')"
rm /var/lib/tnr/maps/route.tnrmap
dpkg -i /tnr-test/tnr.deb >/dev/null
dpkg -P tnr >/dev/null
echo "purged empty: state=$(ls -d /var/lib/tnr 2>/dev/null || echo none)"
