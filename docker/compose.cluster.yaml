# Three rbplan-server replicas sharing their sessions through Redis, behind
# HAProxy, and the simulator client playing against the proxy
# (docs/CONTAINER.md, "Several replicas"). From the repository root:
#
#   docker compose -f docker/compose.cluster.yaml up --build   # builds both images
#   docker compose -f docker/compose.cluster.yaml down         # add -v to drop Redis' data
#
# podman: build the images first (podman-compose 1.0.3 cannot run this file:
# docs/CONTAINER.md, "With podman"):
#   podman build --format docker --pull=never --network=host -f docker/Dockerfile -t rbplan .
#   podman build --pull=never --network=host -f docker/Dockerfile.cluster-tools \
#     -t rbplan-cluster-tools docker
#
#                                     ┌► replica1 127.0.0.1:50061 ┐
#   client ─► proxy 127.0.0.1:50051 ──┼► replica2 127.0.0.1:50062 ┼─► redis 127.0.0.1:6379
#             (HAProxy, hash on       └► replica3 127.0.0.1:50063 ┘
#              x-rbplan-session)
#
# Host networking, as in docker/compose.yaml (podman without a bridge network
# on the project's build machine): every service listens on 127.0.0.1 only,
# and each needs its own port. So the host's 6379, 50051, 50061-50063 and
# 9471-9473 must be free (a Redis of the host's own on 6379: stop it or
# change the port here and in RBPLAN_STORE). The replicas' ports are also
# written in docker/haproxy/compose-servers.cfg: change both together
# (tests/container/manifests_test.py checks that they agree).
#
# On an ordinary Docker host the bridge network works too: per service delete
# `network_mode: host`, set RBPLAN_HOST: 0.0.0.0 on the replicas, use service
# names as addresses (RBPLAN_STORE: redis://redis:6379/0, `server replica1
# replica1:50061` ... in compose-servers.cfg, RBPLAN_PROXY_BIND: 0.0.0.0:50051,
# RBPLAN_SERVER: proxy:50051 in sim), drop Redis' --bind, and publish only
# the proxy (`ports: ["127.0.0.1:50051:50051"]`).
name: rbplan-cluster

# What the three replicas share; each adds its ports below (YAML merge keys:
# `<<:` copies these entries, the replica's own entries win).
x-replica: &replica
  image: rbplan:latest
  network_mode: host
  depends_on:
    redis:
      condition: service_healthy
  # Above the server's whole shutdown (--drain_delay 3 s + --shutdown_grace
  # 5 s + 1 s for the cancelled calls' answers), as in docker/compose.yaml.
  stop_grace_period: 15s
  # The server exits when Redis cannot be reached at its start (it does not
  # wait for it): restarting brings it up once Redis is back.
  restart: unless-stopped
  healthcheck:
    # rbplan-healthcheck is a grpc.health.v1 Check; RBPLAN_HEALTH_ADDR (set
    # per replica) names the replica's own port, not the proxy's.
    test: ["CMD", "rbplan-healthcheck"]
    interval: 10s
    timeout: 5s
    start_period: 20s
    retries: 3

# Every RBPLAN_<FLAG> becomes --<flag> of rbplan-server (docs/CONTAINER.md);
# RBPLAN_HEALTH_* are the health check's own settings, not flags.
x-replica-environment: &replica-environment
  RBPLAN_HOST: 127.0.0.1
  # The one Redis, database 0: every accepted step is written there before it
  # is answered, so any replica can take any session's next call.
  RBPLAN_STORE: redis://127.0.0.1:6379/0
  # The server's defaults, spelled out: all replicas must use the same key
  # prefix to see each other's sessions, and a Redis that does not answer
  # within the timeout makes a call UNAVAILABLE instead of hanging it.
  RBPLAN_STORE_KEY_PREFIX: "rbplan:"
  RBPLAN_STORE_TIMEOUT: 2s
  RBPLAN_MAX_SESSIONS: "1000"
  RBPLAN_MAX_BUDGET: 2s
  RBPLAN_SESSION_IDLE_TTL: 10m
  # The shutdown that stop_grace_period above covers; HAProxy's check (every
  # 500 ms, down after two misses) notices a replica within the drain delay.
  RBPLAN_DRAIN_DELAY: 3s
  RBPLAN_SHUTDOWN_GRACE: 5s

services:
  # Redis 7.0 from Debian (the tools image): the sessions outlive any
  # replica, and with the append-only file fsynced on every write (always)
  # they outlive Redis too, which is what "every accepted step is in the
  # store before it is answered" needs; --appendfsync everysec would lose up
  # to a second of steps on a crash of the machine.
  redis:
    image: rbplan-cluster-tools:latest
    build:
      context: .
      dockerfile: Dockerfile.cluster-tools
    network_mode: host
    # The package's system user; /data belongs to it in the image, so a new
    # named volume does too.
    user: redis
    # Loopback only (host network): Redis has no password here.
    command:
      - redis-server
      - --bind
      - 127.0.0.1
      - --port
      - "6379"
      - --dir
      - /data
      - --appendonly
      - "yes"
      - --appendfsync
      - always
    # A named volume, not a bind mount: no host path to create or chown, and
    # `down` keeps it (`down -v` deletes it).
    volumes:
      - redis-data:/data
    # PONG only once the append-only file is loaded (a loading Redis answers
    # an error instead, which redis-cli prints but exits 0 for).
    healthcheck:
      test: ["CMD-SHELL", '[ "$$(redis-cli -h 127.0.0.1 -p 6379 ping)" = PONG ]']
      interval: 5s
      timeout: 3s
      start_period: 10s
      retries: 5
    stop_grace_period: 10s
    restart: unless-stopped

  replica1:
    <<: *replica
    # Only the first replica names the build: the other two use its image.
    build:
      context: ..
      dockerfile: docker/Dockerfile
    environment:
      <<: *replica-environment
      RBPLAN_PORT: "50061"
      RBPLAN_METRICS_PORT: "9471"
      RBPLAN_HEALTH_ADDR: 127.0.0.1:50061

  replica2:
    <<: *replica
    environment:
      <<: *replica-environment
      RBPLAN_PORT: "50062"
      RBPLAN_METRICS_PORT: "9472"
      RBPLAN_HEALTH_ADDR: 127.0.0.1:50062

  replica3:
    <<: *replica
    environment:
      <<: *replica-environment
      RBPLAN_PORT: "50063"
      RBPLAN_METRICS_PORT: "9473"
      RBPLAN_HEALTH_ADDR: 127.0.0.1:50063

  # HAProxy 2.6 (the tools image) with the project's configuration, read-only:
  # rbplan.cfg (h2c end to end, consistent hashing on x-rbplan-session, 500 ms
  # checks) and compose-servers.cfg (the three replicas above).
  proxy:
    image: rbplan-cluster-tools:latest
    network_mode: host
    user: haproxy
    depends_on:
      replica1:
        condition: service_healthy
      replica2:
        condition: service_healthy
      replica3:
        condition: service_healthy
    environment:
      # rbplan.cfg's frontend binds "${RBPLAN_PROXY_BIND}": where clients
      # connect, the port a single server has in docker/compose.yaml.
      RBPLAN_PROXY_BIND: 127.0.0.1:50051
    volumes:
      - ./haproxy/rbplan.cfg:/etc/haproxy/rbplan/rbplan.cfg:ro
      - ./haproxy/compose-servers.cfg:/etc/haproxy/rbplan/compose-servers.cfg:ro
    # -db: stay in the foreground as PID 1, logs on stderr (rbplan.cfg's
    # `log stderr`). SIGTERM (compose's stop) stops it at once: the streams it
    # carried end UNAVAILABLE and their clients resume them (the sessions are
    # in Redis).
    command:
      - haproxy
      - -db
      - -f
      - /etc/haproxy/rbplan/rbplan.cfg
      - -f
      - /etc/haproxy/rbplan/compose-servers.cfg
    # rbplan.cfg's maxconn 20000 needs more descriptors than a usual 1024
    # (two per proxied connection), and HAProxy, not root here, cannot raise
    # its hard limit: with 1024 it refuses to start ("Cannot raise FD limit").
    ulimits:
      nofile:
        soft: 65536
        hard: 65536
    restart: unless-stopped

  # The simulator, as in docker/compose.yaml, but against the proxy: its
  # episodes' calls carry x-rbplan-session and land on the replica that
  # session hashes to.
  sim:
    image: rbplan:latest
    network_mode: host
    depends_on:
      proxy:
        condition: service_started
    environment:
      RBPLAN_SERVER: 127.0.0.1:50051
      # For the wait below: SERVING through the proxy means HAProxy is up and
      # has at least one replica.
      RBPLAN_HEALTH_ADDR: 127.0.0.1:50051
    # podman-compose 1.0.3 starts services in order but does not wait for
    # health, so the simulator waits (at most 60 s) for SERVING itself.
    entrypoint: ["sh", "-c"]
    command:
      - |
        RBPLAN_HEALTH_ADDR=$${RBPLAN_HEALTH_ADDR:-$$RBPLAN_SERVER}
        export RBPLAN_HEALTH_ADDR
        i=0
        until rbplan-healthcheck >/dev/null 2>&1; do
          i=$$((i + 1)); [ $$i -lt 120 ] || { echo "sim: no server at $$RBPLAN_SERVER" >&2; exit 1; }
          sleep 0.5
        done
        exec rbplan-sim --server="$$RBPLAN_SERVER" --episodes=3 --progress=false
    # The image's HEALTHCHECK is the server's; not this client's.
    healthcheck:
      disable: true
    restart: "no"

volumes:
  redis-data:
