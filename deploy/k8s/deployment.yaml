# rbplan-server, three replicas. Configuration: configmap.yaml (RBPLAN_*
# environment). Sessions live in Redis (RBPLAN_STORE), so a pod can go at any
# time: its clients carry on with another replica.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: rbplan
  labels:
    app.kubernetes.io/name: rbplan
    app.kubernetes.io/component: server
spec:
  replicas: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: rbplan
      app.kubernetes.io/component: server
  # A rollout adds a pod before it removes one, so that the
  # PodDisruptionBudget's two available pods hold during it too.
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxSurge: 1
      maxUnavailable: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: rbplan
        app.kubernetes.io/component: server
      # For Prometheus set-ups that discover pods by annotation; others use
      # the `metrics` port of service.yaml.
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9464"
        prometheus.io/path: /metrics
    spec:
      # Service links would inject variables such as RBPLAN_REDIS_SERVICE_HOST
      # (for the rbplan-redis Service) that the entrypoint would pass on as
      # flags the server does not have: it would refuse to start.
      enableServiceLinks: false
      # The server does not talk to the Kubernetes API.
      automountServiceAccountToken: false
      # Above the server's longest shutdown: --drain_delay 3 s +
      # --shutdown_grace 5 s + 1 s for the cancelled calls' answers = 9 s.
      # Raise it with those two flags.
      terminationGracePeriodSeconds: 15
      securityContext:
        # The image's user (docker/Dockerfile: USER 10001:10001).
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      # Spread the replicas over nodes where there are several, so that one
      # node going takes one replica.
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: rbplan
              app.kubernetes.io/component: server
      containers:
        - name: rbplan-server
          image: rbplan:latest
          # :latest would default to Always: this image is built locally
          # (docker/Dockerfile) and loaded into the cluster, or pushed to your
          # registry under a tag of its own (then change `image`).
          imagePullPolicy: IfNotPresent
          envFrom:
            - configMapRef:
                name: rbplan-config
          ports:
            - name: grpc
              containerPort: 50051
              protocol: TCP
            - name: metrics
              containerPort: 9464
              protocol: TCP
          # The kubelet's own gRPC health probe (grpc.health.v1.Health/Check;
          # on by default since Kubernetes 1.24, GA in 1.27). `port` must be a
          # number (a port name is not accepted there): RBPLAN_PORT's.
          # Readiness asks for the service: NOT_SERVING (from the first moment
          # of a shutdown, and while the server is out of file descriptors)
          # twice 5 s apart takes the pod out of the Services. (A pod being
          # deleted leaves them at once anyway; the server's drain delay
          # covers the time that takes to reach every node.)
          readinessProbe:
            grpc:
              port: 50051
              service: rbplan.v1.PlanningService
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
            successThreshold: 1
          # Liveness asks for the server as a whole (service ""). The server
          # reports the same status for both names today, so liveness is only
          # more patient: 3 misses 10 s apart before a restart (a server out
          # of descriptors for half a minute is restarted). The kubelet stops
          # liveness probes once a pod is terminating, so the drain's
          # NOT_SERVING never restarts it.
          livenessProbe:
            grpc:
              port: 50051
              service: ""
            initialDelaySeconds: 5
            periodSeconds: 10
            timeoutSeconds: 2
            failureThreshold: 3
          # Requests = limits for CPU and memory: the Guaranteed QoS class, so
          # plans are not slowed by neighbours and the pod is evicted last.
          # Two CPUs for the two workers (RBPLAN_WORKERS); memory for the
          # sessions (RBPLAN_SESSION_MEMORY_BUDGET_MIB 640) and the process.
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              cpu: "2"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            runAsNonRoot: true
            runAsUser: 10001
            runAsGroup: 10001
            capabilities:
              drop: ["ALL"]
          # The only place the container writes: the entrypoint's address
          # file for rbplan-healthcheck (/tmp/rbplan-server.addr). Sessions
          # are in Redis, so /var/lib/rbplan stays read-only.
          volumeMounts:
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: tmp
          emptyDir:
            sizeLimit: 16Mi
