#!/bin/sh
# The entrypoint of docker/postgres.Dockerfile. At the first start (no cluster in $PGDATA) it
# makes one: initdb, the role gaitopt with the password GAITOPT_PG_PASSWORD (scram-sha-256)
# and the database gaitopt, owned by it. Then it runs postgres in the foreground, listening on
# the container's network. The superuser postgres has no password: it logs in only over the
# container's Unix socket, as the OS user postgres (peer).
# The password is read at the first start only; afterwards it lives in the cluster.
set -eu
bin=/usr/lib/postgresql/15/bin
data=${PGDATA:-/var/lib/postgresql/data/pgdata}

if [ ! -s "$data/PG_VERSION" ]; then
  : "${GAITOPT_PG_PASSWORD:?GAITOPT_PG_PASSWORD must be set for the first start}"
  # Made beside its place and renamed once complete, so that a first start interrupted half-way
  # is redone at the next start instead of leaving a cluster without the role.
  new=$data.new
  rm -rf "$new"
  "$bin/initdb" -D "$new" -U postgres -E UTF8 --locale=C.UTF-8 \
    --auth-local=peer --auth-host=scram-sha-256 >/dev/null
  # gaitopt's logins from the compose network (samenet: the subnets of the container's own
  # interfaces); the port is not published beyond it.
  echo "host gaitopt gaitopt samenet scram-sha-256" >>"$new/pg_hba.conf"
  # A first server on the Unix socket only: nobody can log in over TCP before the role exists.
  "$bin/pg_ctl" -D "$new" -o "-c listen_addresses=''" -w -s start
  "$bin/psql" -X -q -v ON_ERROR_STOP=1 -v pw="$GAITOPT_PG_PASSWORD" -d postgres <<'SQL'
CREATE ROLE gaitopt LOGIN PASSWORD :'pw';
CREATE DATABASE gaitopt OWNER gaitopt;
SQL
  "$bin/pg_ctl" -D "$new" -m fast -w -s stop
  mv "$new" "$data"
  echo "gaitopt-postgres: made the cluster in $data (role and database gaitopt)"
fi
exec "$bin/postgres" -D "$data" -c listen_addresses='*'
