# Envoy in front of the gearrattle-server replicas of docker/compose.yaml.
#
# Balancing is per request: every gRPC call is one HTTP/2 stream, and Envoy picks a
# replica for each (round robin), among those whose grpc.health.v1 check answers
# SERVING. A draining replica answers NOT_SERVING and refuses new calls with
# UNAVAILABLE, which Envoy retries on another replica (every RPC of the service is a
# pure computation, so a retry is safe). Streams already running stay where they are.
#
# NOT RUN HERE (no Envoy on the development machine); tests/deploy checks that this
# parses and that its ports and names agree with compose.yaml and the server's flags.

admin:
  # Envoy's own admin page: inside the container only.
  address:
    socket_address: {address: 127.0.0.1, port_value: 9901}

static_resources:
  listeners:
    - name: grpc
      address:
        socket_address: {address: 0.0.0.0, port_value: 8080}
      filter_chains:
        - filters:
            - name: envoy.filters.network.http_connection_manager
              typed_config:
                "@type": type.googleapis.com/envoy.extensions.filters.network.http_connection_manager.v3.HttpConnectionManager
                stat_prefix: gearrattle
                codec_type: AUTO
                # Simulate and Sweep streams may run for hours with quiet stretches
                # (a slow steady state); deadlines belong to the clients, and dead
                # peers are found by the server's keepalive pings.
                stream_idle_timeout: 0s
                route_config:
                  name: gearrattle
                  virtual_hosts:
                    - name: gearrattle
                      domains: ["*"]
                      routes:
                        - match: {prefix: "/gearrattle.v1.GearRattle/"}
                          route:
                            cluster: gearrattle_servers
                            timeout: 0s
                            retry_policy:
                              retry_on: unavailable,reset,connect-failure
                              num_retries: 2
                        # Health and reflection, so that `gearrattle health` and
                        # grpcurl work through Envoy too.
                        - match: {prefix: "/"}
                          route:
                            cluster: gearrattle_servers
                            timeout: 10s
                http_filters:
                  - name: envoy.filters.http.router
                    typed_config:
                      "@type": type.googleapis.com/envoy.extensions.filters.http.router.v3.Router

  clusters:
    - name: gearrattle_servers
      # Compose's DNS answers the service name with one address per replica; Envoy
      # re-resolves it, so `--scale server=N` is followed within dns_refresh_rate.
      type: STRICT_DNS
      dns_refresh_rate: 5s
      lb_policy: ROUND_ROBIN
      connect_timeout: 2s
      typed_extension_protocol_options:
        envoy.extensions.upstreams.http.v3.HttpProtocolOptions:
          "@type": type.googleapis.com/envoy.extensions.upstreams.http.v3.HttpProtocolOptions
          explicit_http_config:
            http2_protocol_options: {}
      load_assignment:
        cluster_name: gearrattle_servers
        endpoints:
          - lb_endpoints:
              - endpoint:
                  address:
                    socket_address: {address: server, port_value: 50051}
      health_checks:
        - timeout: 3s
          interval: 5s
          unhealthy_threshold: 2
          healthy_threshold: 1
          # The server registers both "" and its service name; it sets both to
          # NOT_SERVING when it starts draining.
          grpc_health_check:
            service_name: gearrattle.v1.GearRattle
