# gaitopt's container image: gaitoptd with the gaitopt, gaitopt-listen and gaitopt-play clients,
# the bundled models and the example jobs. Multi-stage: a build stage with the -dev packages,
# and a runtime stage with only the shared libraries the programs load. Build from the
# repository root:
#   docker build -f docker/Dockerfile -t gaitopt .      (or: podman build ...)
# BASE_IMAGE: any Debian 12 image (default debian:bookworm; make test-containers makes
# localhost/debian:bookworm with debootstrap where no registry is reachable).
ARG BASE_IMAGE=debian:bookworm

FROM ${BASE_IMAGE} AS build
ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends \
      build-essential cmake pkg-config \
      libeigen3-dev liburdfdom-dev liburdfdom-headers-dev libsundials-dev \
      nlohmann-json3-dev libcli11-dev libcpp-httplib-dev libsqlite3-dev libpq-dev \
      libfastrtps-dev libfastcdr-dev fastddsgen \
 && rm -rf /var/lib/apt/lists/*
COPY . /src
# Portable binaries (no -march=native), no tests or benchmarks in the image.
RUN cmake -S /src -B /build -DCMAKE_BUILD_TYPE=Release -DGAITOPT_NATIVE=OFF \
      -DGAITOPT_BUILD_TESTS=OFF -DGAITOPT_BUILD_BENCH=OFF \
 && cmake --build /build -j"$(nproc)" \
 && cmake --install /build --prefix /opt/gaitopt --strip

FROM ${BASE_IMAGE} AS runtime
ARG DEBIAN_FRONTEND=noninteractive
# The shared libraries of the programs (ldd), curl for the health check.
RUN apt-get update -q \
 && apt-get install -y -q --no-install-recommends \
      libsundials-cvodes6 liburdfdom-model3.0 libconsole-bridge1.0 libtinyxml2-9 \
      libcpp-httplib0.11 libsqlite3-0 libpq5 libfastrtps2.9 libfastcdr1 libfoonathan-memory0.7.2 \
      curl ca-certificates \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /opt/gaitopt /usr/local
COPY docker/dds-network.xml /usr/local/share/gaitopt/dds-network.xml
RUN useradd --system --uid 10001 --home-dir /var/lib/gaitopt --create-home gaitopt \
 && mkdir -p /var/lib/gaitopt/db /var/lib/gaitopt/received /var/lib/gaitopt/e2e \
 && chown gaitopt:gaitopt /var/lib/gaitopt/db /var/lib/gaitopt/received /var/lib/gaitopt/e2e
USER gaitopt
WORKDIR /var/lib/gaitopt
VOLUME /var/lib/gaitopt/db
ENV GAITOPT_MODELS_DIR=/usr/local/share/gaitopt/models \
    GAITOPT_HOST=0.0.0.0 \
    GAITOPT_PORT=8080 \
    GAITOPT_DB=/var/lib/gaitopt/db/gaitopt.db
EXPOSE 8080
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD curl -fsS "http://127.0.0.1:${GAITOPT_PORT}/healthz" || exit 1
# Flags after the image name are gaitoptd's (`docker run IMAGE --workers 2`).
ENTRYPOINT ["gaitoptd"]
