#!/usr/bin/env bash
# Makes the DDS Security files of cdemo: a CA (kept, reused on later runs), and per
# identity a folder with what --security-dir reads:
#   ca.pem  identity.pem  identity.key  governance.p7s  permissions.p7s
# Usage: make-certs.sh OUTDIR NAME...
#   NAME: store[-TEAM] | robot-N | teacher-NAME (the role follows the name), e.g.
#   make-certs.sh /etc/cdemo/security store robot-1 robot-2 teacher-alice
# OUTDIR/ca/ca.key is the CA's private key: keep it off the robots (docs/security.md).
# Environment: CDEMO_CERT_DAYS (identity validity, default 730), CDEMO_CA_DAYS (3650),
#   CDEMO_PARTITIONS (DDS partitions these identities may use with --partition,
#   space-separated, wildcards allowed; default: none, only the default partition).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
if (($# < 2)); then
  sed -n '2,11p' "$0" >&2
  exit 2
fi
out=$1
shift
days=${CDEMO_CERT_DAYS:-730}
ca_days=${CDEMO_CA_DAYS:-3650}
governance_xml=${CDEMO_GOVERNANCE_XML:-$here/governance.xml}
mkdir -p "$out/ca"
umask 077

if [[ ! -f "$out/ca/ca.key" ]]; then
  openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -sha256 \
    -keyout "$out/ca/ca.key" -out "$out/ca/ca.pem" -days "$ca_days" \
    -subj "/C=XX/O=cdemo/CN=cdemo CA" 2>/dev/null
  echo "make-certs: new CA $out/ca/ca.pem"
fi
openssl smime -sign -in "$governance_xml" -text -out "$out/ca/governance.p7s" \
  -signer "$out/ca/ca.pem" -inkey "$out/ca/ca.key"

# The topics (after cdemo/) each role may publish; every role may subscribe to all.
# Supersede, retract and revert travel on teacher_command, which only teachers may publish:
# the store refuses them on correction_submit, the one a robot may publish (additions only).
topics_of() {
  case $1 in
    store | store-*) echo "corrections correction_reply catch_up_corrections store_status" ;;
    robot-*) echo "decision_request correction_submit catch_up robot_status world_truth trial_result ping" ;;
    teacher-*) echo "teacher_feedback correction_submit teacher_command catch_up pong" ;;
    *) return 1 ;;
  esac
}

partitions_xml() {  # the <partitions> element of a grant, when CDEMO_PARTITIONS is set
  local p
  [[ -n "${CDEMO_PARTITIONS:-}" ]] || return 0
  echo "          <partitions>"
  for p in $CDEMO_PARTITIONS; do echo "            <partition>$p</partition>"; done
  echo "          </partitions>"
}

permissions_xml() {  # name subject
  local not_before not_after topic
  not_before=$(date -u +%Y-%m-%dT%H:%M:%S)
  not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
  cat <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="cdemo_$1">
      <subject_name>$2</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
        <publish>
          <topics>
XML
  for topic in $(topics_of "$1"); do echo "            <topic>cdemo/$topic</topic>"; done
  echo "          </topics>"
  partitions_xml
  cat <<XML
        </publish>
        <subscribe>
          <topics><topic>cdemo/*</topic></topics>
XML
  partitions_xml
  cat <<XML
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
}

for name in "$@"; do
  if ! topics_of "$name" >/dev/null; then
    echo "make-certs: '$name' is not store[-TEAM], robot-N or teacher-NAME" >&2
    exit 2
  fi
  dir=$out/$name
  mkdir -p "$dir"
  openssl req -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -sha256 \
    -keyout "$dir/identity.key" -out "$dir/identity.csr" \
    -subj "/C=XX/O=cdemo/CN=$name" 2>/dev/null
  openssl x509 -req -sha256 -in "$dir/identity.csr" -CA "$out/ca/ca.pem" \
    -CAkey "$out/ca/ca.key" -CAcreateserial -out "$dir/identity.pem" -days "$days" 2>/dev/null
  rm -f "$dir/identity.csr"
  permissions_xml "$name" "CN=$name,O=cdemo,C=XX" >"$dir/permissions.xml"
  openssl smime -sign -in "$dir/permissions.xml" -text -out "$dir/permissions.p7s" \
    -signer "$out/ca/ca.pem" -inkey "$out/ca/ca.key"
  cp "$out/ca/ca.pem" "$out/ca/governance.p7s" "$dir/"
  chmod 0755 "$dir"
  chmod 0644 "$dir"/*.pem "$dir"/*.p7s "$dir"/*.xml
  chmod 0640 "$dir/identity.key"
  echo "make-certs: $dir"
done
