"""The example CI pipeline (examples/ci), checked statically on every ctest run.

The pipeline itself runs in the container tests (tests/container/test_ci_example.py);
here: the workflow parses and its steps call scripts that exist, pass `bash -n` (and
shellcheck, where installed) and take the arguments the steps give; the check step asks
the image's CLI for exactly the flags `gearrattle check` has; every pinned reference has
the request it was pinned from.
"""

import glob
import os
import re
import shlex
import shutil
import subprocess

import pytest
import yaml

from test_deploy_files import REPO, binary

CI = os.path.join(REPO, "examples", "ci")
SCRIPTS = sorted(glob.glob(os.path.join(CI, "*.sh")))


def steps():
    with open(os.path.join(CI, "github-actions.yml"), encoding="utf-8") as f:
        workflow = yaml.safe_load(f)
    (job,) = workflow["jobs"].values()
    return job["steps"]


def usage_arguments(script):
    """The number of arguments a script's usage line names."""
    with open(script, encoding="utf-8") as f:
        (usage,) = re.findall(r'echo "usage: \$0 ([A-Z ]+)"', f.read())
    return len(usage.split())


def test_every_script_step_names_a_script_with_its_arguments():
    called = []
    for step in steps():
        if "run" not in step or not step["run"].startswith("bash examples/ci/"):
            continue
        words = shlex.split(step["run"])
        script = os.path.join(REPO, words[1])
        assert os.path.isfile(script), step
        assert len(words) - 2 == usage_arguments(script), step
        called.append(os.path.basename(script))
    assert called == ["start-server.sh", "check-references.sh", "stop-server.sh"]


@pytest.mark.parametrize("script", SCRIPTS, ids=os.path.basename)
def test_the_scripts_parse(script):
    subprocess.run(["bash", "-n", script], check=True)
    if shutil.which("shellcheck"):
        result = subprocess.run(["shellcheck", script], capture_output=True, text=True)
        assert result.returncode == 0, result.stdout


def test_the_check_script_uses_only_flags_check_has():
    with open(os.path.join(CI, "check-references.sh"), encoding="utf-8") as f:
        script = f.read()
    check_help = subprocess.run([binary("gearrattle"), "check", "--help"], capture_output=True,
                                text=True, check=True).stdout
    flags = set(re.findall(r"(--[a-z-]+)", script.split(" check ", 1)[1].split("||")[0]))
    assert flags == {"--reference", "--junit", "--only-failures"}
    for flag in flags:
        assert flag in check_help, flag


def test_every_pinned_reference_has_the_request_it_was_pinned_from():
    references = {os.path.basename(p) for p in glob.glob(os.path.join(CI, "references", "*.json"))}
    requests = {os.path.basename(p) for p in glob.glob(os.path.join(CI, "requests", "*.json"))}
    assert references == requests
    assert {"steady.json", "branch.json", "lyapunov.json", "gearbox.json"} <= references
