# rbplan-server on Kubernetes: three replicas sharing their sessions through
# a Redis you provide (docs/CONTAINER.md, "Several replicas"; checked by
# tests/container/manifests_test.py).
#
#   kubectl apply -k deploy/k8s            # or: kubectl kustomize deploy/k8s
#
# Redis is referenced, not deployed: the ConfigMap's RBPLAN_STORE names a
# Service `rbplan-redis` on port 6379 in the same namespace. Create one (a
# Redis with an append-only file, unauthenticated: rbplan sends no password,
# so keep it reachable only from these pods, e.g. by a NetworkPolicy), or edit
# RBPLAN_STORE in configmap.yaml. Without a reachable Redis the pods exit at
# start and restart (CrashLoopBackOff) until it answers.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
# Set a namespace here or with `kubectl apply -n` (none is created).
labels:
  - pairs:
      app.kubernetes.io/part-of: rbplan
resources:
  - configmap.yaml
  - deployment.yaml
  - service.yaml
  - poddisruptionbudget.yaml
