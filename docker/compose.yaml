# rbplan-server and a simulator client playing episodes against it
# (docs/CONTAINER.md). From the repository root:
#
#   podman build --format docker --pull=never --network=host -f docker/Dockerfile -t rbplan .
#   podman-compose -f docker/compose.yaml up          # Debian: apt-get install podman-compose
#   docker compose -f docker/compose.yaml up --build
#
# Host networking, because that is what works on the project's build machine
# (podman without a bridge network): the server listens on 127.0.0.1 only and
# the simulator reaches it there.
#
# On an ordinary Docker host the bridge network works too, with the service
# name as the address. Per service: delete `network_mode: host`; in `server`
# set RBPLAN_HOST: 0.0.0.0 (or drop it: the image's default) and, to reach it
# from the host, add `ports: ["127.0.0.1:50051:50051", "127.0.0.1:9464:9464"]`;
# in `sim` set RBPLAN_SERVER: server:50051.
name: rbplan

services:
  server:
    image: rbplan:latest
    build:
      context: ..
      dockerfile: docker/Dockerfile
    network_mode: host
    # Every RBPLAN_<FLAG> becomes --<flag> of rbplan-server (docs/CONTAINER.md).
    environment:
      RBPLAN_HOST: 127.0.0.1
      RBPLAN_PORT: "50051"
      RBPLAN_METRICS_PORT: "9464"
      RBPLAN_MAX_SESSIONS: "1000"
      RBPLAN_MAX_BUDGET: 2s
      RBPLAN_SESSION_IDLE_TTL: 10m
    # Above the server's whole shutdown (--drain_delay 3 s + --shutdown_grace
    # 5 s + 1 s for the cancelled calls' answers): SIGTERM drains, in-flight
    # calls finish or answer, then it exits by itself.
    stop_grace_period: 15s
    restart: unless-stopped
    # The image's HEALTHCHECK (rbplan-healthcheck, a grpc.health.v1 Check)
    # applies; spelled out so that `depends_on: service_healthy` has it.
    healthcheck:
      test: ["CMD", "rbplan-healthcheck"]
      interval: 10s
      timeout: 5s
      start_period: 20s
      retries: 3

  sim:
    image: rbplan:latest
    network_mode: host
    depends_on:
      server:
        condition: service_healthy
    environment:
      RBPLAN_SERVER: 127.0.0.1:50051
      # For the wait below (rbplan-healthcheck asks this address).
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

  # Profile `monitoring`: Prometheus beside the server, scraping its metrics
  # (127.0.0.1:9464) with the alert and recording rules of deploy/prometheus/
  # (docs/OPERATIONS.md, "Alerts"). Off unless asked for:
  #   docker compose -f docker/compose.yaml --profile monitoring up --build
  # The UI and API on http://127.0.0.1:9090 (/alerts, /rules).
  prometheus:
    profiles: ["monitoring"]
    image: rbplan-prometheus:latest
    build:
      context: .
      dockerfile: Dockerfile.prometheus
    network_mode: host
    depends_on:
      - server
    volumes:
      - ../deploy/prometheus:/etc/rbplan-prometheus:ro
      - prometheus-data:/prometheus
    command:
      - --config.file=/etc/rbplan-prometheus/prometheus.yml
      - --storage.tsdb.path=/prometheus
      - --storage.tsdb.retention.time=15d
      - --web.listen-address=127.0.0.1:9090
    restart: unless-stopped

volumes:
  prometheus-data:
