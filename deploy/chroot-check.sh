#!/usr/bin/env bash
# Acceptance check of the packages on a fresh Debian 12 (docs/deployment.md):
#   debootstrap --variant=minbase bookworm /tmp/cdemo-chroot http://deb.debian.org/debian
#   deploy/package.sh && deploy/chroot-check.sh /tmp/cdemo-chroot build/package
# Installs the .deb files with apt-get in the chroot, makes identities with the
# installed make-certs.sh, then runs the store and a robot from the units' ExecStart
# lines (systemd does not run in a chroot) with only installed files, on loopback
# (--participant-profile cdemo_loopback appended: the packaged cdemo_lan would
# multicast on the host's network) and checks that they discover each other,
# `corrections_store status`, and that a robot identity cannot retract (a teacher can). Needs root. Leaves the chroot's /proc mounted while
# running, unmounts it at the end.
set -euo pipefail
root=${1:?chroot folder}
debs=${2:-build/package}
domain=${CDEMO_CHECK_DOMAIN:-223}
mountpoint -q "$root/proc" || mount -t proc proc "$root/proc"
trap 'umount "$root/proc" 2>/dev/null || true' EXIT
rm -rf "$root/tmp/debs" && mkdir -p "$root/tmp/debs"
cp "$debs"/cdemo-*.deb "$root/tmp/debs/"
chroot "$root" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
chroot "$root" bash -c 'cd /tmp/debs && DEBIAN_FRONTEND=noninteractive \
  apt-get install -y -qq ./cdemo-*.deb' >/dev/null
# %i of robot_agent@1, and the loopback profile for this one-host check.
exec_start() {
  sed -n 's/^ExecStart=//p' "$root/usr/lib/systemd/system/$1" | sed "s/%i/1/g"
}
store_cmd="$(exec_start corrections_store.service) --participant-profile cdemo_loopback --domain $domain"
robot_cmd="$(exec_start robot_agent@.service) --participant-profile cdemo_loopback --domain $domain --trials 1"
chroot "$root" bash -s <<SCRIPT
set -euo pipefail
rm -rf /root/pki /etc/cdemo/security/* /var/lib/cdemo/*
/usr/share/cdemo/security/make-certs.sh /root/pki store robot-1 teacher-ops >/dev/null
cp -r /root/pki/store /etc/cdemo/security/store
cp -r /root/pki/robot-1 /etc/cdemo/security/robot
chgrp -R cdemo /etc/cdemo/security
runuser -u cdemo -- $store_cmd >/tmp/store.log 2>&1 &
store=\$!
trap 'kill \$store 2>/dev/null; wait \$store 2>/dev/null || true' EXIT
for _ in \$(seq 100); do grep -q "serving on DDS" /tmp/store.log && break; sleep 0.1; done
cd /var/lib/cdemo
corrections_store --db /var/lib/cdemo/corrections.db --domain $domain \
  --participant-profile cdemo_loopback --security-dir /root/pki/teacher-ops \
  import /usr/share/cdemo/examples/corrections.json | tail -1
# Retract is teacher-only: a robot identity cannot, a teacher can.
cli=(corrections_store --db /var/lib/cdemo/corrections.db --domain $domain
  --participant-profile cdemo_loopback)
if "\${cli[@]}" --security-dir /root/pki/robot-1 retract 1 >/dev/null 2>/tmp/robot_retract.err; then
  echo "chroot-check: a robot identity retracted a correction" >&2
  exit 1
fi
grep -q "cdemo/teacher_command" /tmp/robot_retract.err
"\${cli[@]}" --security-dir /root/pki/teacher-ops retract 1 | tail -1
corrections_store --domain $domain --participant-profile cdemo_loopback \
  --security-dir /root/pki/teacher-ops status --timeout 10
runuser -u cdemo -- $robot_cmd >/tmp/robot.out 2>/tmp/robot.err
grep "correction set at revision\|QoS profiles\|no corrections store" /tmp/robot.err || true
grep -q "correction set at revision [1-9]" /tmp/robot.err
tail -2 /tmp/robot.out
echo "chroot-check: robot and store discovered each other from installed files only"
SCRIPT
