# rbplan-server's settings. The image's entrypoint turns every RBPLAN_<FLAG>
# into --<flag> (RBPLAN_MAX_SESSIONS -> --max_sessions); a name that is no
# flag stops the server at start ("unknown command line flag"). Every flag is
# listed by `rbplan-server --help`; those not set here keep their defaults.
# A change reaches running pods only when they restart:
#   kubectl rollout restart deployment/rbplan
apiVersion: v1
kind: ConfigMap
metadata:
  name: rbplan-config
  labels:
    app.kubernetes.io/name: rbplan
    app.kubernetes.io/component: server
data:
  # Every interface of the pod: the kubelet's gRPC probes and the Service
  # reach the pod's IP, not its loopback (the image's default too).
  RBPLAN_HOST: "0.0.0.0"
  # Plaintext inside the cluster network: the image's entrypoint then passes
  # --insecure (the server refuses plaintext beyond loopback otherwise). For
  # TLS mount a Secret and set RBPLAN_TLS_CERT / RBPLAN_TLS_KEY (and
  # RBPLAN_TLS_CLIENT_CA for mutual TLS); the native grpc probes below speak
  # plaintext only, so switch them to exec probes running rbplan-healthcheck
  # (docs/SECURITY.md).
  # deployment.yaml's containerPort `grpc` and its probes use this port, and
  # the Services target it.
  RBPLAN_PORT: "50051"
  # Prometheus /metrics: containerPort `metrics`.
  RBPLAN_METRICS_PORT: "9464"
  # The shared session store: a Redis Service named rbplan-redis in this
  # namespace (not part of these manifests), database 0. Every accepted step
  # is written there before it is answered, so any replica can take any
  # session's next call.
  RBPLAN_STORE: redis://rbplan-redis:6379/0
  # All replicas must share the prefix to see each other's sessions (the
  # server's default, spelled out; change it to keep several rbplan
  # deployments apart in one Redis database).
  RBPLAN_STORE_KEY_PREFIX: "rbplan:"
  # A Redis that does not answer within this makes a call UNAVAILABLE.
  RBPLAN_STORE_TIMEOUT: 2s
  # One worker per CPU the pod requests (deployment.yaml: requests.cpu 2).
  # The default, 0, means one per core of the node: the server does not read
  # its cgroup's CPU quota.
  RBPLAN_WORKERS: "2"
  # Below the container's memory limit (1Gi), leaving room for the process
  # itself and gRPC's buffers (up to --max_message_size 16 MiB per call in
  # flight): past it a new session is refused with RESOURCE_EXHAUSTED rather
  # than the pod being OOM-killed. The default, 4096, is above the limit.
  RBPLAN_SESSION_MEMORY_BUDGET_MIB: "640"
  # Shutdown on SIGTERM (no preStop hook needed): NOT_SERVING at once, so the
  # readiness probe fails while the server still serves for the drain delay,
  # the time the endpoints need to drop the pod everywhere; then in-flight
  # calls get the grace. deployment.yaml's terminationGracePeriodSeconds is
  # above drain + grace + 1 s.
  RBPLAN_DRAIN_DELAY: 3s
  RBPLAN_SHUTDOWN_GRACE: 5s
  # A ClusterIP Service balances connections, not calls: a client keeps the
  # pod it first connected to. GOAWAY after 5 min (default 30 min) makes
  # long-lived clients reconnect, so they spread over pods added by a scale-up
  # or a rollout sooner; calls in flight then get --max_connection_age_grace
  # (5 min by default).
  RBPLAN_MAX_CONNECTION_AGE: 5m
