"""docker/k8s against the image it deploys, without a cluster (none can run here).

- The manifests, rendered by `kubectl kustomize` as `kubectl apply -k` would render
  them, pass the Kubernetes API's schemas (tests/container/k8s/validate.mjs, with the
  schemas of the npm package kubernetes-models): types, required fields and enums. The
  schemas allow unknown fields, so a misspelt field name is not caught here; the
  fields that matter are read by name below and in tests/deploy.
- The server Deployment's container, run with podman as close to its pod spec as podman
  can: its user and group, read-only root, no capabilities, no privilege escalation, an
  empty writable directory on the cache mount, its args and environment. Its gRPC
  probes, asked as the kubelet would ask them, answer SERVING; its ports are the
  image's; it answers a steady state with Redis unreachable.
"""

import json
import math
import os
import shutil
import subprocess

import pytest
import yaml

import podman
from conftest import REPO

K8S = os.path.join(REPO, "docker", "k8s")
VALIDATOR = os.path.join(REPO, "tests", "container", "k8s", "validate.mjs")


def rendered_manifests():
    kubectl = shutil.which("kubectl")
    if kubectl is None:
        pytest.fail("kubectl not found (scripts/run-container-tests.sh installs Debian's "
                    "kubernetes-client when none is present)")
    result = subprocess.run([kubectl, "kustomize", K8S], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr
    return result.stdout


def test_the_rendered_manifests_pass_the_api_schemas():
    if not os.path.isdir(os.path.join(os.path.dirname(VALIDATOR), "node_modules")):
        pytest.fail("tests/container/k8s/node_modules missing (npm ci there)")
    rendered = rendered_manifests()
    result = subprocess.run(["node", VALIDATOR], input=rendered, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr
    checked = sorted(line.split()[1] for line in result.stdout.splitlines())
    assert checked == ["Deployment/gearrattle-server", "Deployment/redis",
                       "Service/gearrattle-server", "Service/redis"], result.stdout


def test_the_validator_rejects_what_the_api_would():
    # A port given as a word where the schema wants an integer, and a container without
    # its required name: the check above can fail.
    broken = ("apiVersion: apps/v1\nkind: Deployment\nmetadata: {name: broken}\nspec:\n"
              "  selector: {}\n  template:\n    spec:\n      containers:\n"
              "        - image: x\n          readinessProbe: {grpc: {port: grpc}}\n")
    result = subprocess.run(["node", VALIDATOR], input=broken, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 1, result.stdout
    assert "port must be integer" in result.stdout and "name" in result.stdout, result.stdout


def server_container_spec():
    documents = [doc for doc in yaml.safe_load_all(rendered_manifests()) if doc]
    (deployment,) = [doc for doc in documents if doc["kind"] == "Deployment"
                     and doc["metadata"]["name"] == "gearrattle-server"]
    pod = deployment["spec"]["template"]["spec"]
    (container,) = pod["containers"]
    return pod, container


def flag_value(arguments, flag):
    return arguments[arguments.index(flag) + 1]


def environment_of(container):
    """The container's env as the kubelet would set it (resourceFieldRef resolved)."""
    values = {}
    for entry in container.get("env", []):
        if "value" in entry:
            values[entry["name"]] = entry["value"]
            continue
        field = entry["valueFrom"]["resourceFieldRef"]
        assert field["resource"] == "limits.cpu", field  # the only one the manifest uses
        limit = float(container["resources"]["limits"]["cpu"])
        # The kubelet rounds a CPU quantity up to whole divisors.
        values[entry["name"]] = str(math.ceil(limit / float(field.get("divisor", "1"))))
    return values


def podman_options(pod, container):
    security = {**pod.get("securityContext", {}), **container.get("securityContext", {})}
    options = ["--user", f"{security['runAsUser']}:{security['runAsGroup']}",
               # The manifest's Redis service is not here: its name points nowhere that
               # answers, as during a Redis outage.
               "--add-host", "redis:127.0.0.1"]
    if security.get("readOnlyRootFilesystem"):
        options.append("--read-only")
    for capability in security.get("capabilities", {}).get("drop", []):
        options += ["--cap-drop", capability]
    if security.get("allowPrivilegeEscalation") is False:
        options += ["--security-opt", "no-new-privileges"]
    for mount in container.get("volumeMounts", []):
        # An emptyDir: an empty directory any user of the pod may write.
        options += ["--tmpfs", f"{mount['mountPath']}:rw,mode=1777"]
    for name, value in environment_of(container).items():
        options += ["-e", f"{name}={value}"]
    return options


def test_the_server_pod_spec_runs_on_the_image_and_its_probes_pass(server_container, cli):
    pod, container = server_container_spec()
    image = podman.image_inspect(podman.SERVER_IMAGE)["Config"]
    security = pod["securityContext"]
    assert image["User"] == f"{security['runAsUser']}:{security['runAsGroup']}"
    ports = {port["name"]: port["containerPort"] for port in container["ports"]}
    assert {f"{port}/tcp" for port in ports.values()} <= set(image["ExposedPorts"])

    started = server_container("k8s-pod", *container["args"],
                               options=podman_options(pod, container))
    podman.wait_healthy(started.name)
    for probe_name in ("readinessProbe", "livenessProbe"):
        probe = container[probe_name]["grpc"]
        port = probe["port"] if isinstance(probe["port"], int) else ports[probe["port"]]
        service = ["--service", probe["service"]] if probe.get("service") else []
        asked = podman.podman("exec", started.name, "gearrattle", "--server",
                              f"127.0.0.1:{port}", "--timeout", "3", "health", *service,
                              check=False)
        assert asked.returncode == 0 and asked.stdout.strip() == "SERVING", (probe_name, asked)
    steady = cli("steady", "--load-ratio", "0.5", "--json", server=started.address)
    assert steady.returncode == 0, steady.stderr  # computed: Redis does not answer
    metrics = podman.http_get_inside(started.name, ports["metrics"], "/metrics")
    assert "gearrattle_requests_total" in metrics
    # The worker count the manifest derives from the CPU limit reaches the server.
    described = json.loads(cli("describe", "--json", server=started.address).stdout)
    assert described["workers"] == int(environment_of(container)["GEARRATTLE_WORKERS"])
    assert described["cache_backend"].startswith(flag_value(container["args"], "--cache") + " ")
