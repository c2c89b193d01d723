# kubectl apply -k docker/k8s   (from the repository root; namespace: the current one)
#
# No cluster can run on the development machines or CI. tests/container (run by
# scripts/run-container-tests.sh) renders this with `kubectl kustomize`, validates the
# result against the API's schemas and runs the server's pod spec under podman with its
# probes; tests/deploy checks that the files agree with each other, the Dockerfile and
# the server's flags. docs/operations.md, "Kubernetes", says what has not been run.
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
resources:
  - redis.yaml
  - gearrattle-server.yaml
