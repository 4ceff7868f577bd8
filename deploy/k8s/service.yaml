# Two Services for the same pods: pick the one your clients' balancing needs.
#
# `rbplan`: a ClusterIP. kube-proxy balances TCP connections, not gRPC calls:
# a client channel holds one HTTP/2 connection and sends every call to the
# pod it first reached. That is enough for many clients (and correct in every
# case: the sessions are in Redis), but one busy client loads one pod. For
# per-call balancing put an L7 proxy in front (an HTTP/2-aware ingress or
# gateway, a service mesh, or HAProxy as in docker/haproxy/rbplan.cfg with
# hashing on x-rbplan-session), or use the headless Service below.
apiVersion: v1
kind: Service
metadata:
  name: rbplan
  labels:
    app.kubernetes.io/name: rbplan
    app.kubernetes.io/component: server
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: rbplan
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      # Cleartext HTTP/2: tells ingress controllers and meshes that read it
      # to speak h2c to the pods.
      appProtocol: kubernetes.io/h2c
    - name: metrics
      port: 9464
      targetPort: metrics
      protocol: TCP
---
# `rbplan-headless`: no cluster IP; DNS answers with the ready pods' own
# addresses, for client-side balancing. A gRPC client with the round_robin
# policy on the target dns:///rbplan-headless.NAMESPACE.svc.cluster.local:50051
# opens a connection to every pod and spreads its calls over them (C++:
# ChannelArguments::SetLoadBalancingPolicyName("round_robin"); Python:
# options=[("grpc.lb_policy_name", "round_robin")]; Node:
# {"grpc.service_config": '{"loadBalancingConfig":[{"round_robin":{}}]}'}).
# rbplan's own clients use gRPC's default, pick_first. The client re-resolves
# when a connection closes, so the server's --max_connection_age (5 min in
# configmap.yaml) also makes it find new pods.
apiVersion: v1
kind: Service
metadata:
  name: rbplan-headless
  labels:
    app.kubernetes.io/name: rbplan
    app.kubernetes.io/component: server
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: rbplan
    app.kubernetes.io/component: server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: kubernetes.io/h2c
