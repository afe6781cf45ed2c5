#!/bin/sh
# Boots systemd as the init of a host of an installed site, for the namespace tests
# (tests/site/site_test.py boot). Run as: unshare --pid --fork --mount --uts --mount-proc
# tests/site/boot.sh PREFIX, inside the host's network namespace.
#
# This systemd sees only the units `amdtdc site install --prefix PREFIX` wrote: the machine's
# own units and generators are hidden under empty folders (this mount namespace only), with
# stub targets for the ones every service depends on. Services' output goes to this script's
# standard output. Stop it with SIGKILL: the kernel then ends every process of the namespace.
set -e
PREFIX=$1
mount --make-rprivate /
mount -t tmpfs tmpfs /run
units=/usr/lib/systemd/system
mount -t tmpfs tmpfs "$units"
for t in sysinit basic network network-online multi-user shutdown local-fs sockets timers \
         paths slices; do
  printf '[Unit]\nDescription=%s (amdtdc boot test stub)\n' "$t" > "$units/$t.target"
done
mount -t tmpfs tmpfs /usr/lib/systemd/system-generators
mount -t tmpfs tmpfs /etc/systemd/system
cp -a "$PREFIX/etc/systemd/system/." /etc/systemd/system/
hostname "amdtdc-boot-$(basename "$PREFIX")"
exec /lib/systemd/systemd --system --unit=amdtdc.target --log-target=console \
  --log-level=notice --default-standard-output=inherit --default-standard-error=inherit
