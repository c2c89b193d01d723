"""The example CI pipeline of examples/ci, its steps run as the workflow writes them.

examples/ci/github-actions.yml builds the server image from docker/Dockerfile, starts it,
re-runs the pinned references with `gearrattle check` (the CLI of the same image) and
publishes the JUnit reports. Here every `run` step but the build runs as written, with
podman, against the image scripts/run-container-tests.sh has just built from the same
Dockerfile: the server becomes healthy, every reference passes, each report parses with
one test case per reference case and none failing, and a perturbed reference fails the
check step's script with exit 4, naming the field in its report.
"""

import glob
import json
import os
import shutil
import subprocess
import xml.etree.ElementTree as ElementTree

import pytest
import yaml

import podman

REPO = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
CI = os.path.join(REPO, "examples", "ci")
REFERENCES = os.path.join(CI, "references")


def job():
    with open(os.path.join(CI, "github-actions.yml"), encoding="utf-8") as f:
        (only,) = yaml.safe_load(f)["jobs"].values()
    return only


def step(name):
    (found,) = [s for s in job()["steps"] if s.get("name") == name]
    return found


def run(command, environment, timeout_s=600):
    return subprocess.run(["bash", "-euo", "pipefail", "-c", command], cwd=REPO, env=environment,
                          capture_output=True, text=True, timeout=timeout_s)


@pytest.fixture(scope="module")
def pipeline(tmp_path_factory):
    """The job's environment with this run's image, container name, port and report
    directory, and podman for docker; the server started by the job's own step, and
    stopped by its own step at the end."""
    environment = dict(os.environ, **{key: str(value) for key, value in job()["env"].items()})
    environment.update({
        "IMAGE": podman.SERVER_IMAGE,
        "CONTAINER_NAME": podman.name("ci"),
        "PORT": str(podman.free_port()),
        "REPORTS": str(tmp_path_factory.mktemp("reports")),
        "CONTAINER_ENGINE": "podman",
        "GEARRATTLE_CI_RUN_OPTIONS": f"--label {podman.LABEL}={podman.PREFIX}",
    })
    started = run(step("Start the server")["run"], environment)
    try:
        assert started.returncode == 0, started.stdout + started.stderr
        yield environment
    finally:
        stopped = run(step("Stop the server")["run"], environment)
        podman.remove_container(environment["CONTAINER_NAME"])  # whatever the step did
    assert stopped.returncode == 0, stopped.stdout + stopped.stderr


def test_every_run_step_but_the_image_build_is_run_here():
    runs = [s["name"] for s in job()["steps"] if "run" in s]
    assert runs == ["Build the server image", "Start the server", "Check the pinned references",
                    "Stop the server"]
    # The build is the one this script did: the same Dockerfile, from the repository root.
    assert step("Build the server image")["run"].startswith("docker build -f docker/Dockerfile ")
    assert step("Build the server image")["run"].endswith(" .")
    # What the publishing steps read is what the check step writes.
    assert step("Publish the JUnit reports")["with"]["report_paths"] == "${{ env.REPORTS }}/*.xml"
    assert step("Check the pinned references")["run"].endswith('"$REPORTS"')


def cases_in(reference_path):
    """The test cases `check` reports for a pinned reference: one per case, and for a
    gearbox one per gear and one for its totals."""
    with open(reference_path, encoding="utf-8") as f:
        cases = json.load(f)["cases"]
    return sum(len(case["expected"]) if case["kind"] == "gearbox" else 1 for case in cases)


def test_the_check_step_passes_and_writes_a_report_per_reference(pipeline):
    result = run(step("Check the pinned references")["run"], pipeline)
    assert result.returncode == 0, result.stdout + result.stderr
    references = sorted(glob.glob(os.path.join(REFERENCES, "*.json")))
    assert {os.path.basename(p) for p in references} >= {"steady.json", "branch.json",
                                                          "lyapunov.json", "gearbox.json"}
    reports = sorted(glob.glob(os.path.join(pipeline["REPORTS"], "*.xml")))
    assert [os.path.basename(p)[:-4] for p in reports] == \
        [os.path.basename(p)[:-5] for p in references]
    for reference, report in zip(references, reports):
        suite = ElementTree.parse(report).getroot().find("testsuite")
        assert suite.get("tests") == str(cases_in(reference)), report
        assert (suite.get("failures"), suite.get("errors")) == ("0", "0"), report
        # Pinned on a server of the same versions: nothing to warn about.
        assert suite.find("system-err") is None, report
    assert "exit 0" in result.stdout


def test_a_perturbed_reference_fails_the_check_script_with_4(pipeline, tmp_path):
    references = tmp_path / "references"
    references.mkdir()
    shutil.copy(os.path.join(REFERENCES, "steady.json"), references)
    with open(os.path.join(REFERENCES, "branch.json"), encoding="utf-8") as f:
        branch = json.load(f)
    branch["cases"][0]["expected"][30]["x_min_m"] *= 1 + 1e-6
    (references / "branch.json").write_text(json.dumps(branch))
    reports = tmp_path / "reports"

    result = run(f'bash examples/ci/check-references.sh "$IMAGE" "$PORT" {references} {reports}',
                 pipeline)
    assert result.returncode == 4, result.stdout + result.stderr
    assert "point[30].x_min_m" in result.stdout  # --only-failures: the one row printed
    suite = ElementTree.parse(reports / "branch.xml").getroot().find("testsuite")
    assert (suite.get("tests"), suite.get("failures")) == ("1", "1")
    assert suite.find("testcase/failure").get("message") == "1 field(s) differ: point[30].x_min_m"
    # The other file was checked all the same, and passed.
    steady = ElementTree.parse(reports / "steady.xml").getroot().find("testsuite")
    assert steady.get("failures") == "0"
