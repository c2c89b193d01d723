"""End-to-end: the real gearrattle CLI against a real gearrattle-server with a SQLite cache.

Covers the contracts that scripts rely on: the keys and types of `steady --json`, the
cache (hit on repeat, kept across a restart), streamed CSV, ordered sweep output, `check`
with its exit code 4 (also for a case that compares nothing), and the exit codes 2
(usage), 3 (server or RPC error, also for sweep points that failed) and 5 (output that
could not be written: /dev/full). Outcomes the real server cannot be made to produce on
demand (solver_failure, cancelled points) come from a small in-process fake server.
"""

import concurrent.futures
import csv
import io
import json
import os
import socket
import subprocess

import pytest

REPOSITORY = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
PUBLIC_REFERENCE = os.environ.get(
    "GEARRATTLE_REFERENCE", os.path.join(REPOSITORY, "tests", "data", "public_reference.json"))

# The steady --json keys and their JSON types (int is accepted where a float is expected:
# JSON does not tell 600 from 600.0).
NUMBER = (int, float)
STEADY_KEYS = {
    "status": str, "converged": bool, "outcome": str, "periods_to_converge": int,
    "multiplicity": int, "x_max_m": NUMBER, "x_min_m": NUMBER, "a_max_m_s2": NUMBER,
    "a_min_m_s2": NUMBER, "x_rms_m": NUMBER, "a_rms_m_s2": NUMBER, "entries_driving": int,
    "entries_driven": int, "fraction_driving_contact": NUMBER, "fraction_free_flight": NUMBER,
    "fraction_driven_contact": NUMBER, "peak_damping_force_n": NUMBER,
    "peak_stiffness_force_n": NUMBER, "strobe_x_m": NUMBER, "strobe_v_m_s": NUMBER,
    "cache_key": str, "cache_hit": bool, "params": dict,
}
STATUSES = {"double_sided", "single_sided_driving", "single_sided_driven", "non_impact",
            "no_contact"}


def steady_json(cli, server, *flags):
    result = cli("steady", "--json", *flags, server=server.address)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert len(lines) == 1, "steady --json prints exactly one JSON object on one line"
    return json.loads(lines[0])


def closed_port():
    """A port nothing listens on: bound, then released (a race only with another binder)."""
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_health_reports_serving(cli, server):
    result = cli("health", server=server.address)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "SERVING"


def test_health_knows_the_service_by_name_and_nothing_else(cli, server):
    result = cli("health", "--service", "gearrattle.v1.GearRattle", server=server.address)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == "SERVING"
    unknown = cli("health", "--service", "no.such.Service", server=server.address)
    assert unknown.returncode == 3


def test_steady_json_has_every_key_with_its_type(cli, server):
    output = steady_json(cli, server, "--damping", "nonlinear", "--load-ratio", "0.5")
    for key, expected_type in STEADY_KEYS.items():
        assert key in output, f"missing key {key}"
        assert isinstance(output[key], expected_type), f"{key} = {output[key]!r}"
        if expected_type is int:
            assert not isinstance(output[key], bool), key
    assert output["status"] in STATUSES
    assert len(output["cache_key"]) == 64


def test_paper_case_alpha_half_nonlinear_is_double_sided(cli, server):
    # The paper's first case: GSND, alpha = 0.5, every other input at its default.
    output = steady_json(cli, server, "--damping", "nonlinear", "--load-ratio", "0.5")
    assert output["status"] == "double_sided"
    assert output["converged"] is True
    assert output["entries_driving"] > 0 and output["entries_driven"] > 0
    assert output["x_max_m"] > output["params"]["half_backlash_m"]
    assert output["x_min_m"] < -output["params"]["half_backlash_m"]
    # params pin the run: every default is spelled out.
    for key in ("damping", "load_ratio", "mean_force", "frequency_hz", "half_backlash_m",
                "mesh_stiffness", "damping_ratio", "solver"):
        assert key in output["params"], key


def test_repeat_is_a_cache_hit_with_the_same_key(cli, server):
    flags = ("--load-ratio", "0.61", "--phase-rad", "0.25")  # not used by any other test
    first = steady_json(cli, server, *flags)
    second = steady_json(cli, server, *flags)
    assert first["cache_hit"] is False
    assert second["cache_hit"] is True
    assert first["cache_key"] == second["cache_key"]
    assert first["x_max_m"] == second["x_max_m"]


def test_cache_survives_a_server_restart_on_the_same_sqlite_file(cli, server):
    flags = ("--load-ratio", "0.73", "--damping", "linear")
    before = steady_json(cli, server, *flags)
    assert before["cache_hit"] is False
    server.restart()  # same sqlite file, new process, new port
    after = steady_json(cli, server, *flags)
    assert after["cache_hit"] is True
    assert after["cache_key"] == before["cache_key"]
    assert after["strobe_x_m"] == before["strobe_x_m"]


def test_simulate_streams_csv_with_units_in_the_header(cli, server, tmp_path):
    events_path = tmp_path / "events.csv"
    result = cli("simulate", "--t-end", "0.05", "--sample-dt", "1e-4", "--events", events_path,
                 server=server.address)
    assert result.returncode == 0, result.stderr
    rows = list(csv.reader(io.StringIO(result.stdout)))
    assert rows[0] == ["t_s", "x_m", "v_m_s", "a_m_s2", "damping_force_n",
                       "stiffness_force_n", "region"]
    samples = rows[1:]
    assert len(samples) == 501  # t = 0, 1e-4, ..., 0.05: both ends included
    assert float(samples[0][0]) == 0.0
    assert float(samples[-1][0]) == pytest.approx(0.05, abs=1e-15)
    assert {row[6] for row in samples} <= {"-1", "0", "1"}
    times = [float(row[0]) for row in samples]
    assert times == sorted(times)

    event_rows = list(csv.reader(events_path.open()))
    assert event_rows[0] == ["t_s", "side", "transition", "v_m_s"]
    assert len(event_rows) > 1, "alpha = 0.5 rattles: there are contact events"
    assert {row[1] for row in event_rows[1:]} <= {"driving", "driven"}
    assert {row[2] for row in event_rows[1:]} <= {"enter", "leave"}


def test_simulate_writes_the_output_file(cli, server, tmp_path):
    output = tmp_path / "run.csv"
    result = cli("simulate", "--t-end", "0.01", "--times", "0,0.005,0.01", "--output", output,
                 server=server.address)
    assert result.returncode == 0, result.stderr
    assert result.stdout == ""
    assert len(output.read_text().splitlines()) == 1 + 3


def test_sweep_prints_points_in_index_order(cli, server):
    result = cli("sweep", "--param", "load_ratio", "--from", "0.3", "--to", "1.5", "--steps", "5",
                 "--json", server=server.address)
    assert result.returncode == 0, result.stderr
    points = [json.loads(line) for line in result.stdout.splitlines()]
    assert [point["index"] for point in points] == [0, 1, 2, 3, 4]
    expected_values = [0.3, 0.6, 0.9, 1.2, 1.5]
    for point, value in zip(points, expected_values):
        assert point["value"] == pytest.approx(value, rel=1e-15)
        assert point["load_ratio"] == point["value"]
        assert point["params"]["load_ratio"] == point["value"]
        assert point["status"] in STATUSES
        for key in ("x_max_m", "a_max_m_s2", "entries_driving", "cache_hit", "cache_key"):
            assert key in point
    assert result.stderr == "", "no progress bar when stderr is not a terminal"


def test_check_passes_on_a_pinned_run_and_fails_with_4_when_altered(cli, server, tmp_path):
    pinned = steady_json(cli, server, "--load-ratio", "0.996")
    reference = tmp_path / "pinned.json"
    reference.write_text(json.dumps(pinned))
    result = cli("check", "--reference", reference, server=server.address)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "0 mismatch" in result.stdout

    altered = dict(pinned, x_max_m=pinned["x_max_m"] * (1 + 1e-6))
    reference.write_text(json.dumps(altered))
    result = cli("check", "--reference", reference, server=server.address)
    assert result.returncode == 4, result.stdout + result.stderr
    assert "MISMATCH" in result.stdout and "x_max_m" in result.stdout

    altered = dict(pinned, status="double_sided")
    reference.write_text(json.dumps(altered))
    assert cli("check", "--reference", reference, server=server.address).returncode == 4


def test_check_accepts_the_public_reference_data(cli, server):
    result = cli("check", "--reference", PUBLIC_REFERENCE, "--only-failures",
                 server=server.address)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "10 case(s)" in result.stdout


def test_check_accepts_its_own_case_format(cli, server, tmp_path):
    reference = tmp_path / "cases.json"
    reference.write_text(json.dumps({"cases": [{
        "name": "paper_gsnd_alpha_0.5",
        "params": {"load_ratio": 0.5, "damping": "nonlinear", "half-backlash-um": 50},
        "expected": {"status": "double_sided", "multiplicity": 1},
    }, {
        "name": "wrong_on_purpose",
        "params": {"load_ratio": 2, "damping": "linear"},
        "expected": {"status": "double_sided"},
    }]}))
    result = cli("check", "--reference", reference, server=server.address)
    assert result.returncode == 4, result.stdout + result.stderr
    mismatches = [line for line in result.stdout.splitlines() if "MISMATCH" in line]
    assert len(mismatches) == 1 and "wrong_on_purpose" in mismatches[0]


@pytest.mark.parametrize("flags, mentions", [
    (["steady", "--mean-force", "abc"], "--mean-force"),
    (["steady", "--load-ratio", "0.5", "--force-amplitude", "900"], "conflicting"),
    (["steady", "--damping", "viscous"], "nonlinear, linear"),
    (["steady", "--no-such-flag"], "--no-such-flag"),
    (["simulate", "--sample-dt", "1e-4"], "--t-end"),
    (["sweep", "--param", "load_ratio"], "--values"),
    (["bogus-command"], "bogus-command"),
])
def test_bad_flags_exit_2_naming_the_problem(cli, server, flags, mentions):
    result = cli(*flags, server=server.address)
    assert result.returncode == 2, result.stdout + result.stderr
    assert mentions in result.stderr


def test_negative_values_parse_in_both_flag_forms(cli, server):
    spaced = steady_json(cli, server, "--mean-force", "-600", "--load-ratio", "-0.5")
    joined = steady_json(cli, server, "--mean-force=-600", "--load-ratio=-0.5")
    assert spaced["params"]["mean_force"] == -600
    assert spaced["cache_key"] == joined["cache_key"]


def test_unreachable_server_exits_3(cli):
    address = f"127.0.0.1:{closed_port()}"
    for command in (["steady"], ["health"], ["describe"],
                    ["simulate", "--t-end", "0.01", "--sample-dt", "1e-3"]):
        result = cli(*command, server=address)
        assert result.returncode == 3, (command, result.stderr)
        assert "UNAVAILABLE" in result.stderr, command


@pytest.mark.parametrize("flags, field, mentions", [
    (["--mesh-stiffness", "-1"], "model.gear_pair.mesh_stiffness_n_per_m", "--mesh-stiffness"),
    # Ranges are the server's to judge (one rule, in core); the CLI names the flag.
    (["--damping-ratio", "1.5"], "model.gear_pair.damping_ratio", "[0, 1)"),
])
def test_server_side_invalid_argument_exits_3_with_the_field(cli, server, flags, field, mentions):
    result = cli("steady", *flags, server=server.address)
    assert result.returncode == 3, result.stderr
    assert "INVALID_ARGUMENT" in result.stderr
    assert field in result.stderr and mentions in result.stderr


def test_describe_json_lists_defaults_and_sweep_parameters(cli, server):
    result = cli("describe", "--json", server=server.address)
    assert result.returncode == 0, result.stderr
    description = json.loads(result.stdout)
    assert "load_ratio" in description["sweep_parameters"]
    assert description["defaults"]["damping"] == "nonlinear"


# ---------------------------------------------------------------------------------
# Output that cannot be written (exit 5). /dev/full accepts open() and fails every write
# with ENOSPC, like a full disk.

needs_dev_full = pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")


def run_with_stdout_to_dev_full(cli, server, *args):
    """Runs the CLI like the `cli` fixture does, but with stdout on /dev/full."""
    environment = dict(os.environ)
    environment.pop("GEARRATTLE_SERVER", None)
    with open("/dev/full", "w") as full:
        return subprocess.run([cli.binary, "--server", server.address, *map(str, args)],
                              stdout=full, stderr=subprocess.PIPE, text=True, timeout=120,
                              env=environment)


@needs_dev_full
def test_simulate_output_file_that_cannot_be_written_exits_5(cli, server):
    result = cli("simulate", "--t-end", "0.05", "--sample-dt", "1e-4", "-o", "/dev/full",
                 server=server.address)
    assert result.returncode == 5, result.stderr
    assert "--output '/dev/full'" in result.stderr
    assert "No space left on device" in result.stderr


@needs_dev_full
def test_simulate_events_file_that_cannot_be_written_exits_5(cli, server, tmp_path):
    result = cli("simulate", "--t-end", "0.05", "--sample-dt", "1e-4", "-o", tmp_path / "x.csv",
                 "--events", "/dev/full", server=server.address)
    assert result.returncode == 5, result.stderr
    assert "--events '/dev/full'" in result.stderr


@needs_dev_full
def test_a_long_simulate_into_a_full_output_stops_early(cli, server):
    # 2e6 samples: the first failed chunk ends the run (and cancels the stream).
    result = cli("simulate", "--t-end", "20", "--sample-dt", "1e-5", "-o", "/dev/full",
                 server=server.address, timeout_s=30)
    assert result.returncode == 5, result.stderr
    assert "simulate: completed" not in result.stderr


@needs_dev_full
@pytest.mark.parametrize("args", [
    ["simulate", "--t-end", "0.05", "--sample-dt", "1e-4"],
    ["simulate", "--t-end", "0.05", "--sample-dt", "1e-4", "--format", "json"],
    ["sweep", "--param", "load_ratio", "--values", "0.5,0.6", "--json"],
    ["sweep", "--param", "load_ratio", "--values", "0.5,0.6"],
    ["steady", "--json"],
    ["steady"],
    ["describe"],
    ["describe", "--json"],
    ["health"],
], ids=" ".join)
def test_stdout_that_cannot_be_written_exits_5(cli, server, args):
    result = run_with_stdout_to_dev_full(cli, server, *args)
    assert result.returncode == 5, result.stderr
    assert "writing stdout failed" in result.stderr
    assert "No space left on device" in result.stderr


@needs_dev_full
def test_check_with_lost_output_exits_5_not_0(cli, server, tmp_path):
    reference = tmp_path / "cases.json"
    reference.write_text(json.dumps({"cases": [{
        "name": "status_only", "params": {"load_ratio": 0.5},
        "expected": {"status": "double_sided"}}]}))
    result = run_with_stdout_to_dev_full(cli, server, "check", "--reference", reference)
    assert result.returncode == 5, result.stderr


def test_help_documents_the_exit_codes(cli):
    result = cli("--help")
    assert result.returncode == 0, result.stderr
    for code in ("0", "2", "3", "4", "5"):
        assert f"\n  {code}  " in result.stdout, code
    assert "local output error" in result.stdout


# ---------------------------------------------------------------------------------
# check must compare something.

def test_check_fails_with_4_when_a_case_compares_no_field(cli, server, tmp_path):
    reference = tmp_path / "cases.json"
    reference.write_text(json.dumps({"cases": [{
        "name": "real", "params": {"load_ratio": 0.5},
        "expected": {"status": "double_sided"},
    }, {
        "name": "compares_nothing", "params": {"load_ratio": 0.5},
        "expected": {"no_such_field_m": 1.0, "_note": "diagnostics are never compared"},
    }]}))
    result = cli("check", "--reference", reference, server=server.address)
    assert result.returncode == 4, result.stdout + result.stderr
    assert "0 mismatch" in result.stdout
    assert "1 case(s) compared nothing" in result.stdout
    assert "case 'compares_nothing': no field compared" in result.stderr
    assert "'real'" not in result.stderr

    only_diagnostics = tmp_path / "diagnostics.json"
    only_diagnostics.write_text(json.dumps({"cases": [{
        "name": "diagnostics_only", "params": {"load_ratio": 0.5},
        "expected": {"_note": "x"}}]}))
    result = cli("check", "--reference", only_diagnostics, "--only-failures",
                 server=server.address)
    assert result.returncode == 4, result.stdout + result.stderr
    assert "case 'diagnostics_only': no field compared" in result.stderr


def test_check_counts_equal_empty_arrays_as_compared(cli, server, tmp_path):
    # alpha = 2 with linear damping never leaves contact: no impact velocities at all.
    reference = tmp_path / "cases.json"
    reference.write_text(json.dumps({"cases": [{
        "name": "no_impacts", "params": {"load_ratio": 2, "damping": "linear"},
        "expected": {"impact_velocities_driving_m_s": []}}]}))
    result = cli("check", "--reference", reference, server=server.address)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "1 field(s) compared" in result.stdout


@pytest.mark.parametrize("content", ['{"cases": []}', "[]", "", "\n\n"],
                         ids=["no_cases", "empty_array", "empty_file", "blank_lines"])
def test_check_rejects_a_reference_without_cases(cli, server, tmp_path, content):
    reference = tmp_path / "empty.json"
    reference.write_text(content)
    result = cli("check", "--reference", reference, server=server.address)
    # Found before anything is sent: a malformed reference file, exit 2, never 0.
    assert result.returncode == 2, result.stdout + result.stderr
    assert "holds no case" in result.stderr


# ---------------------------------------------------------------------------------
# Outcomes the real server does not produce on demand, from a fake server: the load
# ratio of a request or sweep point picks the outcome.

FAKE_OUTCOMES = {1.0: "CONVERGED", 2.0: "NOT_CONVERGED", 3.0: "SOLVER_FAILURE",
                 4.0: "CANCELLED"}


@pytest.fixture(scope="module")
def fake_server():
    """A GearRattle server in this process whose outcomes follow FAKE_OUTCOMES."""
    grpc = pytest.importorskip("grpc")
    pb = pytest.importorskip("gearrattle.v1.gearrattle_pb2")
    pb_grpc = pytest.importorskip("gearrattle.v1.gearrattle_pb2_grpc")

    def outcome(load_ratio):
        return pb.SteadyOutcome.Value("STEADY_OUTCOME_" + FAKE_OUTCOMES[load_ratio])

    def metrics():
        return pb.OrbitMetrics(status=pb.IMPACT_STATUS_DOUBLE_SIDED, x_max_m=6e-5, x_min_m=-6e-5)

    class FakeGearRattle(pb_grpc.GearRattleServicer):
        def SteadyState(self, request, context):
            return pb.SteadyStateResponse(result=pb.SteadyResult(
                outcome=outcome(request.model.loading.forces.load_ratio), metrics=metrics(),
                multiplicity=1, message="from the fake server"), cache_key="0" * 64)

        def Sweep(self, request, context):
            values = list(request.inner.values)
            # Last point first: the CLI must still print them in index order.
            for index in reversed(range(len(values))):
                yield pb.SweepPoint(index=index, inner_index=index, inner_value=values[index],
                                    result=pb.SteadyResult(outcome=outcome(values[index]),
                                                           metrics=metrics(), multiplicity=1),
                                    completed=len(values) - index, total=len(values))

        def Describe(self, request, context):
            return pb.DescribeResponse()

    server = grpc.server(concurrent.futures.ThreadPoolExecutor(max_workers=4))
    pb_grpc.add_GearRattleServicer_to_server(FakeGearRattle(), server)
    port = server.add_insecure_port("127.0.0.1:0")
    server.start()
    try:
        yield f"127.0.0.1:{port}"
    finally:
        server.stop(grace=None)


@pytest.mark.parametrize("load_ratio, expected_code", [(1, 0), (2, 0), (3, 3), (4, 3)],
                         ids=["converged", "not_converged", "solver_failure", "cancelled"])
def test_steady_exit_code_follows_the_outcome(cli, fake_server, load_ratio, expected_code):
    result = cli("steady", "--json", "--load-ratio", load_ratio, server=fake_server)
    assert result.returncode == expected_code, result.stderr
    assert json.loads(result.stdout)["outcome"] == FAKE_OUTCOMES[load_ratio].lower()


@pytest.mark.parametrize("json_flag", [["--json"], []], ids=["json", "table"])
def test_sweep_exits_3_after_printing_every_point_when_some_failed(cli, fake_server, json_flag):
    result = cli("sweep", "--param", "load_ratio", "--values", "1,3,2,4,1", *json_flag,
                 server=fake_server)
    assert result.returncode == 3, result.stdout + result.stderr
    assert "could not compute 2 point(s) (index 1, 3)" in result.stderr
    if json_flag:
        points = [json.loads(line) for line in result.stdout.splitlines()]
        assert [point["index"] for point in points] == [0, 1, 2, 3, 4]
        assert [point["outcome"] for point in points] == [
            "converged", "solver_failure", "not_converged", "cancelled", "converged"]
    else:
        rows = result.stdout.splitlines()[1:]
        assert len(rows) == 5
        assert "solver_failure" in rows[1] and "cancelled" in rows[3]


def test_sweep_not_converged_points_are_a_result_exit_0(cli, fake_server):
    result = cli("sweep", "--param", "load_ratio", "--values", "1,2,2", "--json",
                 server=fake_server)
    assert result.returncode == 0, result.stderr
    outcomes = [json.loads(line)["outcome"] for line in result.stdout.splitlines()]
    assert outcomes == ["converged", "not_converged", "not_converged"]
    assert result.stderr == ""
