# kubectl apply -k docker/k8s   (from the repository root; namespace: the current one)
#
# NOT RUN HERE: no cluster on the development machine; tests/deploy checks that these
# files parse and agree with each other, the Dockerfile and the server's flags.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - redis.yaml
  - gearrattle-server.yaml
