# Two gaitoptd replicas sharing one PostgreSQL 15 database as their durable job queue, and the
# end-to-end client that checks they act as one service (docker/e2e-replicas.sh):
#   export GAITOPT_PG_PASSWORD=$(od -An -tx1 -N16 /dev/urandom | tr -d ' \n')
#   docker compose -p gaitopt-replicas -f docker/compose.replicas.yaml up -d postgres gaitoptd-a gaitoptd-b
#   docker compose -p gaitopt-replicas -f docker/compose.replicas.yaml run --rm --no-deps e2e
# A file of its own rather than a profile in compose.yaml: Debian 12's podman-compose (1.0.3)
# ignores `profiles:` and would start these services with the single-server ones. Its own
# project name also keeps its volumes apart from compose.yaml's.
# GAITOPT_PG_PASSWORD (URL-safe characters: it goes into the URI) is gaitopt's database
# password; it is set into the cluster at the database's first start. GAITOPT_IMAGE and
# GAITOPT_POSTGRES_IMAGE pick the images (docker/Dockerfile, docker/postgres.Dockerfile).
version: "3.8"

x-gaitoptd: &gaitoptd
  image: ${GAITOPT_IMAGE:-localhost/gaitopt:latest}
  # Start order only: --db-wait rides out the database's first start (initdb).
  depends_on: [postgres]
  # The jobs live in PostgreSQL; the tmpfs stands in for the image's SQLite volume, so that no
  # anonymous volume is left behind (podman-compose down does not remove those).
  tmpfs: [/var/lib/gaitopt/db]
  networks: [replicas]

services:
  postgres:
    image: ${GAITOPT_POSTGRES_IMAGE:-localhost/gaitopt-postgres:15}
    environment:
      GAITOPT_PG_PASSWORD: ${GAITOPT_PG_PASSWORD:?set GAITOPT_PG_PASSWORD}
    volumes:
      - pgdata:/var/lib/postgresql/data
    # No ports: only the replicas on the compose network reach it.
    networks: [replicas]

  # One solver thread each (two cores here), so that each replica has a job of its own to run;
  # no DDS: compose.yaml's run covers it, and this file is about the shared queue.
  gaitoptd-a:
    <<: *gaitoptd
    command: ["--db", "postgresql://gaitopt:${GAITOPT_PG_PASSWORD:?set GAITOPT_PG_PASSWORD}@postgres/gaitopt",
              "--db-wait", "120", "--server-id", "gaitoptd-a", "--workers", "1",
              "--lease", "10", "--shutdown", "cancel", "--no-dds"]
    ports:
      - "127.0.0.1:${GAITOPT_A_HOST_PORT:-8081}:8080"

  gaitoptd-b:
    <<: *gaitoptd
    command: ["--db", "postgresql://gaitopt:${GAITOPT_PG_PASSWORD:?set GAITOPT_PG_PASSWORD}@postgres/gaitopt",
              "--db-wait", "120", "--server-id", "gaitoptd-b", "--workers", "1",
              "--lease", "10", "--shutdown", "cancel", "--no-dds"]
    ports:
      - "127.0.0.1:${GAITOPT_B_HOST_PORT:-8082}:8080"

  e2e:
    image: ${GAITOPT_IMAGE:-localhost/gaitopt:latest}
    entrypoint: ["/bin/sh", "/e2e/e2e-replicas.sh"]
    environment:
      GAITOPT_SERVER_A: http://gaitoptd-a:8080
      GAITOPT_SERVER_B: http://gaitoptd-b:8080
    volumes:
      - ./e2e-replicas.sh:/e2e/e2e-replicas.sh:ro
    networks: [replicas]

volumes:
  pgdata:

networks:
  replicas:
