#!/usr/bin/env bash
# Creates everything DDS Security needs for one bench in DIR, with openssl:
#   identity_ca.pem/.key     the identity CA (ECDSA P-256, self-signed), which signs every certificate
#   permissions_ca.pem/.key  the permissions CA, which signs the governance and every permissions file
#   NAME.pem/.key            one certificate per service, subject CN=lunar-NAME,O=ORG, signed by the
#                            identity CA (NAME: bench monitor plant imu guidance can-bridge)
#   governance.xml/.p7s      the domain's rules (every domain of the bench, 0-232): no unauthenticated
#                            participant, join access control, endpoint discovery (SEDP) and
#                            liveliness encrypted, every topic's data and metadata encrypted
#                            (each submessage authenticated too), no RTPS-message protection (below),
#                            read and write access control
#                            on every topic. Participant announcements (SPDP) and the authentication
#                            handshake stay in the clear, as DDS Security has them: a stranger sees
#                            that participants exist (names, GUIDs), not their topics or data.
#   permissions-NAME.xml/.p7s  what NAME may publish and subscribe (default: deny)
# The services read them with --secure DIR (lunar/dds/participant.hpp names the files).
#
#   deploy/security/make-security.sh DIR [--org ORG] [--deny NAME:TOPIC]... [--only NAME]...
#     --org ORG         the certificates' organisation (default "Lunar HIL bench"); a second run with
#                       another DIR makes another, unrelated, pair of CAs
#     --deny NAME:TOPIC leave TOPIC out of NAME's publications and subscriptions (tests)
#     --only NAME       certificates and permissions for these names only (default: every service);
#                       a NAME outside the services' list gets no topic at all
# Exit 2 with one line on bad arguments; 3 when openssl fails.
set -euo pipefail

SERVICES=(bench monitor plant imu guidance can-bridge)
usage() {
  echo "make-security.sh: $1 (usage: make-security.sh DIR [--org ORG] [--deny NAME:TOPIC]... [--only NAME]...)" >&2
  exit 2
}
[ $# -ge 1 ] || usage "DIR is missing"
DIR=$1
shift
ORG="Lunar HIL bench"
DENY=()
ONLY=()
while [ $# -gt 0 ]; do
  case $1 in
    --org) [ $# -ge 2 ] || usage "--org needs a value"; ORG=$2; shift 2 ;;
    --deny)
      [ $# -ge 2 ] && [[ $2 == *:* ]] || usage "--deny needs NAME:TOPIC"
      DENY+=("$2"); shift 2 ;;
    --only) [ $# -ge 2 ] || usage "--only needs a name"; ONLY+=("$2"); shift 2 ;;
    *) usage "unknown argument $1" ;;
  esac
done
[[ $ORG =~ ^[A-Za-z0-9\ ._-]+$ ]] || usage "--org = $ORG: letters, digits, space, . _ - only"
for name in "${ONLY[@]+"${ONLY[@]}"}"; do
  [[ $name =~ ^[a-z0-9-]+$ ]] || usage "--only $name: lower-case letters, digits and - only"
done
mkdir -p "$DIR" || usage "DIR = $DIR: cannot create it"
[ -w "$DIR" ] || usage "DIR = $DIR: not writable"
command -v openssl > /dev/null || { echo "make-security.sh: openssl is not installed (deploy/setup.sh)" >&2; exit 3; }
[ ${#ONLY[@]} -gt 0 ] || ONLY=("${SERVICES[@]}")

# What each service publishes and subscribes (its writers and readers in services/ and hil/;
# every one writes its heartbeat and reads the bench's control).
T=lunar
pubs() {
  case $1 in
    bench) echo "$T/BenchControl $T/HandoverState" ;;
    monitor) echo "$T/BenchControl $T/Heartbeat" ;;
    plant) echo "$T/SimClock $T/TruthState $T/progress/TruthState $T/replay/TruthState $T/TouchdownReport $T/Heartbeat" ;;
    imu) echo "$T/ImuSample $T/AltimeterSample $T/VelocimeterSample $T/Heartbeat" ;;
    guidance) echo "$T/ThrustCommand $T/NavState $T/GuidanceStatus $T/progress/GuidanceStatus $T/Heartbeat" ;;
    can-bridge) echo "$T/ThrustCommand $T/NavState $T/GuidanceStatus $T/progress/GuidanceStatus $T/CanBridgeStats $T/Heartbeat" ;;
  esac
}
subs() {
  case $1 in
    bench) echo "$T/Heartbeat $T/TouchdownReport $T/progress/TruthState $T/progress/GuidanceStatus" ;;
    monitor)
      echo "$T/SimClock $T/TruthState $T/ImuSample $T/AltimeterSample $T/VelocimeterSample $T/ThrustCommand" \
        "$T/NavState $T/GuidanceStatus $T/TouchdownReport $T/BenchControl $T/HandoverState $T/Heartbeat $T/CanBridgeStats" ;;
    plant) echo "$T/ThrustCommand $T/ImuSample $T/BenchControl" ;;
    imu) echo "$T/TruthState $T/replay/TruthState $T/BenchControl" ;;
    guidance | can-bridge) echo "$T/ImuSample $T/AltimeterSample $T/VelocimeterSample $T/HandoverState $T/BenchControl" ;;
  esac
}
# Every --deny names a service and one of its topics (a typo would deny nothing).
for d in "${DENY[@]+"${DENY[@]}"}"; do
  name=${d%%:*}
  topic=${d#*:}
  [[ " ${SERVICES[*]} " == *" $name "* ]] || usage "--deny $d: $name is not a service (${SERVICES[*]})"
  [[ " $(pubs "$name") $(subs "$name") " == *" $topic "* ]] ||
    usage "--deny $d: $topic is not a topic of $name ($(pubs "$name") $(subs "$name"))"
done
denied() {
  local d
  for d in "${DENY[@]+"${DENY[@]}"}"; do
    [ "$d" = "$1:$2" ] && return 0
  done
  return 1
}
topics_xml() {  # NAME publish|subscribe LIST...
  local name=$1 kind=$2 t out=""
  shift 2
  for t in "$@"; do
    denied "$name" "$t" || out+="            <topic>$t</topic>"$'\n'
  done
  [ -n "$out" ] && printf '        <%s>\n          <topics>\n%s          </topics>\n        </%s>\n' "$kind" "$out" "$kind"
  return 0
}

ossl() {
  if ! out=$(openssl "$@" 2>&1); then
    echo "make-security.sh: openssl $1 failed: $out" >&2
    exit 3
  fi
}

cd "$DIR"
umask 077
# The two CAs.
for ca in identity permissions; do
  ossl ecparam -name prime256v1 -genkey -noout -out "${ca}_ca.key"
  ossl req -x509 -new -key "${ca}_ca.key" -sha256 -days 3650 -out "${ca}_ca.pem" \
    -subj "/O=$ORG/CN=lunar $ca CA" -addext "basicConstraints=critical,CA:TRUE" \
    -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature"
done

# The governance: one rule for every domain of the bench. No rtps_protection: Debian's Fast DDS 2.9.1
# (built with statistics and assertions) encodes a protected RTPS message without keeping room for
# the statistics submessage it then appends (RTPSMessageGroup::send, "TODO Control message size if
# it will be encrypted"), and a nearly full message aborts the sender: the flight computer died so in
# a fresh-clone CI run (add_statistics_submessage: Assertion `msg->max_size >= msg->length +
# statistics_submessage_length' failed). Every submessage is still encrypted and authenticated by
# the discovery, liveliness, metadata and data protection.
cat > governance.xml <<'XML'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
ossl smime -sign -text -in governance.xml -out governance.p7s -signer permissions_ca.pem -inkey permissions_ca.key

# One certificate and one permissions file per service.
not_before=$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d '+3649 days' +%Y-%m-%dT%H:%M:%S)
for name in "${ONLY[@]}"; do
  ossl ecparam -name prime256v1 -genkey -noout -out "$name.key"
  ossl req -new -key "$name.key" -sha256 -out "$name.csr" -subj "/O=$ORG/CN=lunar-$name"
  ossl x509 -req -in "$name.csr" -CA identity_ca.pem -CAkey identity_ca.key -CAcreateserial -sha256 -days 3650 \
    -out "$name.pem" -extfile <(printf 'basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n')
  rm -f "$name.csr"
  # The subject as Fast DDS compares it (RFC 2253: the last field first).
  subject=$(openssl x509 -in "$name.pem" -noout -subject -nameopt RFC2253) ||
    { echo "make-security.sh: openssl x509 -subject failed on $name.pem" >&2; exit 3; }
  subject=${subject#subject=}
  {
    cat <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="lunar-$name">
      <subject_name>$subject</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
XML
    # shellcheck disable=SC2046
    topics_xml "$name" publish $(pubs "$name")
    # shellcheck disable=SC2046
    topics_xml "$name" subscribe $(subs "$name")
    cat <<XML
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  } > "permissions-$name.xml"
  ossl smime -sign -text -in "permissions-$name.xml" -out "permissions-$name.p7s" -signer permissions_ca.pem \
    -inkey permissions_ca.key
done
rm -f identity_ca.srl
echo "make-security.sh: $DIR: CAs, governance and ${#ONLY[@]} identities (${ONLY[*]})"
