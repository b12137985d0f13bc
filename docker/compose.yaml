# gaitopt end to end in containers on one network: the server, a DDS listener standing in for a
# robot controller, and the end-to-end client (docker/e2e.sh). DDS between the containers runs
# over UDP with the image's docker/dds-network.xml profile.
#   docker compose -f docker/compose.yaml up -d gaitoptd listener
#   docker compose -f docker/compose.yaml run --rm e2e submit     (then: e2e verify)
# podman-compose takes the same file (make test-containers). GAITOPT_IMAGE picks the image.
version: "3.8"

x-dds: &dds
  FASTRTPS_DEFAULT_PROFILES_FILE: /usr/local/share/gaitopt/dds-network.xml

services:
  gaitoptd:
    image: ${GAITOPT_IMAGE:-localhost/gaitopt:latest}
    command: ["--workers", "2", "--shutdown", "cancel"]
    environment:
      <<: *dds
    volumes:
      - gaitopt-db:/var/lib/gaitopt/db
    ports:
      - "127.0.0.1:${GAITOPT_HOST_PORT:-8080}:8080"
    networks: [gaitopt]

  listener:
    image: ${GAITOPT_IMAGE:-localhost/gaitopt:latest}
    entrypoint: ["gaitopt-listen", "--events", "--out", "/var/lib/gaitopt/received"]
    environment:
      <<: *dds
    volumes:
      - received:/var/lib/gaitopt/received
    # The image's database volume, unused here: a tmpfs, so that no anonymous volume is left
    # behind (podman-compose down does not remove those).
    tmpfs: [/var/lib/gaitopt/db]
    networks: [gaitopt]

  e2e:
    image: ${GAITOPT_IMAGE:-localhost/gaitopt:latest}
    entrypoint: ["/bin/sh", "/e2e/e2e.sh"]
    environment:
      GAITOPT_SERVER: http://gaitoptd:8080
    volumes:
      - ./e2e.sh:/e2e/e2e.sh:ro
      - received:/var/lib/gaitopt/received:ro
      - e2e-state:/var/lib/gaitopt/e2e
    networks: [gaitopt]

volumes:
  gaitopt-db:
  received:
  e2e-state:

networks:
  gaitopt:
