"""End-to-end: reference runs as a CI pipeline makes them, through a real server and CLI.

`gearrattle pin` writes a reference from a run (every result kind the CLI prints as JSON),
with the server's versions; `gearrattle check` re-runs it: green when nothing moved, exit
4 naming the field when something did, a JUnit report that parses as XML with the right
counts, and a warning when the server's versions are not the pinned ones.
"""

import glob
import json
import os
import xml.etree.ElementTree as ElementTree

import pytest

# The branch of docs/dynamics.md: GSLD at alpha 5 from 2 to 9 kHz, with two folds and two
# grazings (78 points).
BRANCH = ["continue", "--param", "frequency_hz", "--from", "2000", "--to", "9000",
          "--damping", "linear", "--load-ratio", "5"]
CHAOTIC = ["lyapunov", "--frequency-hz", "1000", "--load-ratio", "0.3"]

# The two-mesh idler train of docs/systems.md, a coupled system of two coordinates.
SYSTEMS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples",
                       "systems")
IDLER_TRAIN = os.path.join(SYSTEMS, "idler_train.json")
NLVIB = os.path.join(SYSTEMS, "nlvib_two_dof.json")  # NLvib's two-DOF oscillator with a stop
# The driveline of examples/drivelines: input, idler and output on two meshes (periodic).
DRIVELINE_IDLER = os.path.join(SYSTEMS, "..", "drivelines", "idler_train.json")

# One small run of every kind the CLI prints as JSON.
EVERY_KIND = {
    "steady": ["steady", "--load-ratio", "0.996", "--damping", "linear"],
    "sweep": ["sweep", "--param", "load_ratio", "--from", "0.3", "--to", "1.2", "--steps", "4"],
    "orbit": ["orbit", "--load-ratio", "0.5"],
    "continue": BRANCH,
    "lyapunov": CHAOTIC,
    "bifurcation": ["bifurcation", "--param", "frequency_hz", "--values", "3000,3050",
                    "--strobe-points", "6"],
    # 2400 Hz: both meshes open and close once a period (impacts on every clearance).
    "system_steady": ["steady", "--system", IDLER_TRAIN, "--frequency-hz", "2400"],
    "system_continue": ["continue", "--system", IDLER_TRAIN, "--param", "frequency_hz",
                        "--from", "2400", "--to", "2200"],
    "system_lyapunov": ["lyapunov", "--system", IDLER_TRAIN, "--frequency-hz", "2400",
                        "--transient-periods", "200", "--periods", "2000"],
    "system_orbit": ["orbit", "--system", NLVIB],
    "system_bifurcation": ["bifurcation", "--system", IDLER_TRAIN, "--param", "frequency_hz",
                           "--values", "2300,2400", "--strobe-points", "4"],
    # A basin's grid (two starts) of NLvib's oscillator, where two attractors coexist.
    "system_sweep": ["sweep", "--system", NLVIB, "--frequency-hz", "0.12", "--param",
                     "initial_state.q[q1]", "--values=-1,0,1", "--outer-param",
                     "initial_state.v[0]", "--outer-values=-1,1"],
    "driveline": ["driveline", "--file", DRIVELINE_IDLER],
}

# A driveline's dynamics, served as its resolved system: each re-runs from its params.
GEARED_ROTOR = os.path.join(SYSTEMS, "..", "drivelines", "geared_rotor.json")
DRIVELINE_DYNAMICS = {
    "system_continue": ["continue", "--driveline", GEARED_ROTOR, "--param", "excitation_scale",
                        "--from", "1", "--to", "0.8", "--max-points", "4"],
    "system_lyapunov": ["lyapunov", "--driveline", GEARED_ROTOR, "--transient-periods", "50",
                        "--periods", "100"],
    "system_bifurcation": ["bifurcation", "--driveline", GEARED_ROTOR, "--param",
                           "excitation_scale", "--values", "0.9,1", "--strobe-points", "4"],
}


def run_json(cli, server, arguments, path):
    """Saves the --json output of `arguments` to `path`."""
    result = cli(*arguments, "--json", server=server.address)
    assert result.returncode == 0, result.stderr
    path.write_text(result.stdout)
    return path


def pin(cli, server, source, path):
    result = cli("pin", "--reference", source, "--output", path, server=server.address)
    assert result.returncode == 0, result.stdout + result.stderr
    return json.loads(path.read_text())


def check(cli, server, reference, *flags):
    return cli("check", "--reference", reference, *flags, server=server.address)


def assert_one_mismatch(cli, server, reference, field):
    """Checks `reference`: exit 4 with one mismatch, on `field`."""
    result = check(cli, server, reference, "--only-failures")
    assert result.returncode == 4, result.stdout + result.stderr
    mismatches = [line for line in result.stdout.splitlines() if "MISMATCH" in line]
    assert len(mismatches) == 1 and field in mismatches[0], result.stdout
    return result


def summary(result):
    lines = [line for line in result.stdout.splitlines() if line.startswith("check: ")]
    assert len(lines) == 1, result.stdout
    return lines[0]


@pytest.fixture(scope="module")
def pinned_branch(cli, server, tmp_path_factory):
    directory = tmp_path_factory.mktemp("branch")
    saved = run_json(cli, server, BRANCH, directory / "branch.jsonl")
    return pin(cli, server, saved, directory / "branch.json")


@pytest.mark.parametrize("kind", EVERY_KIND)
def test_every_kind_pins_from_its_output_and_rechecks_green(cli, server, tmp_path, kind):
    saved = run_json(cli, server, EVERY_KIND[kind], tmp_path / "saved.jsonl")
    # The saved output itself is a reference ...
    result = check(cli, server, saved)
    assert result.returncode == 0, result.stdout + result.stderr
    # ... and so is what pin writes from it, with every case's kind named.
    reference = pin(cli, server, saved, tmp_path / "pinned.json")
    assert {case["kind"] for case in reference["cases"]} == {kind}
    result = check(cli, server, tmp_path / "pinned.json")
    assert result.returncode == 0, result.stdout + result.stderr
    cases = len(reference["cases"])
    assert summary(result).startswith(f"check: {cases} case(s): {cases} passed, 0 failed")


def test_a_pinned_branch_is_compared_point_by_point_events_included(cli, server, tmp_path,
                                                                   pinned_branch):
    expected = pinned_branch["cases"][0]["expected"]
    assert len(expected) == 78
    assert [p["event"] for p in expected if p["event"]] == ["grazing", "fold", "fold", "grazing"]
    reference = tmp_path / "branch.json"
    reference.write_text(json.dumps(pinned_branch))
    result = check(cli, server, reference)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "point[77].x_max_m" in result.stdout  # every point's fields are rows of the table
    assert "point[26].event" in result.stdout


def test_a_perturbed_branch_point_fails_with_4_naming_the_field(cli, server, tmp_path,
                                                               pinned_branch):
    perturbed = json.loads(json.dumps(pinned_branch))
    point = perturbed["cases"][0]["expected"][12]
    point["x_max_m"] *= 1 + 1e-6  # 6e-11 m, far beyond 1e-9 b = 5e-14 m
    reference = tmp_path / "perturbed.json"
    reference.write_text(json.dumps(perturbed))
    result = assert_one_mismatch(cli, server, reference, "point[12].x_max_m")
    assert "0 passed, 1 failed" in summary(result)


def test_a_perturbed_system_coordinate_fails_with_4_naming_the_nested_field(cli, server,
                                                                             tmp_path):
    saved = run_json(cli, server, EVERY_KIND["system_steady"], tmp_path / "saved.json")
    reference = pin(cli, server, saved, tmp_path / "pinned.json")
    expected = reference["cases"][0]["expected"]
    assert expected["clearances"][0]["entries_upper"] + expected["clearances"][0][
        "entries_lower"] > 0, "the case should impact"
    # 1e-7 of the idler's excursion, far beyond the 1e-9 of it that the default allows.
    expected["coordinates"][0]["rms"] *= 1 + 1e-7
    perturbed = tmp_path / "perturbed.json"
    perturbed.write_text(json.dumps(reference))
    assert_one_mismatch(cli, server, perturbed, "coordinates[0].rms")


@pytest.mark.parametrize("kind", DRIVELINE_DYNAMICS)
def test_a_drivelines_dynamics_recheck_green_from_their_params(cli, server, tmp_path, kind):
    saved = run_json(cli, server, DRIVELINE_DYNAMICS[kind], tmp_path / "saved.jsonl")
    first = json.loads(saved.read_text().splitlines()[0])
    assert first["kind"] == kind and "driveline" in first["params"], first["params"].keys()
    result = check(cli, server, saved)
    assert result.returncode == 0, result.stdout + result.stderr


def test_a_perturbed_driveline_order_fails_with_4_naming_the_body_and_order(cli, server, tmp_path):
    saved = run_json(cli, server, EVERY_KIND["driveline"], tmp_path / "saved.json")
    reference = pin(cli, server, saved, tmp_path / "pinned.json")
    case = reference["cases"][0]
    assert "resolved_system" not in case["expected"] and "system_result" not in case["expected"]
    order = case["expected"]["driveline"]["bodies"][1]["orders"][2]
    # 1e-6 of the order's own angle: its bound is 1e-9 of the larger of that angle and the
    # idler's relative excursion, a few times the angle here.
    order["angle_rad"] *= 1 + 1e-6
    perturbed = tmp_path / "perturbed.json"
    perturbed.write_text(json.dumps(reference))
    assert_one_mismatch(cli, server, perturbed, "driveline.bodies[1].orders[2].angle_rad")


def test_an_event_found_at_another_point_is_a_mismatch(cli, server, tmp_path, pinned_branch):
    moved = json.loads(json.dumps(pinned_branch))
    points = moved["cases"][0]["expected"]
    fold = next(i for i, p in enumerate(points) if p["event"] == "fold")
    points[fold]["event"], points[fold + 1]["event"] = None, "fold"
    reference = tmp_path / "moved.json"
    reference.write_text(json.dumps(moved))
    result = check(cli, server, reference, "--only-failures")
    assert result.returncode == 4
    assert f"point[{fold}].event" in result.stdout and f"point[{fold + 1}].event" in result.stdout


def test_the_junit_report_parses_with_one_testcase_per_case_and_the_counts(cli, server,
                                                                           tmp_path,
                                                                           pinned_branch):
    chaotic = pin(cli, server, run_json(cli, server, CHAOTIC, tmp_path / "chaotic.json"),
                  tmp_path / "chaotic.pinned.json")
    branch, perturbed = (json.loads(json.dumps(pinned_branch["cases"][0])) for _ in range(2))
    perturbed["name"] = "perturbed branch"
    perturbed["expected"][40]["strobe_x_m"] += 1e-9
    unrunnable = {"name": "rejected <input> & co", "params": {"mesh_stiffness": -1},
                  "expected": {"status": "double_sided"}}
    reference = tmp_path / "references.json"
    reference.write_text(json.dumps({"pinned": pinned_branch["pinned"], "cases": [
        branch, chaotic["cases"][0], perturbed, unrunnable]}))
    report = tmp_path / "junit.xml"

    result = check(cli, server, reference, "--junit", report, "--only-failures")
    assert result.returncode == 3, result.stdout + result.stderr  # a case not run outranks 4
    assert summary(result).startswith("check: 4 case(s): 2 passed, 1 failed, 1 error(s);")

    suites = ElementTree.parse(report).getroot()
    assert suites.tag == "testsuites"
    (suite,) = suites.findall("testsuite")
    assert suite.get("name") == "references"
    for element in (suites, suite):
        assert (element.get("tests"), element.get("failures"), element.get("errors")) == \
            ("4", "1", "1")
    cases = {case.get("name"): case for case in suite.findall("testcase")}
    assert list(cases) == ["branch", "chaotic", "perturbed branch", "rejected <input> & co"]
    assert cases["branch"].get("classname") == "gearrattle.check.continue"
    assert cases["chaotic"].get("classname") == "gearrattle.check.lyapunov"
    assert not list(cases["branch"]) and not list(cases["chaotic"])
    (failure,) = cases["perturbed branch"].findall("failure")
    assert failure.get("message") == "1 field(s) differ: point[40].strobe_x_m"
    assert failure.text.startswith("point[40].strobe_x_m: expected ")
    (error,) = cases["rejected <input> & co"].findall("error")
    assert "INVALID_ARGUMENT" in error.text and "--mesh-stiffness" in error.text
    properties = {p.get("name"): p.get("value") for p in suite.iter("property")}
    assert properties["pinned_model_version"] == properties["server_model_version"]


def test_pin_records_the_server_versions_and_check_warns_when_they_differ(cli, server,
                                                                          tmp_path,
                                                                          pinned_branch):
    described = json.loads(cli("describe", "--json", server=server.address).stdout)
    for key in ("model_version", "solver_version", "sundials_version", "server_version"):
        assert pinned_branch["pinned"][key] == described[key]

    stale = json.loads(json.dumps(pinned_branch))
    stale["pinned"]["model_version"] = "gearrattle-model-0"
    stale["pinned"]["solver_version"] = "gearrattle-solvers-0"
    reference = tmp_path / "stale.json"
    reference.write_text(json.dumps(stale))
    report = tmp_path / "junit.xml"
    result = check(cli, server, reference, "--junit", report, "--only-failures")
    # The results still agree: a warning, not a failure.
    assert result.returncode == 0, result.stdout + result.stderr
    assert ("warning: model version differs: pinned 'gearrattle-model-0', the server runs "
            f"'{described['model_version']}'") in result.stderr
    assert "warning: solver version differs" in result.stderr
    assert "the server's model version differs from the pinned one" in summary(result)
    system_err = ElementTree.parse(report).getroot().find("testsuite/system-err").text
    assert "model version differs" in system_err


def test_a_lyapunov_verdict_is_exact_and_its_exponents_statistical(cli, server, tmp_path):
    pinned = pin(cli, server, run_json(cli, server, CHAOTIC, tmp_path / "l.json"),
                 tmp_path / "l.pinned.json")
    expected = pinned["cases"][0]["expected"]
    assert expected["verdict"] == "chaotic"
    reference = tmp_path / "edited.json"

    def check_with(**changes):
        edited = json.loads(json.dumps(pinned))
        edited["cases"][0]["expected"].update(changes)
        reference.write_text(json.dumps(edited))
        return check(cli, server, reference, "--only-failures")

    # Within 10 |lambda_1| / sqrt(10^4): what another trajectory on the attractor gives.
    assert check_with(lyapunov_max=expected["lyapunov_max"] * 1.05).returncode == 0
    result = check_with(lyapunov_max=expected["lyapunov_max"] * 1.2)
    assert result.returncode == 4 and "lyapunov_max" in result.stdout
    result = check_with(verdict="quasi_periodic")
    assert result.returncode == 4 and "verdict" in result.stdout
    # A chaotic trajectory's last state is not a result: not compared, and said so.
    result = check(cli, server, tmp_path / "l.pinned.json")
    assert "final_state_x_m" in result.stdout and "not compared" in result.stdout


def test_pin_runs_requests_alone_and_keeps_their_tolerances(cli, server, tmp_path):
    requests = tmp_path / "requests.json"
    requests.write_text(json.dumps({"cases": [
        {"name": "alpha_0.996", "params": {"load_ratio": 0.996, "damping": "linear"},
         "tolerances": {"x_max_m": 1e-12}},
        {"name": "branch", "kind": "continue",
         "params": {"damping": "linear", "load_ratio": 5, "continuation": {
             "parameter": "frequency_hz", "start": 2000, "stop": 9000}}},
    ]}))
    # Without expected values there is nothing to check ...
    assert check(cli, server, requests).returncode == 2
    # ... until pin has run them.
    reference = pin(cli, server, requests, tmp_path / "pinned.json")
    assert [case["name"] for case in reference["cases"]] == ["alpha_0.996", "branch"]
    assert reference["cases"][0]["tolerances"] == {"x_max_m": 1e-12}
    assert len(reference["cases"][1]["expected"]) == 78
    # The server's defaults are written in, so the reference no longer depends on them.
    assert reference["cases"][0]["params"]["mesh_stiffness"] == 1e8
    assert reference["cases"][1]["params"]["continuation"]["max_points"] == 200
    result = check(cli, server, tmp_path / "pinned.json", "--only-failures")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "x_max_m" not in result.stdout  # only failures listed
    assert "<= 1e-12 (file)" in check(cli, server, tmp_path / "pinned.json").stdout


def test_pin_writes_nothing_when_a_case_cannot_run(cli, server, tmp_path):
    output = tmp_path / "pinned.json"
    output.write_text("previous")
    requests = tmp_path / "requests.json"
    requests.write_text(json.dumps({"cases": [{"name": "bad", "params": {"damping_ratio": 1.5}}]}))
    result = cli("pin", "--reference", requests, "--output", output, server=server.address)
    assert result.returncode == 3 and "--damping-ratio" in result.stderr
    assert output.read_text() == "previous"


# ---------------------------------------------------------------------------------
# A gearbox: one run, reported as a case per gear and one for the totals.

GEARBOX = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples",
                       "gearbox", "idle_5speed.json")
GEAR_NAMES = ["1st", "2nd", "3rd", "5th", "reverse idler"]


@pytest.fixture(scope="module")
def pinned_gearbox(cli, server, tmp_path_factory):
    directory = tmp_path_factory.mktemp("gearbox")
    saved = run_json(cli, server, ["gearbox", "--file", GEARBOX], directory / "idle.jsonl")
    return pin(cli, server, saved, directory / "idle.json")


def test_a_saved_gearbox_rechecks_green_a_case_per_gear_and_the_total(cli, server, tmp_path):
    saved = run_json(cli, server, ["gearbox", "--file", GEARBOX], tmp_path / "idle.jsonl")
    report = tmp_path / "junit.xml"
    result = check(cli, server, saved, "--junit", report)
    assert result.returncode == 0, result.stdout + result.stderr
    assert summary(result).startswith("check: 6 case(s): 6 passed, 0 failed, 0 error(s);")
    suite = ElementTree.parse(report).getroot().find("testsuite")
    assert (suite.get("tests"), suite.get("failures"), suite.get("errors")) == ("6", "0", "0")
    names = [case.get("name") for case in suite.findall("testcase")]
    # In the order the server finished the gears, then the total.
    assert sorted(names[:-1]) == sorted(f"idle/{name}" for name in GEAR_NAMES)
    assert names[-1] == "idle/total"
    assert {case.get("classname") for case in suite.findall("testcase")} == \
        {"gearrattle.check.gearbox"}


def test_a_pinned_gearbox_keeps_its_file_and_rechecks_green(cli, server, tmp_path,
                                                            pinned_gearbox):
    (case,) = pinned_gearbox["cases"]
    assert case["kind"] == "gearbox"
    # The request is a gearbox file again, every gear's model with the server's defaults.
    assert [gear["name"] for gear in case["params"]["gears"]] == GEAR_NAMES
    assert all(gear["shaft_speed_rpm"] == 800.0 for gear in case["params"]["gears"])
    assert [line.get("name", "total") for line in case["expected"]][-1] == "total"
    reference = tmp_path / "idle.json"
    reference.write_text(json.dumps(pinned_gearbox))
    result = check(cli, server, reference, "--only-failures")
    assert result.returncode == 0, result.stdout + result.stderr
    assert summary(result).startswith("check: 6 case(s): 6 passed")
    # The pinned file runs as a gearbox file of its own.
    gearbox_file = tmp_path / "gearbox.json"
    gearbox_file.write_text(json.dumps(case["params"]))
    assert cli("gearbox", "--file", gearbox_file, server=server.address).returncode == 0


def test_a_perturbed_gear_fails_with_4_naming_the_gear_and_the_field(cli, server, tmp_path,
                                                                    pinned_gearbox):
    perturbed = json.loads(json.dumps(pinned_gearbox))
    lines = perturbed["cases"][0]["expected"]
    third = next(line for line in lines if line.get("name") == "3rd")
    third["impact_velocity_rms_m_s"] *= 1 + 1e-6
    total = next(line for line in lines if line.get("total"))
    # The reverse idler does not settle: the totals' sums are not compared, their counts are.
    assert total["included"] > total["converged"]
    total["converged"] -= 1
    reference = tmp_path / "perturbed.json"
    reference.write_text(json.dumps(perturbed))
    report = tmp_path / "junit.xml"
    result = check(cli, server, reference, "--only-failures", "--junit", report)
    assert result.returncode == 4, result.stdout + result.stderr
    mismatches = [line.split() for line in result.stdout.splitlines() if "MISMATCH" in line]
    assert [(row[0], row[1]) for row in mismatches] == [
        ("idle/3rd", "impact_velocity_rms_m_s"), ("idle/total", "converged")]
    assert "4 passed, 2 failed" in summary(result)
    suite = ElementTree.parse(report).getroot().find("testsuite")
    assert (suite.get("tests"), suite.get("failures")) == ("6", "2")
    failures = {case.get("name"): case.find("failure").get("message")
                for case in suite.findall("testcase") if case.find("failure") is not None}
    assert failures == {"idle/3rd": "1 field(s) differ: impact_velocity_rms_m_s",
                        "idle/total": "1 field(s) differ: converged"}


def test_a_gear_missing_from_the_rerun_is_a_failing_case_of_its_own(cli, server, tmp_path,
                                                                   pinned_gearbox):
    fewer = json.loads(json.dumps(pinned_gearbox))
    fewer["cases"][0]["params"]["gears"] = [
        gear for gear in fewer["cases"][0]["params"]["gears"] if gear["name"] != "5th"]
    reference = tmp_path / "fewer.json"
    reference.write_text(json.dumps(fewer))
    result = check(cli, server, reference, "--only-failures")
    assert result.returncode == 4
    assert any(line.startswith("idle/5th") and "(not in the re-run)" in line
               for line in result.stdout.splitlines()), result.stdout


# ---------------------------------------------------------------------------------
# The pinned references of the example pipeline (examples/ci) are current: they re-check
# green here, without a version warning, and pinning their requests again gives them back.

CI_EXAMPLE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples",
                          "ci")
CI_REFERENCES = sorted(glob.glob(os.path.join(CI_EXAMPLE, "references", "*.json")))


@pytest.mark.parametrize("reference", CI_REFERENCES, ids=os.path.basename)
def test_the_example_pipelines_references_are_current(cli, server, tmp_path, reference):
    result = check(cli, server, reference, "--only-failures")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "warning" not in result.stderr
    requests = os.path.join(CI_EXAMPLE, "requests", os.path.basename(reference))
    again = pin(cli, server, requests, tmp_path / "again.json")
    with open(reference, encoding="utf-8") as f:
        committed = json.load(f)
    assert again["cases"] == committed["cases"], (
        f"{reference} is not what `gearrattle pin --reference {requests}` gives today; "
        "pin it again (examples/ci/README.md)")
