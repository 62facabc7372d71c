<?xml version="1.0" encoding="UTF-8"?>
<!-- The loopback configuration (cyclonedds-loopback.xml: loopback only, no multicast, unicast
     discovery) with DDS-Security (host/dds/SECURITY.md): PKI authentication, signed governance
     and permissions, encryption. Which identity a process uses comes from the environment:
       PLANTAR_DDS_SECURITY_DIR  the PKI (tests: tests/dds/gen_test_pki.sh writes one)
       PLANTAR_DDS_IDENTITY      the identity's file stem there (plantard, operator, ...)
       PLANTAR_DDS_SECURITY_LIB  the plugins' directory (default: Debian 12's, package
                                 libddsc0debian, which ships them outside the linker's path) -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="127.0.0.1"/>
      </Peers>
    </Discovery>
    <Security>
      <Authentication>
        <Library path="${PLANTAR_DDS_SECURITY_LIB:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_auth.so"
                 initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:${PLANTAR_DDS_SECURITY_DIR}/identity_ca_cert.pem</IdentityCA>
        <IdentityCertificate>file:${PLANTAR_DDS_SECURITY_DIR}/${PLANTAR_DDS_IDENTITY}_cert.pem</IdentityCertificate>
        <PrivateKey>file:${PLANTAR_DDS_SECURITY_DIR}/${PLANTAR_DDS_IDENTITY}_key.pem</PrivateKey>
      </Authentication>
      <AccessControl>
        <Library path="${PLANTAR_DDS_SECURITY_LIB:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_ac.so"
                 initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:${PLANTAR_DDS_SECURITY_DIR}/permissions_ca_cert.pem</PermissionsCA>
        <Governance>file:${PLANTAR_DDS_SECURITY_DIR}/governance.p7s</Governance>
        <Permissions>file:${PLANTAR_DDS_SECURITY_DIR}/permissions.p7s</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path="${PLANTAR_DDS_SECURITY_LIB:-/usr/lib/x86_64-linux-gnu/libddsc0debian}/libdds_security_crypto.so"
                 initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
    </Security>
  </Domain>
</CycloneDDS>
