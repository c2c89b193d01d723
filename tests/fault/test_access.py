"""Who can reach the server: loopback only by default, optional TLS, optional bearer
token (UNAUTHENTICATED without the right one, health exempt, the token never logged).
The certificates are made here with the openssl command line."""

import os
import shutil
import subprocess

import grpc
import pytest

import gearrattle as gearrattle_client

from fault_support import (KillableServer, pb, pb_grpc, server_binary, steady_request,
                           stub, sweep_request)

TOKEN = "t0ken-" + "7f3a9c1e5b2d4f60a8c7e9b1d3f5a7c9"
WRONG = "t0ken-" + "0000000000000000wrongwrongwrong00"
# /proc/net/tcp{,6} spell a listening socket's local address in hex, host byte order.
LOOPBACK_HEX = {"0100007F", "0000000000000000FFFF00000100007F",
                "00000000000000000000000001000000"}


def cli_binary():
    return os.environ.get("GEARRATTLE_CLI_BIN") or os.path.join(
        os.path.dirname(server_binary()), "gearrattle")


def cli(address, *args, env_token=None):
    environment = {k: v for k, v in os.environ.items()
                   if k not in ("GEARRATTLE_SERVER", "GEARRATTLE_TOKEN", "GEARRATTLE_TLS_CA")}
    if env_token is not None:
        environment["GEARRATTLE_TOKEN"] = env_token
    return subprocess.run([cli_binary(), "--server", address, "--timeout", "20", *args],
                          capture_output=True, text=True, timeout=60, env=environment)


def listening_addresses(pid):
    sockets = {os.readlink(f"/proc/{pid}/fd/{fd}")[8:-1] for fd in os.listdir(f"/proc/{pid}/fd")
               if os.readlink(f"/proc/{pid}/fd/{fd}").startswith("socket:[")}
    found = []
    for table in ("tcp", "tcp6"):
        with open(f"/proc/{pid}/net/{table}", encoding="ascii") as lines:
            for line in list(lines)[1:]:
                fields = line.split()
                if fields[3] == "0A" and fields[9] in sockets:  # 0A: LISTEN
                    found.append(fields[1])
    return found


def test_the_server_listens_on_loopback_only_by_default():
    # In a network namespace of its own the default port is surely free and nothing
    # else is bound; without --listen (and without GEARRATTLE_LISTEN) it must pick
    # 127.0.0.1.
    if shutil.which("unshare") is None or shutil.which("ip") is None:
        pytest.skip("needs unshare and ip to give the server a network namespace")
    environment = {k: v for k, v in os.environ.items() if k != "GEARRATTLE_LISTEN"}
    process = subprocess.Popen(
        ["unshare", "--net", "sh", "-c", 'ip link set lo up && exec "$0" "$@"', server_binary(),
         "--cache", "none"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=environment)
    try:
        line = process.stdout.readline()
        if not line:
            pytest.skip(f"cannot make a network namespace: {process.stderr.read().strip()}")
        assert line.strip() == "gearrattle-server listening on 127.0.0.1:50051"
        addresses = listening_addresses(process.pid)
    finally:
        process.terminate()
        assert process.wait(timeout=20) == 0
    assert addresses, "no listening socket found"
    assert all(a.split(":")[0] in LOOPBACK_HEX for a in addresses), addresses


@pytest.fixture(scope="module")
def certificates(tmp_path_factory):
    if shutil.which("openssl") is None:
        pytest.fail("openssl is needed (scripts/install-deps.sh installs it)")
    directory = tmp_path_factory.mktemp("certs")

    def openssl(*args):
        subprocess.run(["openssl", *args], cwd=directory, check=True, capture_output=True)

    key = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes"]
    openssl("req", "-x509", *key, "-keyout", "ca.key", "-out", "ca.pem", "-days", "2",
            "-subj", "/CN=GearRattle test CA")
    openssl("req", *key, "-keyout", "server.key", "-out", "server.csr", "-subj", "/CN=localhost")
    (directory / "san.ext").write_text("subjectAltName=DNS:localhost,IP:127.0.0.1\n")
    openssl("x509", "-req", "-in", "server.csr", "-CA", "ca.pem", "-CAkey", "ca.key",
            "-CAcreateserial", "-out", "server.pem", "-days", "2", "-extfile", "san.ext")
    # A CA the server's certificate does not come from.
    openssl("req", "-x509", *key, "-keyout", "other.key", "-out", "other.pem", "-days", "2",
            "-subj", "/CN=Someone else")
    return directory


def start(tmp_path, *flags):
    server = KillableServer(server_binary(), str(tmp_path / "c.sqlite"),
                            str(tmp_path / "server.log"), extra_args=list(flags))
    server.start()
    return server


def describe(channel, metadata=None):
    gearrattle = pb_grpc.GearRattleStub(channel)
    return gearrattle.Describe(pb.DescribeRequest(), metadata=metadata, timeout=10)


def health(channel):
    return channel.unary_unary("/grpc.health.v1.Health/Check")(b"", timeout=10)


def test_tls_serves_clients_that_trust_its_ca_only(tmp_path, certificates):
    server = start(tmp_path, "--tls-cert", str(certificates / "server.pem"),
                   "--tls-key", str(certificates / "server.key"))
    try:
        trusted = grpc.ssl_channel_credentials((certificates / "ca.pem").read_bytes())
        with grpc.secure_channel(server.address, trusted) as channel:
            assert describe(channel).workers > 0
        stranger = grpc.ssl_channel_credentials((certificates / "other.pem").read_bytes())
        with grpc.secure_channel(server.address, stranger) as channel:
            with pytest.raises(grpc.RpcError) as refused:
                describe(channel)
            assert refused.value.code() == grpc.StatusCode.UNAVAILABLE
        with grpc.insecure_channel(server.address) as channel:
            with pytest.raises(grpc.RpcError) as plaintext:
                describe(channel)
            assert plaintext.value.code() == grpc.StatusCode.UNAVAILABLE

        ok = cli(server.address, "--tls-ca", str(certificates / "ca.pem"), "describe")
        assert ok.returncode == 0, ok.stderr
        assert "tls" in server.log_text()
        wrong_ca = cli(server.address, "--tls-ca", str(certificates / "other.pem"), "describe")
        assert wrong_ca.returncode == 3
        without = cli(server.address, "describe")
        assert without.returncode == 3
        missing = cli(server.address, "--tls-ca", str(tmp_path / "absent.pem"), "describe")
        assert missing.returncode == 2 and "--tls-ca" in missing.stderr
    finally:
        server.stop()


def token_file(directory, token):
    path = directory / "token"
    path.write_text(token + "\n")
    path.chmod(0o600)
    return path


def every_call(gearrattle, metadata):
    """Each GearRattle method and reflection once; the status code of each."""
    codes = []
    calls = [
        lambda: gearrattle.Describe(pb.DescribeRequest(), metadata=metadata, timeout=10),
        lambda: gearrattle.SteadyState(steady_request(0.5), metadata=metadata, timeout=30),
        lambda: list(gearrattle.Sweep(sweep_request([0.5, 0.6]), metadata=metadata, timeout=30)),
        lambda: list(gearrattle.Simulate(
            pb.SimulateRequest(t_end_s=0.01, sample_dt_s=1e-3), metadata=metadata, timeout=30)),
    ]
    for call in calls:
        try:
            call()
            codes.append(grpc.StatusCode.OK)
        except grpc.RpcError as error:
            codes.append(error.code())
    return codes


def reflection_code(channel, metadata):
    reflection = channel.stream_stream(
        "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo")
    try:
        # list_services (field 7) = "": answered with the service names.
        list(reflection(iter([b"\x3a\x00"]), metadata=metadata, timeout=10))
        return grpc.StatusCode.OK
    except grpc.RpcError as error:
        return error.code()


def test_a_token_is_required_for_everything_but_health_and_never_logged(tmp_path):
    server = start(tmp_path, "--token-file", str(token_file(tmp_path, TOKEN)))
    try:
        channel, gearrattle = stub(server.address)
        with channel:
            good = [("authorization", f"Bearer {TOKEN}")]
            assert every_call(gearrattle, good) == [grpc.StatusCode.OK] * 4
            assert reflection_code(channel, good) == grpc.StatusCode.OK
            for metadata in (None, [("authorization", f"Bearer {WRONG}")],
                             [("authorization", TOKEN)],  # without the scheme
                             [("authorization", f"Bearer {TOKEN}x")],
                             [("authorization", f"Bearer {TOKEN[:-1]}")]):
                assert every_call(gearrattle, metadata) == [grpc.StatusCode.UNAUTHENTICATED] * 4
                assert reflection_code(channel, metadata) == grpc.StatusCode.UNAUTHENTICATED
            assert health(channel) == b"\x08\x01"  # SERVING, without any token

        refused = cli(server.address, "describe")
        assert refused.returncode == 3 and "missing bearer token" in refused.stderr
        assert cli(server.address, "--token-file", str(token_file(tmp_path, TOKEN)),
                   "describe").returncode == 0
        assert cli(server.address, "describe", env_token=TOKEN).returncode == 0
        assert cli(server.address, "describe", env_token=WRONG).returncode == 3
        assert cli(server.address, "health").returncode == 0
    finally:
        server.stop()
    log = server.log_text()
    assert "status=UNAUTHENTICATED" in log and "wrong bearer token" in log
    assert TOKEN not in log and WRONG not in log and TOKEN[6:] not in log


def test_a_token_works_over_tls_too(tmp_path, certificates):
    server = start(tmp_path, "--tls-cert", str(certificates / "server.pem"),
                   "--tls-key", str(certificates / "server.key"),
                   "--token-file", str(token_file(tmp_path, TOKEN)))
    try:
        trusted = grpc.ssl_channel_credentials((certificates / "ca.pem").read_bytes())
        with grpc.secure_channel(server.address, trusted) as channel:
            gearrattle = pb_grpc.GearRattleStub(channel)
            assert every_call(gearrattle, [("authorization", f"Bearer {TOKEN}")]) == [
                grpc.StatusCode.OK] * 4
            assert every_call(gearrattle, None) == [grpc.StatusCode.UNAUTHENTICATED] * 4
            assert health(channel) == b"\x08\x01"
        ok = cli(server.address, "--tls-ca", str(certificates / "ca.pem"), "describe",
                 env_token=TOKEN)
        assert ok.returncode == 0, ok.stderr

        # The Python client's access options, the same three ways in as the CLI's.
        ca = str(certificates / "ca.pem")
        with gearrattle_client.Client(server.address, tls_ca=ca, token=TOKEN) as client:
            assert client.describe()["workers"] > 0
            assert client.steady(load_ratio=0.5, samples_per_period=256)["status"] == \
                "double_sided"
            points = list(client.sweep("load_ratio", values=[0.5, 0.6],
                                       samples_per_period=256))
            assert len(points) == 2
        with gearrattle_client.Client(server.address, tls_ca=ca,
                               token_file=str(token_file(tmp_path, TOKEN))) as client:
            assert client.describe()["workers"] > 0
        os.environ["GEARRATTLE_TOKEN"] = TOKEN
        try:
            with gearrattle_client.Client(server.address, tls_ca=ca) as client:
                assert client.describe()["workers"] > 0
        finally:
            del os.environ["GEARRATTLE_TOKEN"]
        with gearrattle_client.Client(server.address, tls_ca=ca, token=WRONG) as client:
            with pytest.raises(gearrattle_client.GearRattleError) as refused:
                client.describe()
            assert refused.value.code == grpc.StatusCode.UNAUTHENTICATED
            assert client.health() == "SERVING"  # health stays open
    finally:
        server.stop()
    assert TOKEN not in server.log_text()


@pytest.mark.parametrize("flags, message", [
    (["--token-file", "/nonexistent/token"], "cannot open token file /nonexistent/token"),
    (["--tls-cert", "/nonexistent/cert.pem"], "--tls-cert and --tls-key go together"),
    (["--tls-cert", "/nonexistent/c.pem", "--tls-key", "/nonexistent/k.pem"],
     "cannot open TLS"),
])
def test_unusable_access_files_stop_the_server_with_exit_2(tmp_path, flags, message):
    result = subprocess.run([server_binary(), "--listen", "127.0.0.1:0", "--cache", "none",
                             *flags], capture_output=True, text=True, timeout=30)
    assert result.returncode == 2
    assert message in result.stderr


def test_an_empty_token_file_stops_the_server_without_printing_it(tmp_path):
    path = tmp_path / "token"
    path.write_text("  \n")
    result = subprocess.run([server_binary(), "--listen", "127.0.0.1:0", "--cache", "none",
                             "--token-file", str(path)], capture_output=True, text=True,
                            timeout=30)
    assert result.returncode == 2 and "holds no token" in result.stderr
