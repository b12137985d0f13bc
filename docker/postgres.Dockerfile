# PostgreSQL 15 from Debian 12's own packages, the shared database of
# docker/compose.replicas.yaml. Made from a Debian base rather than pulled as an image, since
# make test-containers may have no registry (it uses the localhost/debian:bookworm it made with
# debootstrap). Build from the docker/ folder:
#   docker build -f docker/postgres.Dockerfile -t localhost/gaitopt-postgres:15 docker
# The cluster is made at the container's first start, in its volume (postgres-entrypoint.sh).
ARG BASE_IMAGE=debian:bookworm
FROM ${BASE_IMAGE}
ARG DEBIAN_FRONTEND=noninteractive
# postgresql-common first, told not to make the package's own cluster: the image would carry
# one with no gaitopt role and outside the volume.
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends postgresql-common \
 && sed -ri 's/^#?[[:space:]]*create_main_cluster[[:space:]]*=.*/create_main_cluster = false/' \
      /etc/postgresql-common/createcluster.conf \
 && apt-get install -y -q --no-install-recommends postgresql-15 \
 && rm -rf /var/lib/apt/lists/*
COPY postgres-entrypoint.sh /usr/local/bin/gaitopt-postgres-entrypoint
# The volume's mount point owned by postgres, so that a new volume is too; the socket folder
# for the superuser's local (peer) logins.
RUN mkdir -p /var/lib/postgresql/data /var/run/postgresql \
 && chown postgres:postgres /var/lib/postgresql/data /var/run/postgresql \
 && chmod 0700 /var/lib/postgresql/data
USER postgres
ENV PGDATA=/var/lib/postgresql/data/pgdata
VOLUME /var/lib/postgresql/data
EXPOSE 5432
# SIGINT is PostgreSQL's fast shutdown; the default SIGTERM waits for every client to leave.
STOPSIGNAL SIGINT
ENTRYPOINT ["/bin/sh", "/usr/local/bin/gaitopt-postgres-entrypoint"]
