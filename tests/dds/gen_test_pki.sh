#!/bin/bash
# Generates a throw-away DDS-Security PKI for tests and for trying the secure mode
# (host/dds/SECURITY.md): an identity CA, a permissions CA, identities signed by the identity
# CA, and the governance and permissions documents S/MIME-signed by the permissions CA. Private
# keys are written to OUT_DIR only: never commit them, never use them on a robot. Two runs make
# two unrelated PKIs with the same subject names (the test's impostor is the second one's
# operator).
#   tests/dds/gen_test_pki.sh OUT_DIR
# Identities (subject CN=<name>,O=plantar,C=DE):
#   plantard  - the daemon: publishes and subscribes rt/plantar/*
#   operator  - a controller on the robot's network: publishes and subscribes rt/plantar/*
#   observer  - subscribes rt/plantar/* only (may not command)
set -euo pipefail
out=${1:?usage: $0 OUT_DIR}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
cd "$out"
umask 077  # the keys are readable by their owner only
days=30

key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$1" 2>/dev/null; }

ca() {  # name, common name
  key "$1_key.pem"
  openssl req -x509 -new -key "$1_key.pem" -sha256 -days $days -subj "/C=DE/O=plantar/CN=$2" \
    -out "$1_cert.pem"
}

identity() {  # name, ca
  key "$1_key.pem"
  openssl req -new -key "$1_key.pem" -subj "/C=DE/O=plantar/CN=$1" -out "$1.csr"
  openssl x509 -req -in "$1.csr" -CA "$2_cert.pem" -CAkey "$2_key.pem" -CAcreateserial -sha256 \
    -days $days -out "$1_cert.pem" 2>/dev/null
  rm -f "$1.csr"
}

ca identity_ca "plantar test identity CA"
ca permissions_ca "plantar test permissions CA"
for name in plantard operator observer; do identity "$name" identity_ca; done

sign() {  # xml in, p7s out: S/MIME signed by the permissions CA, as DDS-Security requires
  openssl smime -sign -text -in "$1" -out "$2" -signer permissions_ca_cert.pem \
    -inkey permissions_ca_key.pem
}
cp "$here/governance.xml" governance.xml
sign governance.xml governance.p7s

not_before=$(date -u +%Y-%m-%dT%H:%M:%S -d '-1 day')
not_after=$(date -u +%Y-%m-%dT%H:%M:%S -d "+$days days")
grant() {  # name, what it may do (publish, subscribe)
  echo "    <grant name=\"$1\">"
  echo "      <subject_name>CN=$1,O=plantar,C=DE</subject_name>"
  echo "      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>"
  echo "      <allow_rule>"
  echo "        <domains><id_range><min>0</min><max>230</max></id_range></domains>"
  for what in "${@:2}"; do
    echo "        <$what><topics><topic>rt/plantar/*</topic></topics></$what>"
  done
  echo "      </allow_rule>"
  echo "      <default>DENY</default>"
  echo "    </grant>"
}
{
  echo '<?xml version="1.0" encoding="UTF-8"?>'
  echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"'
  echo '     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">'
  echo '  <permissions>'
  grant plantard publish subscribe
  grant operator publish subscribe
  grant observer subscribe
  echo '  </permissions>'
  echo '</dds>'
} > permissions.xml
sign permissions.xml permissions.p7s
rm -f ./*.srl
echo "DDS-Security test PKI in $out"
