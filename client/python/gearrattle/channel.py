"""The channel a Client talks over: any gRPC target, optional TLS, optional bearer token.

The options mirror the CLI's global flags (client/cli/connection.h):
- target: HOST:PORT, several addresses (`ipv4:127.0.0.1:5001,127.0.0.1:5002`) or a
  `dns:///name:port`; calls are spread over the addresses with gRPC's round_robin
  policy, as the CLI does, so a list of replicas is used per call, not pinned to one.
- tls / tls_ca: TLS with the system's roots, or with the PEM roots in tls_ca (a path).
- token / token_file: sent as "authorization: Bearer <token>" on every call; the
  default is $GEARRATTLE_TOKEN. It goes in per-call metadata rather than channel call
  credentials because gRPC refuses call credentials on a plaintext channel, and a
  server behind a TLS-terminating proxy may still want the token.
"""

import collections
import os

import grpc

_ROUND_ROBIN = '{"loadBalancingConfig": [{"round_robin": {}}]}'


def read_token(token=None, token_file=None):
    """The bearer token: token, else the first line of token_file, else
    $GEARRATTLE_TOKEN, else None."""
    if token is not None and token_file is not None:
        raise ValueError("give token or token_file, not both")
    if token_file is not None:
        with open(token_file, encoding="utf-8") as f:
            token = f.readline().strip()
        if not token:
            raise ValueError(f"token_file {token_file!r} is empty")
    if token is None:
        token = os.environ.get("GEARRATTLE_TOKEN") or None
    return token


class _BearerToken(grpc.UnaryUnaryClientInterceptor, grpc.UnaryStreamClientInterceptor):
    """Adds the authorization header to every unary and server-streaming call."""

    def __init__(self, token):
        self._header = ("authorization", f"Bearer {token}")

    def _with_header(self, details):
        metadata = list(details.metadata or []) + [self._header]
        return _CallDetails(details.method, details.timeout, metadata, details.credentials,
                            getattr(details, "wait_for_ready", None),
                            getattr(details, "compression", None))

    def intercept_unary_unary(self, continuation, details, request):
        return continuation(self._with_header(details), request)

    def intercept_unary_stream(self, continuation, details, request):
        return continuation(self._with_header(details), request)


class _CallDetails(
        collections.namedtuple("_CallDetails", ("method", "timeout", "metadata", "credentials",
                                                "wait_for_ready", "compression")),
        grpc.ClientCallDetails):
    pass


def open_channel(target, tls=False, tls_ca=None, token=None):
    """A grpc.Channel to target with round_robin, TLS when tls or tls_ca, and the bearer
    token on every call when token is not None."""
    # No cap on answers: a steady state with its orbit can pass 4 MiB (as the CLI).
    options = [("grpc.service_config", _ROUND_ROBIN), ("grpc.max_receive_message_length", -1)]
    if tls or tls_ca is not None:
        roots = None
        if tls_ca is not None:
            with open(tls_ca, "rb") as f:
                roots = f.read()
        channel = grpc.secure_channel(target, grpc.ssl_channel_credentials(roots),
                                      options=options)
    else:
        channel = grpc.insecure_channel(target, options=options)
    if token is not None:
        channel = grpc.intercept_channel(channel, _BearerToken(token))
    return channel
