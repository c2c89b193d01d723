# gearrattle-server replicas and the headless Service that names them.
#
# Clients balance themselves: the headless Service's DNS name answers with one address
# per ready pod, and gRPC's round_robin policy spreads calls over them, e.g.
#   gearrattle --server dns:///gearrattle-server.<namespace>.svc.cluster.local:50051 ...
# (docs/operations.md, "Kubernetes"). The image is docker/Dockerfile's; push it to a
# registry the cluster pulls from and set `image` (or `kustomize edit set image`).
apiVersion: apps/v1
kind: Deployment
metadata:
  name: gearrattle-server
  labels: {app.kubernetes.io/name: gearrattle-server, app.kubernetes.io/part-of: gearrattle}
spec:
  replicas: 3
  selector:
    matchLabels: {app.kubernetes.io/name: gearrattle-server}
  template:
    metadata:
      labels: {app.kubernetes.io/name: gearrattle-server, app.kubernetes.io/part-of: gearrattle}
    spec:
      # Longer than GEARRATTLE_DRAIN_SECONDS (10 s) + 2 s + 2 s of shutdown grace.
      terminationGracePeriodSeconds: 20
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        seccompProfile: {type: RuntimeDefault}
      containers:
        - name: gearrattle-server
          image: gearrattle-server:latest
          imagePullPolicy: IfNotPresent
          args: ["--listen", "0.0.0.0:50051", "--cache", "redis://redis:6379",
                 "--metrics-listen", "0.0.0.0:9090"]
          env:
            - {name: GEARRATTLE_LOG_LEVEL, value: info}
            - {name: GEARRATTLE_DRAIN_SECONDS, value: "10"}
            # One solver thread per CPU of the limit (rounded up), not per CPU of the node.
            - name: GEARRATTLE_WORKERS
              valueFrom:
                resourceFieldRef: {resource: limits.cpu, divisor: "1"}
          ports:
            - {name: grpc, containerPort: 50051}
            - {name: metrics, containerPort: 9090}
          # Kubernetes' own gRPC probes (grpc.health.v1; GA since Kubernetes 1.27). Ready
          # asks for the service by name: it turns NOT_SERVING as soon as the pod starts
          # draining, so the pod leaves the Service's addresses before it stops.
          readinessProbe:
            grpc: {port: 50051, service: gearrattle.v1.GearRattle}
            periodSeconds: 5
            failureThreshold: 1
          # Alive asks for the whole server (""). 3 x 10 s without an answer: longer
          # than any drain, so a draining pod is never restarted for it.
          livenessProbe:
            grpc: {port: 50051}
            initialDelaySeconds: 5
            periodSeconds: 10
            timeoutSeconds: 3
            failureThreshold: 3
          resources:
            requests: {cpu: "2", memory: 512Mi}
            limits: {cpu: "2", memory: 2Gi}
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities: {drop: ["ALL"]}
          volumeMounts:
            # The image's cache volume: unused with Redis, but the fallback when Redis
            # cannot be reached at start must not write into a read-only root.
            - {name: cache, mountPath: /var/cache/gearrattle}
      volumes:
        - name: cache
          emptyDir: {sizeLimit: 1Gi}
---
# Headless (clusterIP: None): DNS returns the pods' own addresses, so that clients'
# round_robin balances per call over every replica instead of over one virtual IP.
apiVersion: v1
kind: Service
metadata:
  name: gearrattle-server
  labels: {app.kubernetes.io/name: gearrattle-server, app.kubernetes.io/part-of: gearrattle}
spec:
  clusterIP: None
  selector: {app.kubernetes.io/name: gearrattle-server}
  ports:
    - {name: grpc, port: 50051, targetPort: grpc}
    - {name: metrics, port: 9090, targetPort: metrics}
