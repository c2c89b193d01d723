"""The deployment files, checked statically: fast, and on every CI run of ctest.

docker/Dockerfile, docker/compose.yaml (with docker/redis and docker/balancer) and
docker/k8s/ are also built and run for real by scripts/run-container-tests.sh (podman,
podman-compose); these tests check what can be checked without any container: the YAML
parses; every path a file names exists in the repository; every program and flag it
passes to our binaries is one they accept (asked from the built binaries' --help); the
ports and names agree across the files; every image builds from Debian's base images
only; the Dockerfile's build stage runs exactly the scripts CI runs and copies binaries
the release preset builds; its runtime stage installs the package of every shared
library those binaries load directly.
"""

import functools
import json
import os
import re
import shlex
import shutil
import subprocess

import pytest
import yaml

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
DOCKER = os.path.join(REPO, "docker")
K8S = os.path.join(DOCKER, "k8s")
SERVER_SERVICE = "server"  # compose.yaml's name for the gearrattle-server replicas
# Shared libraries of the base image (debian:bookworm-slim), not installed by the Dockerfile.
BASE_IMAGE_PACKAGES = {"libc6", "libgcc-s1", "libstdc++6"}


def binary(name):
    variable = {"gearrattle": "GEARRATTLE_CLI_BIN",
                "gearrattle-server": "GEARRATTLE_SERVER_BIN"}[name]
    path = os.environ.get(variable) or os.path.join(REPO, "build", "release", "bin", name)
    if not os.access(path, os.X_OK):
        pytest.fail(f"{name} not found at {path}; build it or set {variable}")
    return path


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def load_yaml(path):
    return [doc for doc in yaml.safe_load_all(read(path)) if doc is not None]


# --- the Dockerfile ------------------------------------------------------------------

def dockerfile_instructions(path=os.path.join(DOCKER, "Dockerfile")):
    """[(stage, KEYWORD, arguments)] with continuation lines joined, comments dropped."""
    instructions, stage, pending = [], None, ""
    for raw in read(path).splitlines():
        line = raw.strip()
        if line.startswith("#") or (not line and not pending):
            continue  # comments (also inside continuations, as Docker does) and blanks
        if line.endswith("\\"):
            pending += line[:-1] + " "
            continue
        line, pending = pending + line, ""
        keyword, _, arguments = line.partition(" ")
        keyword = keyword.upper()
        if keyword == "FROM":
            words = arguments.split()
            stage = words[2] if len(words) >= 3 and words[1].lower() == "as" else words[0]
        instructions.append((stage, keyword, arguments.strip()))
    return instructions


def exec_form(arguments):
    """A JSON-array (exec form) instruction argument as a list."""
    value = json.loads(arguments)
    assert isinstance(value, list), arguments
    return value


def copied_programs():
    """{name in /usr/local/bin: path it is copied from in the build stage}."""
    programs = {}
    for _, keyword, arguments in dockerfile_instructions():
        if keyword == "COPY" and arguments.startswith("--from="):
            *sources, destination = arguments.split()[1:]
            assert destination == "/usr/local/bin/", arguments
            for source in sources:
                programs[os.path.basename(source)] = source
    return programs


def scripts_named(text):
    return set(re.findall(r"scripts/[A-Za-z0-9_.-]+\.sh", text))


def scripts_run_by(scripts):
    """`scripts` and every scripts/*.sh they run, directly or through each other."""
    found, queue = set(), list(scripts)
    while queue:
        script = queue.pop()
        if script in found:
            continue
        found.add(script)
        queue.extend(scripts_named(read(os.path.join(REPO, script))))
    return found


def ci_scripts():
    return scripts_run_by(scripts_named(read(os.path.join(REPO, ".ci", "run"))))


def cmake_executables():
    names = set()
    for directory, _, files in os.walk(REPO):
        if os.path.relpath(directory, REPO).split(os.sep)[0] in {"build", ".git", "out"}:
            continue
        if "CMakeLists.txt" in files:
            text = read(os.path.join(directory, "CMakeLists.txt"))
            names.update(re.findall(r"add_executable\(\s*([A-Za-z0-9_.-]+)", text))
    return names


def release_bin_dir():
    """Where the release preset puts executables, relative to the source directory."""
    presets = json.loads(read(os.path.join(REPO, "CMakePresets.json")))["configurePresets"]
    by_name = {preset["name"]: preset for preset in presets}
    preset, binary_dir = by_name["release"], None
    while binary_dir is None:
        binary_dir = preset.get("binaryDir")
        preset = by_name[preset["inherits"]] if binary_dir is None else preset
    binary_dir = binary_dir.replace("${sourceDir}/", "").replace("${presetName}", "release")
    top = read(os.path.join(REPO, "CMakeLists.txt"))
    match = re.search(r"set\(CMAKE_RUNTIME_OUTPUT_DIRECTORY \$\{CMAKE_BINARY_DIR\}/(\S+)\)", top)
    assert match, "the top-level CMakeLists.txt no longer sets CMAKE_RUNTIME_OUTPUT_DIRECTORY"
    return f"{binary_dir}/{match.group(1)}"


def build_workdir():
    workdirs = [a for stage, k, a in dockerfile_instructions() if stage == "build" and k == "WORKDIR"]
    assert len(workdirs) == 1, workdirs
    return workdirs[0]


def runtime_packages():
    for stage, keyword, arguments in dockerfile_instructions():
        if stage == "runtime" and keyword == "RUN" and "apt-get install" in arguments:
            words = arguments.split("apt-get install", 1)[1].split("&&")[0].split()
            return {word for word in words if not word.startswith("-")}
    pytest.fail("the runtime stage has no apt-get install")


# --- the programs' own flags ---------------------------------------------------------

@functools.lru_cache(maxsize=None)
def long_flags(*command):
    result = subprocess.run(command, capture_output=True, text=True, timeout=30)
    assert result.returncode == 0, result.stderr
    return set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", result.stdout))


def assert_server_accepts(arguments):
    accepted = long_flags(binary("gearrattle-server"), "--help")
    flags = [a for a in arguments if a.startswith("--")]
    assert flags, arguments
    unknown = [flag for flag in flags if flag not in accepted]
    assert not unknown, f"gearrattle-server does not accept {unknown}"


def assert_cli_command(command):
    """["gearrattle", global flags..., SUBCOMMAND]: the program, flags and command exist."""
    assert command[0] in copied_programs(), f"{command[0]} is not copied into the image"
    cli = binary(command[0])
    accepted = long_flags(cli, "--help")
    flags = [a for a in command[1:] if a.startswith("--")]
    assert all(flag in accepted for flag in flags), (flags, accepted)
    subcommand = command[-1]
    result = subprocess.run([cli, subcommand, "--help"], capture_output=True, text=True,
                            timeout=30)
    assert result.returncode == 0, f"`gearrattle {subcommand}` is not a command: {result.stderr}"


def flag_value(arguments, flag):
    assert arguments.count(flag) == 1, (flag, arguments)
    return arguments[arguments.index(flag) + 1]


def port_of(address):
    return int(address.rsplit(":", 1)[1])


def server_command():
    service = load_yaml(os.path.join(DOCKER, "compose.yaml"))[0]["services"][SERVER_SERVICE]
    return service["command"]


# --- tests: the Dockerfile -----------------------------------------------------------

def test_yaml_files_parse():
    paths = [os.path.join(DOCKER, "compose.yaml")]
    paths += [os.path.join(K8S, name) for name in sorted(os.listdir(K8S)) if name.endswith(".yaml")]
    assert len(paths) >= 4
    for path in paths:
        documents = load_yaml(path)
        assert documents and all(isinstance(doc, dict) for doc in documents), path


def test_dockerfile_builds_on_bookworm_and_runs_on_bookworm_slim():
    stages = [a.split() for _, k, a in dockerfile_instructions() if k == "FROM"]
    assert stages[0] == ["debian:bookworm", "AS", "build"]
    assert stages[-1] == ["debian:bookworm-slim", "AS", "runtime"]


def dockerfiles():
    found = [os.path.join(directory, "Dockerfile") for directory, _, files in os.walk(DOCKER)
             if "Dockerfile" in files]
    assert len(found) == 3, found  # the server, Redis and the balancer
    return sorted(found)


def test_every_image_starts_from_debian_bookworm_only():
    # The container tests build them where no registry answers, from a base image made
    # there with debootstrap under these two names (scripts/lib/debian-base-image.sh).
    for path in dockerfiles():
        bases = [a.split()[0] for _, k, a in dockerfile_instructions(path) if k == "FROM"]
        assert bases and set(bases) <= {"debian:bookworm", "debian:bookworm-slim"}, path


def test_dockerfile_copies_only_paths_that_exist_and_are_in_the_context():
    ignored = [line.strip() for line in read(os.path.join(REPO, ".dockerignore")).splitlines()
               if line.strip() and not line.startswith("#")]
    assert {"build", ".git"} <= set(ignored)
    copies = [a for _, k, a in dockerfile_instructions()
              if k == "COPY" and not a.startswith("--from=")]
    assert copies
    for arguments in copies:
        *sources, _ = arguments.split()
        for source in sources:
            assert os.path.exists(os.path.join(REPO, source)), source
            assert source == "." or source.split("/")[0] not in ignored, source


def test_dockerfile_build_stage_runs_exactly_the_scripts_ci_runs():
    runs = [a for stage, k, a in dockerfile_instructions() if stage == "build" and k == "RUN"]
    run_scripts = set()
    for arguments in runs:
        words = [w for w in shlex.split(arguments) if not w.startswith("--mount=")]
        # Nothing but `bash scripts/X.sh ARGS`: a cmake or ctest of its own would let the
        # image build differently from CI.
        assert words[0] == "bash" and words[1].startswith("scripts/"), arguments
        assert "&&" not in words and ";" not in arguments, arguments
        assert os.path.isfile(os.path.join(REPO, words[1])), words[1]
        run_scripts.add(words[1])
    assert "scripts/run-tests.sh" in run_scripts  # the test command .ci/run runs first
    # The image is built and tested by CI's own build-and-test path: the scripts
    # run-tests.sh runs, no more and no fewer. CI's reliability checks after it
    # (static checks, sanitizers, fuzzing) build trees of their own that the image does
    # not use, so the image need not repeat them; all it runs must still be CI's.
    assert scripts_run_by(run_scripts) == scripts_run_by({"scripts/run-tests.sh"})
    assert scripts_run_by(run_scripts) <= ci_scripts()


def test_dockerfile_copies_binaries_that_the_release_preset_builds():
    programs = copied_programs()
    assert set(programs) == {"gearrattle-server", "gearrattle"}
    expected_dir = f"{build_workdir()}/{release_bin_dir()}"
    targets = cmake_executables()
    for name, source in programs.items():
        assert os.path.dirname(source) == expected_dir, source
        assert name in targets, f"no add_executable({name}) in the CMake files"


def test_dockerfile_entrypoint_cmd_and_healthcheck_use_real_programs_and_flags():
    instructions = {k: a for stage, k, a in dockerfile_instructions() if stage == "runtime"}
    entrypoint = exec_form(instructions["ENTRYPOINT"])
    assert entrypoint == ["gearrattle-server"] and entrypoint[0] in copied_programs()
    command = exec_form(instructions["CMD"])
    assert_server_accepts(command)
    health = instructions["HEALTHCHECK"]
    assert "CMD " in health
    probe = exec_form(health.split("CMD ", 1)[1])
    assert_cli_command(probe)
    assert probe[-1] == "health"
    assert port_of(flag_value(probe, "--server")) == port_of(flag_value(command, "--listen"))
    assert str(port_of(flag_value(command, "--listen"))) in instructions["EXPOSE"].split()


def test_dockerfile_runs_as_a_numeric_non_root_user_with_the_cache_on_a_volume():
    instructions = {k: a for stage, k, a in dockerfile_instructions() if stage == "runtime"}
    user, _, group = instructions["USER"].partition(":")
    assert user.isdigit() and int(user) != 0 and group.isdigit() and int(group) != 0
    cache = flag_value(exec_form(instructions["CMD"]), "--cache")
    assert cache.startswith("sqlite:")
    assert os.path.dirname(cache[len("sqlite:"):]) in exec_form(instructions["VOLUME"])


@pytest.mark.skipif(shutil.which("dpkg") is None or shutil.which("readelf") is None,
                    reason="needs Debian's dpkg and binutils' readelf")
def test_runtime_stage_installs_the_package_of_every_library_the_binaries_load():
    installed = runtime_packages() | BASE_IMAGE_PACKAGES
    needs = []  # (program, soname, path)
    for name in copied_programs():
        path = binary(name)
        dynamic = subprocess.run(["readelf", "-d", path], capture_output=True, text=True,
                                 check=True).stdout
        needed = re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", dynamic)
        resolved = dict(re.findall(r"^\s*(\S+) => (\S+)", subprocess.run(
            ["ldd", path], capture_output=True, text=True, check=True).stdout, re.M))
        assert needed
        for soname in needed:
            assert soname in resolved, f"{name}: ldd cannot find {soname}"
            needs.append((name, soname, resolved[soname]))
    packages = owning_packages([path for _, _, path in needs])
    for name, soname, path in needs:
        assert path in packages, f"no Debian package ships {path}"
        assert packages[path] in installed, (
            f"{name} needs {soname} from {packages[path]}, which docker/Dockerfile's "
            f"runtime stage does not install")


def owning_packages(paths):
    """{path: the Debian package that ships it}, trying the /usr-merged spellings."""
    spellings = {}
    for path in paths:
        real = os.path.realpath(path)
        candidates = {path, real}
        for p in (path, real):
            if p.startswith("/usr/lib/"):
                candidates.add(p[len("/usr"):])
            elif p.startswith("/lib/"):
                candidates.add("/usr" + p)
        spellings[path] = candidates
    everything = sorted(set().union(*spellings.values()))
    # One dpkg -S for all (it reads every package's file list each time it runs); it
    # exits 1 when some spelling is unknown, which is expected here.
    result = subprocess.run(["dpkg", "-S", *everything], capture_output=True, text=True)
    owner = {}
    for line in result.stdout.splitlines():
        package, _, shipped = line.partition(": ")
        owner[shipped.strip()] = package.split(":")[0].strip()
    return {path: owner[c] for path, candidates in spellings.items()
            for c in sorted(candidates) if c in owner}


# --- tests: compose.yaml and the balancer ---------------------------------------------

def compose():
    return load_yaml(os.path.join(DOCKER, "compose.yaml"))[0]


def haproxy_config():
    """{(section, name or ""): [words of each line]} of docker/balancer/haproxy.cfg."""
    sections, current = {}, None
    for raw in read(os.path.join(DOCKER, "balancer", "haproxy.cfg")).splitlines():
        line = raw.split("#", 1)[0].rstrip()
        if not line.strip():
            continue
        words = line.split()
        if not raw[0].isspace():  # a section header starts in the first column
            current = (words[0], words[1] if len(words) > 1 else "")
            assert current not in sections, current
            sections[current] = []
        else:
            assert current is not None, raw
            sections[current].append(words)
    return sections


def lines_starting(section, *words):
    return [line for line in section if line[:len(words)] == list(words)]


def test_compose_names_existing_files_services_programs_and_flags():
    services = compose()["services"]
    assert {SERVER_SERVICE, "redis", "balancer"} <= set(services)
    for name, service in services.items():
        assert "build" in service, f"{name}: every image is built here, none is pulled"
        context = os.path.normpath(os.path.join(DOCKER, service["build"]["context"]))
        dockerfile = service["build"].get("dockerfile", "Dockerfile")
        assert os.path.isfile(os.path.join(context, dockerfile)), name
        for volume in service.get("volumes", []):
            source = volume.split(":")[0]
            if source.startswith("."):
                assert os.path.exists(os.path.join(DOCKER, source)), (name, volume)
        for dependency in service.get("depends_on", {}):
            assert dependency in services, (name, dependency)
    server = services[SERVER_SERVICE]
    assert server["deploy"]["replicas"] >= 2
    assert_server_accepts(server["command"])
    # The replicas' health check is the image's HEALTHCHECK (checked against the
    # Dockerfile's --listen above), which a `healthcheck:` here would replace.
    assert "healthcheck" not in server
    listen_port = port_of(flag_value(server["command"], "--listen"))
    runtime = {k: a for stage, k, a in dockerfile_instructions() if stage == "runtime"}
    probe = exec_form(runtime["HEALTHCHECK"].split("CMD ", 1)[1])
    assert port_of(flag_value(probe, "--server")) == listen_port
    assert str(listen_port) in server["expose"]


def test_compose_drain_fits_in_the_stop_grace_period():
    server = compose()["services"][SERVER_SERVICE]
    drain_s = float(server["environment"]["GEARRATTLE_DRAIN_SECONDS"])
    grace_s = float(server["stop_grace_period"].rstrip("s"))
    # 2 s for cancelled calls and 2 s for gRPC's connections after the drain (main.cc).
    assert grace_s > drain_s + 4


def test_compose_redis_is_an_lru_cache_that_the_servers_point_at():
    services = compose()["services"]
    redis = services["redis"]["command"]
    assert redis[0] == "redis-server"
    assert flag_value(redis, "--maxmemory-policy") == "allkeys-lru"
    assert re.fullmatch(r"\d+[kmg]b", flag_value(redis, "--maxmemory"))
    cache = flag_value(services[SERVER_SERVICE]["command"], "--cache")
    match = re.fullmatch(r"redis://([^:/]+):(\d+)", cache)
    assert match, cache
    assert match.group(1) in services
    assert match.group(2) in services[match.group(1)]["expose"]


def test_the_balancer_sends_each_call_round_robin_over_http2_to_the_servers():
    config = haproxy_config()
    (frontend,) = [body for (kind, _), body in config.items() if kind == "frontend"]
    (bind,) = lines_starting(frontend, "bind")
    assert bind[bind.index("proto") + 1] == "h2", bind  # gRPC: HTTP/2 without TLS
    (default_backend,) = lines_starting(frontend, "default_backend")
    backend = config[("backend", default_backend[1])]
    assert lines_starting(backend, "balance") == [["balance", "roundrobin"]]
    # Every server line (the template and its defaults) speaks HTTP/2 to the replicas,
    # is checked, and follows the engine's DNS.
    (defaults,) = lines_starting(backend, "default-server")
    (template,) = lines_starting(backend, "server-template")
    options = defaults[1:] + template[1:]
    assert options[options.index("proto") + 1] == "h2"
    assert "check" in options
    resolvers = options[options.index("resolvers") + 1]
    assert lines_starting(config[("resolvers", resolvers)], "parse-resolv-conf")
    host, port = template[-1].rsplit(":", 1)
    assert host == SERVER_SERVICE
    assert int(port) == port_of(flag_value(server_command(), "--listen"))
    assert int(template[2]) >= compose()["services"][SERVER_SERVICE]["deploy"]["replicas"]

    # The published port is the frontend's, on the host's loopback only.
    (published,) = compose()["services"]["balancer"]["ports"]
    host_ip, container_port = published.split(":")[0], published.rsplit(":", 1)[1]
    assert host_ip == "127.0.0.1", published
    assert int(container_port) == port_of(bind[1])


def test_the_balancer_image_runs_the_config_it_copies():
    instructions = dockerfile_instructions(os.path.join(DOCKER, "balancer", "Dockerfile"))
    copies = [a.split() for _, k, a in instructions if k == "COPY"]
    assert copies == [["haproxy.cfg", "/etc/haproxy/haproxy.cfg"]]
    entrypoint = exec_form([a for _, k, a in instructions if k == "ENTRYPOINT"][0])
    assert entrypoint[0] == "haproxy" and flag_value(entrypoint, "-f") == copies[0][1]
    # The image build itself checks the configuration (haproxy -c).
    assert any(k == "RUN" and a.split()[:2] == ["haproxy", "-c"] for _, k, a in instructions)


def test_the_redis_image_has_what_compose_runs():
    instructions = dockerfile_instructions(os.path.join(DOCKER, "redis", "Dockerfile"))
    installs = " ".join(a for _, k, a in instructions if k == "RUN")
    assert "redis-server" in installs.split()  # brings redis-tools, for redis-cli
    redis = compose()["services"]["redis"]
    assert redis["command"][0] == "redis-server"
    assert redis["healthcheck"]["test"][:2] == ["CMD", "redis-cli"]
    # Without a configuration file Redis refuses other hosts unless protected mode is off.
    assert flag_value(redis["command"], "--protected-mode") == "no"


# --- tests: Kubernetes ---------------------------------------------------------------

def k8s_documents():
    kustomization = load_yaml(os.path.join(K8S, "kustomization.yaml"))[0]
    documents = []
    for resource in kustomization["resources"]:
        path = os.path.join(K8S, resource)
        assert os.path.isfile(path), resource
        documents += load_yaml(path)
    for doc in documents:
        assert doc.get("apiVersion") and doc.get("kind") and doc["metadata"].get("name"), doc
    return {(doc["kind"], doc["metadata"]["name"]): doc for doc in documents}


def test_k8s_lists_only_existing_files_and_every_manifest_in_the_folder():
    listed = set(load_yaml(os.path.join(K8S, "kustomization.yaml"))[0]["resources"])
    present = {n for n in os.listdir(K8S) if n.endswith(".yaml") and n != "kustomization.yaml"}
    assert listed == present
    k8s_documents()


def test_k8s_servers_have_grpc_probes_on_the_listen_port_and_run_as_the_image_user():
    documents = k8s_documents()
    deployment = documents[("Deployment", "gearrattle-server")]
    pod = deployment["spec"]["template"]["spec"]
    (container,) = pod["containers"]
    assert_server_accepts(container["args"])
    assert container["image"].split(":")[0] == compose()["services"][SERVER_SERVICE]["image"].split(":")[0]
    ports = {p["name"]: p["containerPort"] for p in container["ports"]}
    assert ports["grpc"] == port_of(flag_value(container["args"], "--listen"))
    assert ports["metrics"] == port_of(flag_value(container["args"], "--metrics-listen"))
    assert container["readinessProbe"]["grpc"]["port"] == ports["grpc"]
    assert container["readinessProbe"]["grpc"]["service"] == "gearrattle.v1.GearRattle"
    assert container["livenessProbe"]["grpc"]["port"] == ports["grpc"]

    runtime = {k: a for stage, k, a in dockerfile_instructions() if stage == "runtime"}
    assert pod["securityContext"]["runAsNonRoot"] is True
    assert str(pod["securityContext"]["runAsUser"]) == runtime["USER"].split(":")[0]
    mounts = {m["mountPath"] for m in container["volumeMounts"]}
    assert set(exec_form(runtime["VOLUME"])) <= mounts  # writable under a read-only root

    environment = {e["name"]: e.get("value") for e in container["env"]}
    assert pod["terminationGracePeriodSeconds"] > float(environment["GEARRATTLE_DRAIN_SECONDS"]) + 4


def test_k8s_headless_service_selects_the_servers_and_their_named_ports():
    documents = k8s_documents()
    service = documents[("Service", "gearrattle-server")]["spec"]
    assert service["clusterIP"] == "None"
    template = documents[("Deployment", "gearrattle-server")]["spec"]["template"]
    assert service["selector"].items() <= template["metadata"]["labels"].items()
    port_names = {p["name"] for p in template["spec"]["containers"][0]["ports"]}
    assert {p["targetPort"] for p in service["ports"]} <= port_names


def test_k8s_redis_is_an_lru_cache_at_the_address_the_servers_use():
    documents = k8s_documents()
    (server,) = documents[("Deployment", "gearrattle-server")]["spec"]["template"]["spec"]["containers"]
    match = re.fullmatch(r"redis://([^:/]+):(\d+)", flag_value(server["args"], "--cache"))
    assert match
    service = documents[("Service", match.group(1))]
    assert int(match.group(2)) in [p["port"] for p in service["spec"]["ports"]]
    redis_pod = documents[("Deployment", match.group(1))]["spec"]["template"]
    assert service["spec"]["selector"].items() <= redis_pod["metadata"]["labels"].items()
    (redis,) = redis_pod["spec"]["containers"]
    assert flag_value(redis["args"], "--maxmemory-policy") == "allkeys-lru"
    assert re.fullmatch(r"\d+[kmg]b", flag_value(redis["args"], "--maxmemory"))
