# Voluntary disruptions (node drains, cluster upgrades) leave at least two
# of the three replicas serving; with maxUnavailable 0 in the rollout, a new
# version does as well. Must stay below the Deployment's replicas, or a node
# drain could never evict a pod.
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: rbplan
  labels:
    app.kubernetes.io/name: rbplan
    app.kubernetes.io/component: server
spec:
  minAvailable: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: rbplan
      app.kubernetes.io/component: server
