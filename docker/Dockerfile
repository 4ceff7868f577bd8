# rbplan-server image (docs/CONTAINER.md). From the repository root:
#
#   docker build -f docker/Dockerfile -t rbplan .
#   podman build --format docker --pull=never --network=host -f docker/Dockerfile -t rbplan .
#
# (podman: --format docker keeps the HEALTHCHECK, which the OCI format cannot
# hold; --pull=never and --network=host are what this project's build machine
# needs, with a locally built debian:bookworm-slim.)
#
# Stage 1 builds Release with tests and benchmarks off; stage 2 is
# debian:bookworm-slim with only the shared libraries the programs link.

ARG BASE_IMAGE=docker.io/library/debian:bookworm-slim

# --- build ------------------------------------------------------------------
FROM ${BASE_IMAGE} AS build
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
# The -dev packages first, from the one list the host build uses too (its
# build-only part: no test, client or plot packages), so this layer stays
# cached while the sources change.
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN bash scripts/install-deps.sh --build-only && rm -rf /var/lib/apt/lists/*
COPY . .
# Parallel compile jobs (the build machine has 2 cores, shared).
ARG RBPLAN_JOBS=2
RUN RBPLAN_JOBS=${RBPLAN_JOBS} bash docker/build-stage.sh /src /build /out

# --- runtime ----------------------------------------------------------------
FROM ${BASE_IMAGE}
ENV DEBIAN_FRONTEND=noninteractive
# The runtime packages the build stage found (ldd + dpkg -S on the programs),
# e.g. libgrpc++1.51 libgrpc29 libprotobuf32 libabsl20220623
# libprometheus-cpp-core1.0 libprometheus-cpp-pull1.0 libc-ares2 libre2-9 libssl3.
COPY --from=build /out/runtime-packages.txt /usr/share/rbplan/runtime-packages.txt
RUN apt-get update -qq \
 && xargs -a /usr/share/rbplan/runtime-packages.txt \
      apt-get install -y -qq --no-install-recommends >/dev/null \
 && apt-get clean \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin /var/log/apt /var/log/dpkg.log
COPY --from=build /out/bin/ /usr/local/bin/
COPY docker/entrypoint.sh /usr/local/bin/rbplan-entrypoint
COPY docker/healthcheck.sh /usr/local/bin/rbplan-healthcheck
# Fail the build, not the first start, if a library is missing; and a user
# with no shell, no home and no password to run as.
RUN chmod 0755 /usr/local/bin/rbplan-entrypoint /usr/local/bin/rbplan-healthcheck \
 && if ldd /usr/local/bin/rbplan* 2>&1 | grep 'not found'; then exit 1; fi \
 && groupadd --system --gid 10001 rbplan \
 && useradd --system --uid 10001 --gid 10001 --no-create-home --home-dir /nonexistent \
      --shell /usr/sbin/nologin rbplan \
 && install -d -o 10001 -g 10001 -m 0750 /var/lib/rbplan

# Numeric, so that runAsNonRoot-style checks can verify it.
USER 10001:10001
# Working directory for anything the server keeps on disk (e.g. a SQLite
# session store): mount a volume here to keep it.
WORKDIR /var/lib/rbplan
ENV RBPLAN_PORT=50051
# gRPC, and Prometheus /metrics (--metrics_port).
EXPOSE 50051 9464
# Generous start period: the probe runs every 10 s, one call of at most 2 s.
HEALTHCHECK --interval=10s --timeout=5s --start-period=20s --retries=3 \
  CMD ["rbplan-healthcheck"]
STOPSIGNAL SIGTERM
ENTRYPOINT ["rbplan-entrypoint"]
LABEL org.opencontainers.image.title="rbplan" \
      org.opencontainers.image.description="rbplan-server: RB-POMCPOW planning service over gRPC"
