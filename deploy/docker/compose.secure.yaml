# DDS Security for the compose deployment (issue 20): every service
# authenticates with its own identity from a PKI made by
# `rockex security init` (deploy/README.md, "Security"), mounted read-only
# at /etc/rockex/security; each service picks its identity there by its
# program and ROCKEX_RIG (rig1/optimizer, compute/model_server, ...), the
# health probes (`rockex topics` / `rockex echo`) the read-only observer.
#
#   rockex security init --out /srv/rockex-pki --rigs rig1,rig2 --domain 0
#   sudo chown -R 10001 /srv/rockex-pki     # the image's rockex user reads the keys (0600)
#   cd deploy/docker
#   ROCKEX_SECURITY_DIR=/srv/rockex-pki ROCKEX_MODELS_DIR=/abs/models ROCKEX_MODEL=m.pb \
#     docker-compose -f compose.yaml -f compose.secure.yaml up -d --build
#
# Several hosts: compose.unicast.yaml alone is secure (it mounts the same
# PKI directory); give each host only
# the identities it runs (deploy/README.md says which directories).
# The governance must cover ROCKEX_DOMAIN (init --domain), 0..230.

x-security-env: &security-env
  ROCKEX_SECURITY: /etc/rockex/security

x-security-volume: &security-volume ${ROCKEX_SECURITY_DIR:?set ROCKEX_SECURITY_DIR to the PKI directory of rockex security init}:/etc/rockex/security:ro

services:
  compute:
    environment: *security-env
    volumes:
      - *security-volume
  rig1-mocap_bridge:
    environment: *security-env
    volumes:
      - *security-volume
  rig1-rig_sim:
    environment: *security-env
    volumes:
      - *security-volume
  rig1-arm_driver:
    environment: *security-env
    volumes:
      - *security-volume
  rig1-estimator:
    environment: *security-env
    volumes:
      - *security-volume
  rig1-optimizer:
    environment: *security-env
    volumes:
      - *security-volume
  rig1-recorder:
    environment: *security-env
    volumes:
      - *security-volume
  rig2-mocap_bridge:
    environment: *security-env
    volumes:
      - *security-volume
  rig2-rig_sim:
    environment: *security-env
    volumes:
      - *security-volume
  rig2-arm_driver:
    environment: *security-env
    volumes:
      - *security-volume
  rig2-estimator:
    environment: *security-env
    volumes:
      - *security-volume
  rig2-optimizer:
    environment: *security-env
    volumes:
      - *security-volume
  rig2-recorder:
    environment: *security-env
    volumes:
      - *security-volume
